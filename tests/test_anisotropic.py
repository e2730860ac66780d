"""Anisotropic supports (issue 16, item 2): the stationary real 2N form, against the complex form
where the supports are isotropic (1e-9), and against the closed forms of a rigid rotor on
anisotropic bearings (two translational frequencies, two critical speeds of the response)."""

import math

import numpy as np
import pytest
import torch

import torchrotor as tr
from torchrotor import Basis, Bearing, Material, Rotor, Section
from torchrotor.analyses.response_solver import ResponseSolver
from torchrotor.modes.whirl import circles

STIFF = Material(7800.0, 2.1e17, 0.3)  # a rigid shaft
L, R = 1.0, 0.05
MASS = STIFF.density * math.pi * R**2 * L
RPM = 60 / (2 * math.pi)


def _rigid(kxx=1e5, kyy=2e5, c=0.0):
    bearings = tuple(Bearing(x, kxx, c=c, k_yy=kyy, c_yy=c) for x in (0.0, L))
    return Rotor(material=STIFF, sections=(Section(0.0, L, R),), bearings=bearings, basis=Basis(8, 3, 0, "paper"))


def _sorted(z: np.ndarray) -> np.ndarray:
    return z[np.lexsort((z.real.round(6), z.imag.round(6)))]


def test_the_stationary_form_equals_the_complex_form_for_isotropic_supports(paper_rotor):
    rotor = paper_rotor.with_basis(family="paper", bending=12, shear=4, disk=2)
    rotor = rotor.replace(bearings=tuple(Bearing(b.position, b.k, 0.1 * b.k, b.c, 0.2 * b.c) for b in rotor.bearings))
    rpm = [0.0, 1500.0, 3000.0]
    complex_modes = tr.solve(rotor, rpm=rpm, cutoff_hz=None)
    stationary = tr.stationary_modes(rotor, rpm=rpm)
    for s, r in enumerate(rpm):
        lam = complex_modes.eigenvalues[0, s].numpy() + 1j * r / RPM  # rotating -> stationary frame
        both = np.concatenate([lam, lam.conj()])
        mine = stationary.eigenvalues[0, s].numpy()
        want = _sorted(both[both.imag >= 0])
        assert np.abs(_sorted(mine) - want).max() < 1e-9 * np.abs(want).max()
    # the same whirl: the complex form's sign of the shaft view, the real form's dominant part
    a = complex_modes.lowest(10).shaft_view_hz[0].numpy()
    b = stationary.lowest(10).shaft_view_hz[0].numpy()
    np.testing.assert_allclose(np.sort(a, axis=-1), np.sort(b, axis=-1), rtol=1e-8)
    circular = stationary.lowest(10).forward_fraction
    assert ((circular < 1e-9) | (circular > 1 - 1e-9)).all()  # isotropic supports: circles


def test_a_rigid_rotor_on_anisotropic_bearings_has_its_two_translation_frequencies():
    kxx, kyy = 1e5, 2e5
    modes = tr.stationary_modes(_rigid(kxx, kyy), rpm=[0.0, 1000.0]).lowest(4)
    f = modes.frequency_hz[0].numpy()
    for s in range(2):  # translation is not gyroscopic: the same at every speed
        assert f[s, 0] == pytest.approx(math.sqrt(2 * kxx / MASS) / (2 * math.pi), rel=1e-7)
        assert f[s, 1] == pytest.approx(math.sqrt(2 * kyy / MASS) / (2 * math.pi), rel=1e-7)
    # translations are straight lines (half forward), neither direction; at speed the tilt
    # modes whirl on ellipses, one backward and one forward
    np.testing.assert_allclose(modes.forward_fraction[0, :, :2].numpy(), 0.5, atol=1e-9)
    assert modes.whirl[0, :, :2].eq(0).all()
    assert modes.whirl[0, 1, 2:].tolist() == [-1, 1]
    ff = modes.forward_fraction[0, 1, 2:].numpy()
    assert 0.0 < ff[0] < 0.5 < ff[1] < 1.0  # elliptical, not circular


def test_unbalance_response_on_anisotropic_bearings_matches_the_closed_form():
    kxx, kyy, c = 1e5, 2e5, 70.0
    rotor = _rigid(kxx, kyy, c)
    rpm = np.linspace(100, 1500, 57)
    me, phase = 1e-4, 30.0
    resp = tr.unbalance_response(rotor, tr.Unbalance(me, phase, position=L / 2), rpm, stations=[L / 2])
    w = rpm / RPM
    force = me * w**2 * np.exp(1j * math.radians(phase))
    v = force / (2 * kxx - MASS * w**2 + 2j * c * w)  # x: F cos(W t + phi)
    wy = -1j * force / (2 * kyy - MASS * w**2 + 2j * c * w)  # y: F sin(W t + phi)
    # 1e-6: the rigid shaft's residual flexibility (~1e-10), amplified at the resonances
    np.testing.assert_allclose(resp.xy[0, :, 0, 0], v, rtol=1e-6)
    np.testing.assert_allclose(resp.xy[0, :, 0, 1], wy, rtol=1e-6)
    major = (np.abs(v + 1j * wy) + np.abs(v.conj() + 1j * wy.conj())) / 2
    np.testing.assert_allclose(resp.amplitude_m[0, :, 0], major, rtol=1e-6)
    assert np.abs(resp.backward).max() > 0.1 * np.abs(resp.response).max()  # an ellipse, not a circle
    peaks = resp.peaks()  # two critical speeds, one per direction
    want = [math.sqrt(2 * k / MASS) * RPM for k in (kxx, kyy)]
    assert [p.rpm for p in peaks] == pytest.approx(want, rel=2e-3)


def test_the_stationary_response_equals_the_rotating_one_for_isotropic_supports(paper_rotor):
    system = tr.discretise(paper_rotor)
    u = [tr.Unbalance(0.01, disk=1), tr.Unbalance(0.02, 90.0, position=15.0)]
    rpm = np.array([500.0, 922.0, 2500.0])
    rotating = ResponseSolver(system, u, [4.399, 12.151])(rpm)
    assert ResponseSolver(system, u, [4.399, 12.151]).driven.__name__ == "rotating_frame"  # the default here
    stationary = ResponseSolver(system, u, [4.399, 12.151], form="stationary")(rpm)  # on isotropic supports
    np.testing.assert_allclose(stationary, rotating, rtol=1e-9, atol=1e-9 * np.abs(rotating).max())


def test_the_complex_form_refuses_anisotropic_supports_by_name():
    with pytest.raises(ValueError, match=r"bearings\[0\] is anisotropic .* tr.stationary_modes"):
        tr.solve(_rigid(), rpm=[0.0])


@pytest.mark.parametrize(
    "kwargs, field, rule",
    [
        (dict(k_yy=-1.0), "k_yy", "not be negative"),
        (dict(c_yy=-1.0), "c_yy", "not be negative"),
        (dict(k_yx=float("inf")), "k_yx", "finite"),
        (dict(k_yy=1e20), "k_yy", "at most"),
        (dict(k_yy=[2e9, 3e9, 4e9], rpm=[0.0, 100.0]), "k_yy", "has 3 values for the 2 speeds of rpm"),
    ],
)
def test_bad_anisotropic_coefficients_are_refused_by_name(kwargs, field, rule):
    with pytest.raises(tr.RotorValidationError) as err:
        Bearing(1.0, 1e9, **kwargs)
    assert err.value.field == field and rule in str(err.value)


def test_anisotropic_coefficients_read_back_from_the_rotor_file():
    rotor = _rigid().replace(
        bearings=(Bearing(0.0, 1e5, 2e3, 50.0, 0.0, k_yy=3e5, k_yx=-1e3, c_yy=80.0, c_yx=1.0),) * 2
    )
    assert tr.Rotor.from_toml_string(rotor.to_toml_string()) == rotor
    b = rotor.bearings[0]
    assert b.stiffness_matrix == ((1e5, 2e3), (-1e3, 3e5)) and b.anisotropic
    assert not Bearing(0.0, 1e5, 2e3, k_yy=1e5, k_yx=-2e3).anisotropic  # spelt out, still isotropic
    # the isotropic part carries (k_xx + k_yy) / 2 and (k_xy - k_yx) / 2, eq. (11)'s k and k_cross
    assert b.reference == pytest.approx((2e5, 1.5e3, 65.0, -0.5))
    torch.testing.assert_close(
        tr.RotorBatch.stack(rotor).bearing_anisotropy[0, 0],
        torch.tensor([-1e5, 500.0, -15.0, 0.5], dtype=torch.float64),
    )


def test_a_campbell_sweep_on_anisotropic_bearings_finds_the_closed_form_critical_speeds():
    """A rigid cylinder on two anisotropic bearings: the translations cross 1X at
    sqrt(2 k_xx / m) and sqrt(2 k_yy / m) (not gyroscopic, straight-line orbits: mixed); the
    tilts, with gyroscopic coupling I_p Omega, at the roots of
    (k_tx - I_t W^2)(k_ty - I_t W^2) = (I_p W^2)^2, k_t = 2 k (L/2)^2: one backward, one forward."""
    kxx, kyy = 1e5, 2e5
    sweep = tr.campbell(_rigid(kxx, kyy), np.linspace(0, 1500, 31))
    assert sweep.form == "stationary"
    It, Ip = MASS * (L**2 / 12 + R**2 / 4), MASS * R**2 / 2
    ktx, kty = 2 * kxx * (L / 2) ** 2, 2 * kyy * (L / 2) ** 2
    tilt = np.sort(np.sqrt(np.roots([It**2 - Ip**2, -It * (ktx + kty), ktx * kty]).real)) * RPM
    want = [math.sqrt(2 * kxx / MASS) * RPM, math.sqrt(2 * kyy / MASS) * RPM, *tilt]
    found = sweep.critical_speeds()
    np.testing.assert_allclose([c.rpm for c in found], want, rtol=1e-8)
    assert [c.whirl for c in found] == ["mixed", "mixed", "backward", "forward"]
    assert [c.branch for c in found] == ["M1", "M2", "B1", "F1"]


def test_the_stationary_sweep_equals_the_complex_sweep_for_isotropic_supports(paper_rotor):
    """form='stationary' on isotropic (cross-coupled, damped) supports: the same branches,
    whirl, mode types, views and critical speeds as eq. (17)'s complex form."""
    rotor = paper_rotor.with_basis(family="paper", bending=12, shear=4, disk=2)
    rotor = rotor.replace(bearings=tuple(Bearing(b.position, b.k, 0.1 * b.k, b.c, 0.2 * b.c) for b in rotor.bearings))
    rpm = np.linspace(0, 3000, 31)
    a, b = tr.campbell(rotor, rpm, cutoff_hz=None), tr.campbell(rotor, rpm, form="stationary")
    assert (a.form, b.form) == ("complex", "stationary") and a.labels == b.labels
    for name in ("shaft_view_hz", "rotating_hz", "damping_ratio", "disk_view_hz"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-8, atol=1e-9, err_msg=name)
    assert (a.whirl == b.whirl).all() and (a.mode_type == b.mode_type).all() and (a.unstable == b.unstable).all()
    ca, cb = a.critical_speeds((1.0, 2.0)), b.critical_speeds((1.0, 2.0))
    assert len(ca) > 20 and [c.branch for c in ca] == [c.branch for c in cb]
    np.testing.assert_allclose([c.rpm for c in cb], [c.rpm for c in ca], rtol=1e-9)


def test_the_sweep_form_is_named_and_checked():
    with pytest.raises(ValueError, match=r"form = 'real': must be 'auto', 'complex' or 'stationary'"):
        tr.campbell(_rigid(), [0.0, 100.0], form="real")
    with pytest.raises(ValueError, match=r"bearings\[0\] is anisotropic"):
        tr.campbell(_rigid(), [0.0, 100.0], form="complex")


def test_coefficients_given_for_both_directions_but_equal_are_the_isotropic_bearing(paper_rotor):
    """k_yy = k, k_yx = -k_cross (likewise c) spelled out: isotropic, the complex form's bearing."""
    b = paper_rotor.bearings[0]
    spelt = Bearing(b.position, b.k, 3e7, b.c, 1e3, k_yy=b.k, k_yx=-3e7, c_yy=b.c, c_yx=-1e3)
    plain = Bearing(b.position, b.k, 3e7, b.c, 1e3)
    assert not spelt.anisotropic and spelt.reference == plain.reference
    rotors = [paper_rotor.replace(bearings=(x, *paper_rotor.bearings[1:])) for x in (spelt, plain)]
    a, c = (tr.solve(r, rpm=[0.0, 3000.0]).lowest(10).shaft_view_hz for r in rotors)
    assert torch.equal(a, c)


def _whirl_on_a_grid(modes, n_points: int) -> np.ndarray:
    """The whirl rule (a point counts where its orbit is >= 1 % of the largest) read at n_points
    equally spaced stations: +1, -1 or 0 (mixed) for each mode (B, S, m)."""
    system = modes.system
    ns, n = system.layout.n_shaft, system.layout.n
    q = modes.coordinates
    f, g = circles(q[..., :ns, :], q[..., n : n + ns, :])
    x = torch.linspace(0, 1, n_points, dtype=torch.float64)[None] * system.batch.length[:, None]
    phi = torch.cat([system.shaft_basis.bending(x), system.shaft_basis.shear(x)], 1).to(q.dtype)
    uf, ug = (torch.einsum("bip,bsim->bsmp", phi, v).abs() for v in (f, g))
    counts = (uf + ug) >= 1e-2 * (uf + ug).amax(-1, keepdim=True)
    tol = 1e-6 * (uf + ug)
    forward = ((uf > ug + tol) | ~counts).all(-1)
    backward = ((ug > uf + tol) | ~counts).all(-1)
    return torch.where(forward, 1, torch.where(backward, -1, 0)).numpy()


def test_a_thin_zone_of_opposite_whirl_makes_a_mode_mixed(paper_rotor):
    """Issue 24 item 11: on the paper's rotor with k_yy = 3e9 at 1000 rpm a forward mode has a
    zone of backward whirl of 2 % of its largest amplitude, 0.13 m long, that 64 stations miss
    but 5000 find. The whirl is read from the shape functions on every element: the same
    reading as 5000 stations for each of the 20 lowest modes; that mode is mixed, mostly forward.
    On isotropic supports every mode stays forward or backward, the complex form's sign."""
    modes = tr.stationary_modes(paper_rotor.with_values({"bearings[*].k_yy": 3.0e9}), rpm=[1000.0]).lowest(20)
    coarse, dense = _whirl_on_a_grid(modes, 64)[0, 0], _whirl_on_a_grid(modes, 5000)[0, 0]
    missed = np.nonzero(coarse != dense)[0]
    assert len(missed) >= 1 and (dense[missed] == 0).all()  # a thin zone: mixed, read as pure at 64
    np.testing.assert_array_equal(modes.whirl[0, 0].numpy(), dense)
    assert (modes.forward_fraction[0, 0, missed] > 0.99).all()  # mixed, mostly forward
    isotropic = tr.stationary_modes(paper_rotor, rpm=[1000.0]).lowest(20)
    assert (isotropic.whirl != 0).all()
    want = np.sign(tr.solve(paper_rotor, rpm=[1000.0], cutoff_hz=None).lowest(20).shaft_view_hz.numpy())
    np.testing.assert_array_equal(np.sort(isotropic.whirl[0, 0].numpy()), np.sort(want[0, 0]))
