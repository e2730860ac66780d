"""The local (piecewise-polynomial) shaft basis: the functions, an independent FE rotor,
convergence on the paper's rotor, free rotors and batches."""

import numpy as np
import pytest
import torch
from beam_reference import solid_beam_properties, timoshenko_free_free_hz
from fe_reference import FERotor, extrapolated_whirl_hz, whirl_hz

import torchrotor as tr
from torchrotor import Basis, Bearing, Disk, Material, Rotor, Section
from torchrotor.basis.local import LocalShaftBasis
from torchrotor.testing import STEEL
from torchrotor.units import RAD_S_PER_RPM


def _local(rotor, elements_per_span):
    return rotor.with_basis(family="local", elements_per_span=elements_per_span)


def _forward(rotor, n=15, rpm=0.0):
    return tr.solve(rotor, rpm=[rpm]).lowest(n, "forward").shaft_view_hz[0, 0].numpy()


def _basis(rotor, elements_per_span=2):
    batch = tr.RotorBatch.stack(_local(rotor, elements_per_span))
    return LocalShaftBasis(batch), batch


# --- the functions ------------------------------------------------------------------------------


def test_knots_and_sizes(paper_rotor):
    basis, _ = _basis(paper_rotor, 2)
    r = paper_rotor
    expected = sorted(
        {0.0, r.length}
        | {s.start for s in r.sections}
        | {d.position for d in r.disks}
        | {b.position for b in r.bearings}
    )
    assert basis.knots[0].tolist() == pytest.approx(expected, abs=1e-12)  # 15 knots, 14 spans
    E = 14 * 2
    assert basis.n_elements == E
    assert basis.n_bending == 2 * (E + 1) + 2 * E  # quintic, C1
    assert basis.n_shear == 4 * E  # quartic, C0, no constant
    assert torch.allclose(basis.element_length.sum(1), torch.tensor([r.length], dtype=torch.float64))


def test_continuity_at_every_node(paper_rotor):
    basis, _ = _basis(paper_rotor, 2)
    x = basis.nodes[:, 1:-1]
    left = torch.nextafter(x, torch.zeros_like(x))  # one ulp left: the left element's t = 1
    jump = lambda f, k: (f(x, k) - f(left, k)).abs().max() / f(x, k).abs().max()  # noqa: E731
    # C1 bending (value and slope), C0 shear: the two elements agree to round-off
    assert jump(basis.bending, 0) < 1e-12 and jump(basis.bending, 1) < 1e-12
    assert jump(basis.shear, 0) < 1e-12
    # curvature and shear strain are free to jump, as E I v1'' and k G A v2' need
    assert jump(basis.bending, 2) > 0.1 and jump(basis.shear, 1) > 0.1


@pytest.mark.parametrize("k", [1, 2, 3])
def test_bending_derivatives_match_finite_differences(paper_rotor, k):
    basis, _ = _basis(paper_rotor, 2)
    mid = (basis.nodes[:, :-1] + basis.nodes[:, 1:]) / 2  # away from the nodes
    x = torch.cat([mid, mid + 0.17 * basis.element_length], dim=1)
    h = 1e-6
    fd = (basis.bending(x + h, k - 1) - basis.bending(x - h, k - 1)) / (2 * h)
    assert (fd - basis.bending(x, k)).abs().max() < 1e-5 * basis.bending(x, k).abs().max()


@pytest.mark.parametrize("k", [1, 2])
def test_shear_derivatives_match_finite_differences(paper_rotor, k):
    basis, _ = _basis(paper_rotor, 2)
    x = (basis.nodes[:, :-1] + basis.nodes[:, 1:]) / 2 + 0.1 * basis.element_length
    h = 1e-6
    fd = (basis.shear(x + h, k - 1) - basis.shear(x - h, k - 1)) / (2 * h)
    assert (fd - basis.shear(x, k)).abs().max() < 1e-5 * basis.shear(x, k).abs().max()


def test_rigid_body_functions_come_first_with_zero_curvature(paper_rotor):
    basis, _ = _basis(paper_rotor, 1)
    x = torch.linspace(0, paper_rotor.length, 301, dtype=torch.float64)[None]
    phi = basis.bending(x)
    assert torch.allclose(phi[:, 0], torch.ones_like(x))
    assert torch.allclose(phi[:, 1], 2 * x / paper_rotor.length - 1)
    assert basis.bending(x, 2)[:, :2].abs().max() == 0.0
    assert basis.shear(x[:, :1], 0).abs().max() == 0.0  # v2(0) = 0: no constant shear


def test_quadrature_is_exact_and_names_the_right_section(paper_rotor):
    basis, batch = _basis(paper_rotor, 2)
    x, w, sec = basis.quadrature(batch)
    xf, wf, _ = basis.quadrature(batch, order=14)
    gram = lambda w, a, b: torch.einsum("bq,biq,bjq->bij", w, a, b)  # noqa: E731
    for f in (lambda x: basis.bending(x), lambda x: basis.bending(x, 1), lambda x: basis.shear(x)):
        both = lambda x: torch.cat([f(x), basis.bending(x)], dim=1)  # noqa: E731  (the degree-10 products)
        exact, ours = gram(wf, both(xf), both(xf)), gram(w, both(x), both(x))
        assert (ours - exact).abs().max() < 1e-13 * exact.abs().max()
    start, end = batch.section_start.gather(1, sec), batch.section_end.gather(1, sec)
    assert ((x > start) & (x < end)).all()
    assert abs(w.sum() - paper_rotor.length) < 1e-12


def test_mass_matrix_is_well_conditioned(paper_rotor):
    for eps in (1, 4):
        M = tr.discretise(_local(paper_rotor.rigid_disks(), eps)).mass[0]
        d = M.diagonal().sqrt()
        ev = torch.linalg.eigvalsh(M / d[:, None] / d)
        # measured 1.3e5 and 1.4e5 (the paper basis at 80/40: 5.7e4); the smallest is
        # v1 = -v2 ~ x: no displacement, only the rotary inertia rho I
        assert ev.max() / ev.min() < 1e6


# --- the independent FE model ----------------------------------------------------------------------


def _fe_rotor(rotor: Rotor) -> FERotor:
    kappa = rotor.shear_coefficients()
    sections = []
    for i, s in enumerate(rotor.sections):
        m = rotor.section_material(i)
        sections.append(
            (
                s.start,
                s.end,
                m.youngs_modulus * s.second_moment,
                kappa[i] * m.shear_modulus * s.area,
                m.density * s.area,
                m.density * s.second_moment,
            )
        )
    disks = [
        (d.position, rotor.disk_mass(i), rotor.disk_diametral_inertia(i), rotor.disk_polar_inertia(i))
        for i, d in enumerate(rotor.disks)
    ]
    bearings = [(b.position, b.k, b.k_cross, b.c, b.c_cross) for b in rotor.bearings]
    return FERotor(sections, disks, bearings)


def test_fe_reference_matches_the_exact_free_free_beam():
    L, R = 2.0, 0.1
    p = solid_beam_properties(R, STEEL)
    exact = timoshenko_free_free_hz(5, L, **p)
    fe = FERotor([(0.0, L, p["EI"], p["kGA"], p["rhoA"], p["rhoI"])])
    coarse, plain = (whirl_hz(fe.eigenvalues(0.0, h), 5, "forward") for h in (0.04, 0.02))
    extrapolated = (4 * plain - coarse) / 3  # as extrapolated_whirl_hz does
    # the element's shear strain is constant: error ~h^2 (mode 5: 3.7e-4 at h = 2 cm),
    # Richardson removes it (2.3e-6)
    assert np.abs(plain / exact - 1).max() < 5e-4
    assert np.abs(extrapolated / exact - 1).max() < 5e-6


@pytest.mark.parametrize("rpm", [0.0, 6000.0])
def test_fe_reference_gyroscopic_sign_on_a_rigid_rotor(rpm):
    # a near-rigid shaft, a disk at mid-span on two equal bearings: the tilt decouples,
    # J_d w^2 - Omega J_p w - k_t = 0 with k_t = 2 k (L/2)^2; the forward root rises with Omega
    L, R, k = 1.0, 0.05, 1e7
    stiff = Material(7800.0, 2.1e17, 0.3)
    disk = Disk(0.5, 0.05, 0.35, 0.04, material=STEEL)
    rotor = Rotor(
        material=stiff, sections=(Section(0.0, L, R),), disks=(disk,), bearings=(Bearing(0.0, k), Bearing(L, k))
    )
    omega = rpm * RAD_S_PER_RPM
    sec = rotor.sections[0]
    rhoA, rhoI = stiff.density * sec.area, stiff.density * sec.second_moment
    Jd = rotor.disk_diametral_inertia(0) + rhoA * L**3 / 12 + rhoI * L
    Jp = rotor.disk_polar_inertia(0) + 2 * rhoI * L
    kt = 2 * k * (L / 2) ** 2
    forward = (omega * Jp + np.sqrt((omega * Jp) ** 2 + 4 * Jd * kt)) / (2 * Jd) / (2 * np.pi)
    fe = whirl_hz(_fe_rotor(rotor).eigenvalues(omega, 0.1), 2, "forward")
    assert np.abs(fe - forward).min() < 1e-6 * forward
    if rpm:
        assert forward > 1.3 * np.sqrt(kt / Jd) / (2 * np.pi)


@pytest.mark.parametrize("rpm", [0.0, 3000.0])
def test_local_basis_matches_the_fe_rotor(paper_rotor, rpm):
    """The paper's rotor, rigid disks, its damped bearings: 15 forward and 15 backward whirl
    frequencies against the FE model, Richardson-extrapolated from 20 cm and 10 cm elements."""
    rotor = paper_rotor.rigid_disks()
    ref = extrapolated_whirl_hz(_fe_rotor(rotor), rpm * RAD_S_PER_RPM, 15, h=0.2)
    modes = tr.solve(_local(rotor, 2), rpm=[rpm])  # 226 complex dofs
    for whirl in ("forward", "backward"):
        ours = modes.lowest(15, whirl).shaft_view_hz[0, 0].numpy()
        err = np.abs(ours / ref[whirl] - 1).max()
        # the issue asks for 0.1 %; measured 1.2e-6 (0 rpm) and 1.5e-6 (3000 rpm), about
        # the FE reference's own error
        assert err < 1e-3
        assert err < 1e-5


# --- convergence on the paper's rotor with flexible disks ---------------------------------------------


def test_paper_rotor_converges_to_a_tenth_of_a_percent_within_150_dofs(paper_rotor):
    paper_rotor = paper_rotor.with_basis(disk=2)  # flexible disks, the paper's ND
    fine = _forward(_local(paper_rotor, 3))  # 346 complex dofs, converged to 1.4e-7
    sizes, errors = [], []
    for eps in (1, 2):
        rotor = _local(paper_rotor, eps)
        sizes.append(tr.discretise(rotor).layout.n)
        errors.append(np.abs(_forward(rotor) / fine - 1).max())
    # against elements_per_span = 8 (906 dofs): 122 dofs 9.5e-4 (mode 15), 234 dofs 3.2e-6
    assert sizes == [122, 234]
    assert errors[0] < 1e-3 and errors[1] < 1e-5


def test_paper_basis_at_26_10_is_far_above_the_continuum(paper_rotor):
    """The issue's numbers: with rigid disks the paper's 26/10 basis is 1 to 33 % high."""
    rotor = paper_rotor.rigid_disks()
    converged = _forward(_local(rotor, 2))  # 226 dofs, within 3.2e-6
    err = _forward(rotor.with_basis(**{**tr.PAPER_BASIS, "disk": 0})) / converged - 1
    assert err.min() > 0.009 and err.max() < 0.34 and abs(err[1] - 0.113) < 0.002
    assert err.max() > 0.33  # mode 15: 33.2 %


# --- free rotors ----------------------------------------------------------------------------------


@pytest.mark.parametrize("rpm", [500.0, 3000.0])
def test_free_rotor_rigid_body_modes(paper_rotor, rpm):
    rotor = _local(paper_rotor, 1).replace(bearings=())
    omega = rpm * RAD_S_PER_RPM
    lam = tr.solve(rotor, rpm=[rpm]).eigenvalues[0, 0]
    # tilt and the translation's double root at lambda = -j Omega (rotating frame), as with
    # the paper basis (tests/test_solver.py).  The double root is a Jordan pair, split by
    # round-off like sqrt(eps |A|): 8e-8 and 4e-7 Omega here, 1e-8 with the paper's 14/5
    dist = (lam + 1j * omega).abs().sort().values
    assert dist[0] < 1e-10 * omega
    assert dist[2] < 1e-5 * omega and dist[3] > 1e-2 * omega


def test_free_free_beam_agrees_with_the_paper_basis_and_the_exact_solution():
    L, R = 2.0, 0.1
    exact = timoshenko_free_free_hz(5, L, **solid_beam_properties(R, STEEL))
    rotor = Rotor(material=STEEL, sections=(Section(0.0, L, R),), basis=Basis(40, 40, 0, "paper"))
    paper = _forward(rotor, 5)
    local_modes = tr.solve(_local(rotor, 12), rpm=[0.0])  # 98 complex dofs
    local = local_modes.lowest(5, "forward").shaft_view_hz[0, 0].numpy()
    assert np.abs(local / paper - 1).max() < 1e-5  # measured 3.2e-6 (the paper's error)
    assert np.abs(local / exact - 1).max() < 1e-6  # measured 3.3e-7
    assert (local_modes.eigenvalues[0, 0].abs() == 0).sum() == 4  # rigid modes exactly zero at rest


# --- batches ---------------------------------------------------------------------------------------


def test_batch_with_different_disk_positions_equals_one_at_a_time(paper_rotor):
    base = _local(paper_rotor, 1)
    other = base.with_values({"disks[0].position": 2.9, "disks[3].position": 7.6, "bearings[1].k": 1.5e9})
    rpm = torch.tensor([0.0, 3000.0])
    batched = tr.solve([base, other], rpm=rpm)
    assert not torch.equal(batched.system.shaft_basis.nodes[0], batched.system.shaft_basis.nodes[1])
    for i, r in enumerate((base, other)):
        one = tr.solve(r, rpm=rpm)
        a, b = batched.eigenvalues[i], one.eigenvalues[0]
        assert (a - b).abs().max() < 1e-12 * b.abs().max()


def test_batch_members_with_different_knot_counts_are_refused(paper_rotor):
    base = _local(paper_rotor, 1)
    merged = base.with_value("disks[0].position", paper_rotor.bearings[0].position)  # disk on a bearing
    tr.solve(merged, rpm=[0.0])  # alone: fine
    with pytest.raises(ValueError, match=r"rotors\[1\] has 14 distinct knots .* rotors\[0\] has 15"):
        tr.solve([base, merged], rpm=[0.0])


def test_extra_knots_split_their_span_and_are_checked_by_name(paper_rotor):
    """basis.extra_knots (where a load acts, issue 24 item 11): each is a knot; duplicates and one
    on a knot already (x = 0) merge; elements given per span of the rotor's own knots are shared
    by length between the pieces (span [4.399, 6.185] m of 4 elements cut at 5.3: ceil of 2.02
    and 1.98)."""
    counts = (1,) * 4 + (4,) + (1,) * 9
    rotor = _local(paper_rotor, counts).with_basis(extra_knots=[5.3, 5.3, 0.0])
    assert rotor.basis.extra_knots == (0.0, 5.3)
    assert Rotor.from_toml_string(rotor.to_toml_string()) == rotor
    basis = LocalShaftBasis(tr.RotorBatch.stack(rotor))
    assert basis.knots[0, 4:7].tolist() == [4.399, 5.3, 6.185] and basis.knots.shape[1] == 16
    assert basis.elements_per_span == (1,) * 4 + (3, 2) + (1,) * 9
    for bad, message in (
        ([float("nan")], r"basis.extra_knots\[0\] = nan: must be a finite position"),
        ([30.0], "must lie on the"),
    ):
        with pytest.raises(tr.RotorValidationError, match=message):
            rotor.with_basis(extra_knots=bad)
