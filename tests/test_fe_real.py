"""The stationary real form against our own real-coordinate finite-element reference with 2x2
bearings (tests/fe_real.py, written from the energies in real coordinates, independently of
torchrotor's stationary form): frequencies, damping ratios, whirl, critical speeds and response
phasors on two anisotropic, cross-coupled, damped rotors; and the reference's own h^2 convergence."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import ROOT
from fe_real import RealFERotor, from_rotor
from test_converged_default import three_metre_rotor

import torchrotor as tr

RAD = math.pi / 30


def compressor():
    """data/compressor.toml with rigid disks on anisotropic, cross-coupled, damped bearings."""
    rotor = tr.Rotor.from_toml(ROOT / "data" / "compressor.toml").rigid_disks()
    return rotor.with_values(
        {
            "bearings[*].k_yy": 3e7,
            "bearings[*].k_cross": 5e6,
            "bearings[*].k_yx": -1.5e7,
            "bearings[*].c_yy": 8e3,
            "bearings[*].c_cross": 1e3,
        }
    )


def four_bearing():
    """A 3 m stepped, bored shaft on four anisotropic, cross-coupled, damped bearings, two rigid disks."""
    return three_metre_rotor().with_values(
        {"bearings[*].k_yy": 2.5e8, "bearings[*].k_cross": 5e7, "bearings[*].k_yx": -1e8, "bearings[*].c_yy": 4e3}
    )


#: (rotor, the FE's element lengths h and h/2, m): Richardson in h^2 between them
ROTORS = {"compressor": (compressor, 0.04), "four_bearing": (four_bearing, 0.05)}
N = 6  # the lowest modes compared


def extrapolated(values_h, values_h2):
    """Richardson's extrapolation of an h^2-convergent quantity from h and h/2."""
    return (4 * values_h2 - values_h) / 3


def fe_modes(fe: RealFERotor, omega: float, h: float):
    """(lambda, forward fraction) (N,) of the N lowest modes: lambda extrapolated from the mesh of
    h and its halving, the forward fraction on the halving."""
    (coarse, _, _), (fine, V, _) = fe.modes(omega, h), fe.modes(omega, h, refine=2)
    return extrapolated(coarse[:N], fine[:N]), fe.forward_fraction(V[:, :N], omega, h, refine=2)


@pytest.fixture(scope="module", params=list(ROTORS))
def case(request):
    make, h = ROTORS[request.param]
    return make(), h


@pytest.mark.parametrize("rpm", [0.0, 6000.0])
def test_frequencies_damping_and_whirl_match_the_real_fe_reference(case, rpm):
    """The full stationary solve: frequencies 1e-6 (measured 3e-8..7e-8), damping ratios 1e-7
    absolute (1e-9..6e-9), forward fractions 1e-5 (2e-7), the dominant circle's sign; and the
    default (reduced) solve within its own error estimate."""
    rotor, h = case
    lam, fraction = fe_modes(from_rotor(rotor), rpm * RAD, h)
    full = tr.stationary_modes(rotor, rpm=[rpm], cutoff_hz=None)
    order = np.argsort(full.frequency_hz[0, 0].numpy())[:N]
    hz = full.frequency_hz[0, 0].numpy()[order]
    np.testing.assert_allclose(hz, lam.imag / (2 * math.pi), rtol=1e-6)
    np.testing.assert_allclose(full.damping_ratio[0, 0].numpy()[order], -lam.real / np.abs(lam), atol=1e-7)
    np.testing.assert_allclose(full.forward_fraction[0, 0].numpy()[order], fraction, atol=1e-5)
    assert ((fraction > 0.5) == (full.shaft_view_hz[0, 0].numpy()[order] > 0)).all()  # the dominant circle
    default = tr.stationary_modes(rotor, rpm=[rpm])
    o = np.argsort(default.frequency_hz[0, 0].numpy())[:N]
    err = np.abs(default.frequency_hz[0, 0].numpy()[o] / (lam.imag / (2 * math.pi)) - 1)
    assert (err <= 1.5 * default.error_estimate()[0, 0].numpy()[o] + 1e-6).all()


def test_the_reference_converges_like_h_squared():
    """Nested meshes (every element halved): the eigenvalues' differences fall by 4 per halving
    (the element's shear strain is constant), observed order 2.04-2.08 from 0.08 m to 0.02 m."""
    fe = from_rotor(compressor())
    lam = [fe.modes(6000 * RAD, 0.16, refine)[0][:N] for refine in (2, 4, 8)]
    order = np.log2(np.abs(lam[0] - lam[1]) / np.abs(lam[1] - lam[2]))
    assert ((order > 1.95) & (order < 2.15)).all(), order


def test_the_references_gyroscopic_sign():
    """A disk's forward tilt whirl stiffens with speed and the backward one softens (J_d w^2 -/+
    Omega J_p w = k_tilt): a rigid disk on a short stiff shaft, its two tilt modes at 0 and 6000 rpm."""
    fe = from_rotor(tr.Rotor.from_toml(ROOT / "data" / "compressor.toml").rigid_disks())
    rest, spun = (fe.modes(rpm * RAD, 0.04) for rpm in (0.0, 6000.0))
    fractions = fe.forward_fraction(spun[1][:, :N], 6000 * RAD, 0.04)
    hz0, hz = rest[0][:N].imag, spun[0][:N].imag
    # the isotropic rotor's first pair: one forward and one backward circle, split by the spin
    assert fractions[0] < 1e-6 and fractions[1] > 1 - 1e-6
    assert hz[1] > hz0[1] and hz[0] < hz0[0]


def _fe_hz(fe: RealFERotor, rpm: float, h: float, near_hz: float) -> tuple[float, str]:
    """(frequency Hz, whirl) of the reference's mode nearest near_hz at rpm (frequency extrapolated,
    whirl read at the nodes of the finer mesh)."""
    (coarse, _, _), (fine, V, _) = fe.modes(rpm * RAD, h), fe.modes(rpm * RAD, h, refine=2)
    lam = extrapolated(coarse[: 2 * N], fine[: 2 * N])
    k = int(np.argmin(np.abs(lam.imag / (2 * math.pi) - near_hz)))
    whirl = {1: "forward", -1: "backward", 0: "mixed"}[int(fe.whirl(V[:, k : k + 1])[0])]
    return float(lam[k].imag / (2 * math.pi)), whirl


def _coarse_hz(fe: RealFERotor, rpm: float, h: float, near_hz: float) -> float:
    f = fe.modes(rpm * RAD, h)[0][: 2 * N].imag / (2 * math.pi)
    return float(f[np.argmin(np.abs(f - near_hz))])


def test_critical_speeds_match_the_real_fe_reference(case):
    """Each 1X critical speed of the stationary Campbell sweep (the default, reduced solve) is
    where the reference's mode crosses 1X: the reference's miss of the line there, divided by
    the line's and the mode's relative slope, is the critical speed's error: below 5e-6 of it
    (measured 1e-8..1.2e-6: the reduction's own error; the full solve's are 1e-8..4e-7); the
    critical's whirl (forward, backward or mixed) is the reference mode's, read at its nodes."""
    rotor, h = case
    fe = from_rotor(rotor)
    c = tr.campbell(rotor, np.linspace(0.0, 12000.0, 25), form="stationary")
    criticals = c.critical_speeds()[:3]
    assert len(criticals) >= 2
    for cs in criticals:
        f, whirl = _fe_hz(fe, cs.rpm, h, cs.frequency_hz)
        # the slope needs two digits: the coarse mesh's, by a difference
        f1, f2 = (_coarse_hz(fe, cs.rpm * (1 + d), h, cs.frequency_hz) for d in (0.0, 1e-3))
        slope = (f2 - f1) / (cs.rpm * 1e-3) - 1 / 60  # d(f_mode - rpm / 60) / d rpm
        error = (cs.rpm / 60 - f) / slope  # rpm: where the reference's mode meets the line
        assert abs(error) < 5e-6 * cs.rpm, (cs, error)
        assert cs.whirl == whirl


def test_unbalance_response_phasors_match_the_real_fe_reference(case):
    """The response to an unbalance at disk 0 (the stationary form driven at 1X): the phasors of
    x and y at every disk and bearing against the reference's driven solve, extrapolated in h^2:
    within 1e-6 of the largest (measured 3e-8, 4e-8)."""
    rotor, h = case
    fe = from_rotor(rotor)
    me, rpm = 1e-4, np.array([2000.0, 5000.0, 8000.0])
    stations = [float(d.position) for d in rotor.disks] + [float(b.position) for b in rotor.bearings]
    resp = tr.unbalance_response(rotor, tr.Unbalance(me, disk=0), rpm, stations=stations)
    x0 = float(rotor.disks[0].position)
    for s, r in enumerate(rpm):
        force = me * (r * RAD) ** 2
        phasors = []
        for refine in (1, 2):
            xy, nodes = fe.response(r * RAD, h, [(x0, force, -1j * force)], refine=refine)
            phasors.append(xy[[fe.node(nodes, p) for p in stations]])
        want = extrapolated(*phasors)
        got = resp.xy[0, s]
        assert np.abs(got - want).max() < 1e-6 * np.abs(want).max(), (r, np.abs(got - want).max() / np.abs(want).max())
