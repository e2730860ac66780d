"""The solver against closed forms and structural identities (issue 2, items 2-8)."""

import numpy as np
import pytest
import torch
from beam_reference import solid_beam_properties, timoshenko_free_free_hz, timoshenko_pinned_hz
from conftest import PAPER_ROTOR
from plate_reference import spinning_plate_frequencies
from real_form import real_form
from rigid_reference import rigid_rotor_eigenvalues

import torchrotor as tr
from torchrotor import Basis, Bearing, Disk, Material, Rotor, Section
from torchrotor.testing import STEEL
from torchrotor.units import RAD_S_PER_RPM


def _eig_sorted(lam):
    lam = np.asarray(lam)
    return lam[np.lexsort((lam.real.round(6), lam.imag.round(6)))]


# --- item 2: uniform Timoshenko beams ------------------------------------------------------


def test_free_free_timoshenko_beam_matches_the_exact_frequencies():
    L, R = 2.0, 0.1  # L/R = 20: shear and rotary inertia matter
    exact = timoshenko_free_free_hz(5, L, **solid_beam_properties(R, STEEL))  # 225.08, 593.96, ... Hz
    errors = []
    for n in (20, 40):
        rotor = Rotor(material=STEEL, sections=(Section(0.0, L, R),), basis=Basis(n, n, 0, "paper"))
        f = tr.solve(rotor, rpm=[0.0]).lowest(5, "forward").shaft_view_hz[0, 0].numpy()
        errors.append((f - exact) / exact)
    errors = np.array(errors)
    # the free-free functions fit free ends, so convergence is fast, about NS^-3.3
    # (mode 5: 3.5e-5 at 20 + 20 functions, 3.6e-6 at 40 + 40), and from above
    assert np.all(errors > 0) and np.all(errors[1] < 5e-6)
    assert np.all(errors[0] / errors[1] > 6)
    # Euler-Bernoulli would give 4.730^2/(2 pi L^2) sqrt(EI/rhoA) = 254.4 Hz: shear is in the model
    assert exact[0] < 0.9 * 254.4


def test_near_pinned_timoshenko_beam_converges_slowly_from_above():
    L, R = 2.0, 0.1
    exact = timoshenko_pinned_hz(3, L, **solid_beam_properties(R, STEEL))  # 100.67, 389.4, 833.7 Hz
    errors = []
    for n in (10, 20, 40):
        rotor = Rotor(
            material=STEEL,
            sections=(Section(0.0, L, R),),
            bearings=(Bearing(0.0, 1e13), Bearing(L, 1e13)),
            basis=Basis(n, n, 0, "paper"),
        )
        f = tr.solve(rotor, rpm=[0.0]).lowest(3, "forward").shaft_view_hz[0, 0].numpy()
        errors.append((f - exact) / exact)
    errors = np.array(errors)
    assert np.all(errors > 0)  # Rayleigh-Ritz: from above
    # the free-free functions cannot bend at a support: the error falls only ~1/NS1
    # (mode 1: 1.1e-3, 4.0e-4, 1.9e-4 for NS1 = 10, 20, 40; 1e13 N/m springs add ~1e-6)
    assert errors[2, 0] < 3e-4 and errors[2, 2] < 2e-3
    assert 1.5 < errors[1, 0] / errors[2, 0] < 3.0


# --- item 3: real 2N form vs complex N form --------------------------------------------------


@pytest.mark.parametrize("damped", [True, False])
def test_real_and_complex_forms_agree(paper_rotor, damped):
    rotor = paper_rotor.with_basis(family="paper", bending=12, shear=4, disk=2)
    if not damped:
        rotor = rotor.replace(bearings=tuple(b.__class__(b.position, b.k, 0.3 * b.k, 0.0, 0.0) for b in rotor.bearings))
    else:
        rotor = rotor.replace(
            bearings=tuple(b.__class__(b.position, b.k, 0.1 * b.k, b.c, 0.2 * b.c) for b in rotor.bearings)
        )
    system = tr.discretise(rotor)
    rpm = torch.tensor([0.0, 1000.0, 3000.0])
    complex_lam = tr.solve(system, rpm=rpm).eigenvalues[0]
    M, C, K = (t.numpy() for t in real_form(system, rpm * RAD_S_PER_RPM))
    for s in range(len(rpm)):
        n = M.shape[-1]
        A = np.block(
            [[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M[0, s], K[0, s]), -np.linalg.solve(M[0, s], C[0, s])]]
        )
        real_lam = _eig_sorted(np.linalg.eigvals(A))
        lam = complex_lam[s].numpy()
        both = _eig_sorted(np.concatenate([lam, lam.conj()]))
        scale = np.abs(both).max()
        assert np.abs(real_lam - both).max() < 1e-9 * scale


# --- item 4: conservative and damped rotors ---------------------------------------------------


def test_undamped_rotor_has_purely_imaginary_eigenvalues(paper_rotor):
    rotor = paper_rotor.with_basis(family="paper", bending=16, shear=6).replace(
        bearings=tuple(b.__class__(b.position, b.k) for b in paper_rotor.bearings)
    )
    lam = tr.solve(rotor, rpm=torch.linspace(0, 3000, 4)).eigenvalues
    assert (lam.real.abs() <= 1e-9 * lam.abs()).all()


def test_paper_damping_at_rest_gives_no_positive_real_part(paper_rotor):
    lam = tr.solve(paper_rotor, rpm=[0.0]).eigenvalues
    assert (lam.real <= 1e-9 * lam.abs()).all()
    assert (lam.real < 0).sum() > 0.9 * lam.numel()  # the bearings really damp


# --- item 5: rigid rotor, one disk on two bearings ----------------------------------------------


@pytest.mark.parametrize("rpm", [0.0, 3000.0, 12000.0])
def test_rigid_rotor_whirl_with_gyroscopics_and_damping(rpm):
    stiff = Material(7800.0, 2.1e17, 0.3)  # a shaft a million times stiffer than steel
    rotor = Rotor(
        material=stiff,
        sections=(Section(0.0, 1.0, 0.05),),
        disks=(Disk(0.3, 0.05, 0.35, 0.04, material=STEEL),),
        bearings=(Bearing(0.0, 1e7, 2e6, 800.0, 100.0), Bearing(1.0, 2e7, 0.0, 1500.0, 0.0)),
        basis=Basis(10, 4, 0, "paper"),
    )
    omega = rpm * RAD_S_PER_RPM
    exact = rigid_rotor_eigenvalues(rotor, omega)
    modes = tr.solve(rotor, rpm=[rpm])
    lam = modes.stationary_eigenvalues[0, 0].numpy()
    for e in exact:
        # the shaft's flexibility (first bending mode ~1e5 Hz vs rigid ~30 Hz) enters as (f/f_flex)^2
        assert np.abs(lam - e).min() < 1e-6 * abs(e)
    if rpm > 0:  # gyroscopic splitting is really there: forward tilt whirl above backward
        f = np.sort(exact.imag)
        assert not np.isclose(abs(f[0]), abs(f[-1]), rtol=1e-3)


# --- item 6: free spinning rotor ----------------------------------------------------------------


@pytest.mark.parametrize("rpm", [500.0, 3000.0])
def test_free_rotor_keeps_its_tilted_spin_axis_mode(paper_rotor, rpm):
    rotor = paper_rotor.with_basis(family="paper", bending=14, shear=5).replace(bearings=())
    omega = rpm * RAD_S_PER_RPM
    lam = tr.solve(rotor, rpm=[rpm]).eigenvalues[0, 0]
    # a rotor spinning about a tilted, displaced fixed axis: lambda = -j Omega in rotating
    # coordinates (zero for a stationary observer), three times: the tilt and the
    # translation's double root (U = a + b t, a Jordan pair, hence only ~1e-8 accuracy)
    dist = (lam + 1j * omega).abs().sort().values
    assert dist[2] < 1e-6 * omega and dist[3] > 1e-2 * omega


# --- item 7: centrifugal stiffening of a disk on a near-rigid shaft ---------------------------------


def test_disk_on_rigid_shaft_stiffens_like_a_spinning_plate():
    stiff = Material(7800.0, 2.1e16, 0.3)
    a, b, h = 0.05, 0.40, 0.01
    rotor = Rotor(
        material=stiff,
        sections=(Section(0.0, 0.2, a),),
        disks=(Disk(0.1, a, b, h, material=STEEL),),
        bearings=(Bearing(0.0, 1e14), Bearing(0.2, 1e14)),
        basis=Basis(6, 2, 6, "paper"),
    )
    speeds = [0.0, 150.0, 400.0]  # rad/s
    modes = tr.solve(rotor, omega=speeds)
    f_rot = modes.rotating_hz[0].abs()
    found = []
    for s, om in enumerate(speeds):
        ref = spinning_plate_frequencies(a, b, h, STEEL.density, STEEL.youngs_modulus, STEEL.poisson_ratio, om, 1)[
            0
        ] / (2 * np.pi)
        got = f_rot[s][(f_rot[s] - ref).abs().argmin()].item()
        # Ritz with 6 stationary plate modes converges from above; 1e-4 (helper-checked bound)
        assert abs(got - ref) < 1e-4 * ref
        found.append(got)
    assert found[0] < found[1] < found[2] and found[2] > 1.2 * found[0]


# --- item 8: batches and sweeps equal single solves -----------------------------------------------


def test_batch_and_speed_sweep_equal_one_at_a_time(paper_rotor):
    base = paper_rotor.with_basis(family="paper", bending=12, shear=4, disk=2)
    rotors = [base, base.with_value("disks[0].rim_radius", 1.6), base.with_value("bearings[*].k", 1e9)]
    rpm = torch.tensor([0.0, 1200.0, 3000.0])
    batched = tr.solve(rotors, rpm=rpm)
    for i, r in enumerate(rotors):
        for s, speed in enumerate(rpm.tolist()):
            one = tr.solve(r, rpm=[speed])
            a, b = batched.eigenvalues[i, s], one.eigenvalues[0, 0]
            assert (a - b).abs().max() < 1e-12 * b.abs().max()
            fa, fb = batched.strain_energy_fractions()[i, s], one.strain_energy_fractions()[0, 0]
            assert (fa - fb).abs().max() < 1e-9


def test_a_failing_batch_member_is_reported_and_the_others_still_solve(paper_rotor):
    rotor = paper_rotor.with_basis(family="paper", bending=10, shear=3, disk=1)
    system = tr.discretise([rotor] * 3)
    system.stiffness[1, 0, 0] = float("nan")  # member 1 breaks numerically
    for cutoff in (None, 100.0):
        modes = tr.solve(system, rpm=[0.0, 3000.0], cutoff_hz=cutoff)
        assert modes.failed.tolist() == [False, True, False]
        assert "non-finite" in modes.failure_reasons[1]
        f = modes.lowest(3, "forward").shaft_view_hz
        assert torch.isnan(f[1]).all() and torch.isfinite(f[[0, 2]]).all()
    alone = tr.solve(rotor, rpm=[0.0, 3000.0]).lowest(3, "forward").shaft_view_hz[0]
    full = tr.solve(system, rpm=[0.0, 3000.0]).lowest(3, "forward").shaft_view_hz
    assert (full[0] - alone).abs().max() < 1e-12 and (full[2] - alone).abs().max() < 1e-12


def test_an_eigensolver_failure_is_isolated_to_its_member(paper_rotor, monkeypatch):
    import importlib

    solve_module = importlib.import_module("torchrotor.solve.state_space")  # where StateSpace calls eig
    rotor = paper_rotor.with_basis(family="paper", bending=8, shear=2, disk=1)
    system = tr.discretise([rotor, rotor.with_value("bearings[*].k", 1e9), rotor])
    bad = solve_module.StateSpace.of(system).member(1).matrix(torch.zeros(1, 1))
    real_eig = solve_module.eig

    def flaky_eig(A, workers=None, vectors=True):  # LAPACK "fails" on member 1 (and so on the batch)
        if A.shape[0] > 1 or torch.equal(A, bad):
            raise RuntimeError("linalg.eig: the algorithm failed to converge")
        return real_eig(A, workers, vectors)

    monkeypatch.setattr(solve_module, "eig", flaky_eig)
    modes = tr.solve(system, rpm=[0.0])
    assert modes.failed.tolist() == [False, True, False]
    assert "eigensolver failed" in modes.failure_reasons[1]
    alone = tr.solve(rotor, rpm=[0.0]).eigenvalues[0, 0]
    # round-off only (the congruence was done for the batch of three): 2e-12 measured
    assert (modes.eigenvalues[0, 0] - alone).abs().max() < 1e-10 * alone.abs().max()


def test_disk_shaft_coupling_matches_an_exact_kinematics_model():
    """The coupling of an elastic disk to its shaft (the g / M_SD terms, their Omega and Omega^2
    parts, centrifugal stiffening) against tests/coupled_reference.py: a rigid shaft on two
    springs with one annular plate whose kinetic energy comes from exact 3D kinematics by
    automatic differentiation.  Both sides converged (14 disk functions here, 16 radial
    functions there): measured <= 1.2e-6 on the 8 lowest at 0, 100 and 400 rad/s, the rest
    being round-off (the 1e5-times-steel shaft and 14 disk functions make M ill-conditioned:
    a double root at rest splits by 3e-7); with 7 and 10 functions 4e-6 was left.
    Scaling g by 0.97 or flipping the sign of its Omega^2 term moves these by >1e-3."""
    from coupled_reference import rigid_shaft_plate_hz

    stiff, steel = Material(7800.0, 2.1e17, 0.3), Material(7800.0, 2.1e11, 0.3)
    springs = ((0.0, 3e6), (1.0, 5e6))
    rotor = Rotor(
        stiff,
        (Section(0.0, 1.0, 0.05),),
        disks=(Disk(0.3, 0.05, 0.35, 0.006, material=steel),),
        bearings=tuple(Bearing(x, k) for x, k in springs),
        basis=Basis(8, 3, 14, "paper"),
    )
    for omega in (0.0, 100.0, 400.0):
        ref = rigid_shaft_plate_hz(
            omega,
            length=1.0,
            shaft_radius=0.05,
            shaft_density=7800.0,
            disk_x=0.3,
            hub=0.05,
            rim=0.35,
            thickness=0.006,
            density=7800.0,
            youngs=2.1e11,
            poisson=0.3,
            springs=springs,
            n_radial=16,
        )[:8]
        lam = tr.solve(rotor, omega=[omega]).eigenvalues[0, 0].numpy()
        ours = np.sort(np.concatenate([lam.imag, -lam.imag]))  # the real form's conjugate pairs
        ours = ours[ours > 0][:8] / (2 * np.pi)
        np.testing.assert_allclose(ours, ref, rtol=2e-6, err_msg=f"omega = {omega} rad/s")


@pytest.mark.parametrize("cutoff_hz", [None, "ceiling"])
def test_values_only_solve_gives_the_same_eigenvalues_and_no_shapes(cutoff_hz):
    """solve(..., vectors=False) (issue 17: the critical-speed re-solves): the same eigenvalues
    as with vectors, to 1e-10 relative, full and reduced; asking it for shapes is an error."""
    rotor = tr.Rotor.from_toml(PAPER_ROTOR).with_values({"bearings[*].k_cross": 3e8, "bearings[*].c_cross": 1e4})
    rpm = [0.0, 1700.0, 3000.0]
    both = tr.solve(rotor, rpm=rpm, cutoff_hz=cutoff_hz)
    alone = tr.solve(rotor, rpm=rpm, cutoff_hz=cutoff_hz, vectors=False)
    scale = both.eigenvalues.abs().amax(-1, keepdim=True)
    assert float(((alone.eigenvalues - both.eigenvalues).abs() / scale).max()) < 1e-10
    torch.testing.assert_close(alone.shaft_view_hz, both.shaft_view_hz, rtol=1e-10, atol=1e-9)
    with pytest.raises(ValueError, match="vectors=False"):
        alone.lowest(3).strain_energy_fractions()
