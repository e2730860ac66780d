"""Odd but legal rotors solve correctly (issue 7): each test compares numbers with a limit, a
closed form or another configuration, with the tolerance it states.

A uniform steel shaft (L = 2 m, R = 0.05 m) is the workhorse: its exact pinned-pinned
Timoshenko frequencies are closed-form (beam_reference), and its rigid-body limits are too.
"""

import math

import numpy as np
import pytest
import torch
from beam_reference import timoshenko_pinned_hz
from plate_reference import spinning_plate_frequencies
from rigid_reference import rigid_rotor_eigenvalues

import torchrotor as tr
from torchrotor import Basis, Bearing, Disk, Material, Rotor, RotorValidationError, Section
from torchrotor.testing import STEEL

L, R = 2.0, 0.05
AREA, INERTIA = math.pi * R**2, math.pi * R**4 / 4
MASS = STEEL.density * AREA * L
J_T = MASS * L**2 / 12 + STEEL.density * INERTIA * L  # transverse inertia about the centre
J_P = 2 * STEEL.density * INERTIA * L  # polar inertia
SHAFT = (Section(0.0, L, R),)


def _beam(mat=STEEL):
    kappa = 6 * (1 + mat.poisson_ratio) / (7 + 6 * mat.poisson_ratio)
    return dict(
        EI=mat.youngs_modulus * INERTIA,
        kGA=kappa * mat.shear_modulus * AREA,
        rhoA=mat.density * AREA,
        rhoI=mat.density * INERTIA,
    )


def _undamped_omegas(modes, member=0, speed=0):
    """At rest and undamped the eigenvalues are +-j w: the w (rad/s), ascending, each once."""
    w = modes.eigenvalues[member, speed].imag.abs().sort().values
    return w[::2]


# --- no bearings: free-free --------------------------------------------------------------------------


def test_free_free_rigid_body_modes_come_first_at_zero_and_do_not_break_sorting():
    rotor = Rotor(STEEL, SHAFT, basis=Basis(12, 6, 0, "paper"))
    modes = tr.solve(rotor, rpm=[0.0])
    f = modes.shaft_view_hz[0, 0]
    # translation and tilt of the free body: lambda = 0, twice each (Jordan pairs); at rest
    # their rows of K are exactly zero, so they come out at 0 (exactly, with this LAPACK)
    assert (f[:4].abs() < 1e-9).all() and (modes.whirl[0, 0, :4] == 0).all()
    assert (f[4:].abs() > 100).all()
    assert (f.abs()[1:] >= f.abs()[:-1] - 1e-7).all()  # sorted on a 1e-7 Hz grid
    # forward and backward skip them and start at the first elastic mode
    fwd = modes.lowest(3, "forward").shaft_view_hz[0, 0]
    bwd = modes.lowest(3, "backward").shaft_view_hz[0, 0]
    assert torch.allclose(fwd, -bwd, rtol=1e-12, atol=0)
    assert 114.0 < fwd[0] < 115.0  # 4.73^2 / (2 pi L^2) sqrt(EI / rho A) = 118.4 Hz without shear


def test_free_spinning_rotor_has_its_rigid_gyroscopic_nutation():
    rotor = Rotor(STEEL, SHAFT, basis=Basis(10, 4, 0, "paper"))
    rpm = torch.tensor([3000.0, 12000.0])
    modes = tr.solve(rotor, rpm=rpm)
    nutation = rpm / 60 * J_P / J_T  # rigid free body: Omega J_p / J_t, forward
    for s in range(2):
        f = modes.shaft_view_hz[0, s]
        # the shaft's flexibility enters as ~(f / 115 Hz)^2 times a shape factor: 5e-7 at
        # 3000 rpm (0.19 Hz), 9e-6 at 12000 rpm (0.75 Hz)
        assert (f - nutation[s]).abs().min() < 3e-5 * nutation[s]
        # three modes at zero shaft-view frequency (fixed tilted axis, translation Jordan pair),
        # accurate only to sqrt(eps) (~1e-7 Hz) since the pair is defective; nothing in between
        assert (f.abs() < 1e-5).sum() == 3
        assert ((f.abs() > 1e-5) & (f.abs() < 0.9 * nutation[s])).sum() == 0


def test_free_spinning_rotor_lowest_forward_skips_the_rigid_body_modes():
    """The free body's translation is a defective (Jordan) pair: round-off moves it ~sqrt(eps)
    off zero (+-1.4e-7 Hz at 3000 rpm); it must still count as non-whirling."""
    rotor = Rotor(STEEL, SHAFT, basis=Basis(10, 4, 0, "paper"))
    modes = tr.solve(rotor, rpm=[3000.0])
    assert (modes.whirl[0, 0, :3] == 0).all()
    first = modes.lowest(1, "forward").shaft_view_hz[0, 0, 0]
    assert abs(first - 50.0 * J_P / J_T) < 1e-5 * first  # the nutation, not a rounding residue


def test_free_spinning_undamped_rotor_is_not_reported_unstable():
    """The same Jordan pair splits in a complex direction (Re(lambda) up to 2e-5 1/s at
    lambda = -j Omega): a conservative free rotor must not read as unstable."""
    rotor = Rotor(STEEL, SHAFT, basis=Basis(10, 4, 0, "paper"))
    modes = tr.solve(rotor, rpm=[300.0, 3000.0, 12000.0])
    assert not modes.unstable.any()


# --- one bearing ------------------------------------------------------------------------------------


@pytest.mark.parametrize("x, k", [(0.6, 1e6), (0.6, 1e9), (0.0, 1e9), (1.0, 1e12)])
def test_single_bearing_interlaces_with_the_free_free_rotor(x, k):
    """One spring is a rank-one stiffening: w_i(free) <= w_i(spring) <= w_(i+1)(free) for every i
    (Cauchy interlacing of K + k phi phi^T against K, same M).  One rigid motion is left: the
    rotation about the bearing, at zero."""
    rotor = Rotor(STEEL, SHAFT, basis=Basis(12, 6, 0, "paper"))
    both = tr.solve([rotor.replace(bearings=(Bearing(x, 0.0),)), rotor.replace(bearings=(Bearing(x, k),))], rpm=[0.0])
    free, one = _undamped_omegas(both, 0), _undamped_omegas(both, 1)
    scale = free.max()
    tol = 1e-10 * scale
    assert (free[:2] < tol).all() and (free[2:] > 100).all()  # two rigid motions when free
    assert one[0] < tol and one[1] > 10  # one left on a single bearing
    assert (one >= free - tol).all() and (one[:-1] <= free[1:] + tol).all()
    if x == L / 2:
        # antisymmetric free-free modes have no displacement at the centre: a central pin
        # leaves them alone, exactly (the free-free functions are (anti)symmetric about L/2)
        for w in free[3::2][:3]:  # the 312, 975, 1927 Hz modes
            assert (one - w).abs().min() < 1e-10 * w


# --- very soft and very stiff bearings -----------------------------------------------------------------

K_SWEEP = [1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12]


@pytest.fixture(scope="module")
def bearing_sweep():
    basis = Basis(20, 20, 0, "paper")
    rotors = [Rotor(STEEL, SHAFT, bearings=(Bearing(0.0, k), Bearing(L, k)), basis=basis) for k in K_SWEEP]
    rotors.append(Rotor(STEEL, SHAFT, bearings=(Bearing(0.0, 0.0), Bearing(L, 0.0)), basis=basis))  # free
    return tr.solve(rotors, rpm=[0.0])


def test_bearing_stiffness_sweep_is_finite_ordered_and_monotone(bearing_sweep):
    f = bearing_sweep.lowest(12, "forward").shaft_view_hz[:-1, 0]  # (k, mode)
    assert torch.isfinite(f).all() and (f > 0).all()
    assert (f[:, 1:] >= f[:, :-1] - 1e-7).all()  # ordered per rotor
    # stiffer springs raise every frequency (Courant-Fischer: K grows, M is the same)
    assert (f[1:] >= f[:-1] * (1 - 1e-12)).all()
    assert not bearing_sweep.failed.any() and not bearing_sweep.unstable.any()


def test_soft_bearings_tend_to_the_free_free_limit(bearing_sweep):
    f = bearing_sweep.lowest(8, "forward").shaft_view_hz[:, 0]
    free = bearing_sweep.lowest(6, "forward").shaft_view_hz[-1, 0]
    # the two rigid-body modes on springs: bounce sqrt(2k/m) and rock sqrt(2k (L/2)^2 / J_t)
    errors = []
    for i, k in enumerate(K_SWEEP[:2]):
        rigid = torch.tensor([math.sqrt(2 * k / MASS), math.sqrt(2 * k * (L / 2) ** 2 / J_T)], dtype=torch.float64) / (
            2 * math.pi
        )
        errors.append(((f[i, :2] - rigid) / rigid).abs())
    # the beam's flexibility lowers them by ~ (f_rigid / f_elastic)^2, so the error is ~ k
    assert (errors[0] < 1e-4).all() and torch.allclose(
        errors[1] / errors[0], torch.tensor(10.0, dtype=torch.float64), rtol=0.05
    )
    # and the elastic modes are the free-free ones, moved by first-order perturbation
    # ~ k phi(0)^2 / (m w^2): 6e-5 at 1e3 N/m for the first mode, linear in k
    shift = (f[:2, 2:] - free) / free
    assert (shift > 0).all() and (shift[0] < 1e-4).all()
    assert torch.allclose(shift[1] / shift[0], torch.tensor(10.0, dtype=torch.float64), rtol=0.01)


def test_stiff_bearings_tend_to_the_pinned_limit(bearing_sweep):
    f = bearing_sweep.lowest(3, "forward").shaft_view_hz[:, 0]
    exact = torch.tensor(timoshenko_pinned_hz(3, L, **_beam()))  # 50.79, 201.3, 446.6 Hz
    err = (f[K_SWEEP.index(1e12)] - exact) / exact
    # Rayleigh-Ritz from above; the free-free functions bend badly at a support (error ~ 1/NS1,
    # see test_solver), 1.3e-4, 4.9e-4 and 1.1e-3 with NS1 = 20.  1e12 N/m springs are
    # 1e7 stiffer than the beam (EI/L^3 = 1.3e5 N/m): they add < 1e-6.
    assert (err > 0).all() and (err < 2e-3).all()
    # and they converge: the gap to the pinned limit shrinks like 1/k once k >> EI/L^3
    gap = f[K_SWEEP.index(1e12), 0] - f[K_SWEEP.index(1e10) : K_SWEEP.index(1e12), 0]
    assert gap[0] > 5 * gap[1] > 0


# --- a bearing exactly at a disk, a disk at a shaft end ---------------------------------------------


SMALL_PAPER_BASIS = Basis(12, 4, 0, "paper")


def _disk_rotor(disk_x, bearings, stiff=False, basis=SMALL_PAPER_BASIS):
    shaft = Material(7800.0, 2.1e17, 0.3) if stiff else STEEL
    return Rotor(shaft, SHAFT, disks=(Disk(disk_x, R, 0.3, 0.04, material=STEEL),), bearings=bearings, basis=basis)


def test_bearing_exactly_at_a_disk_is_continuous_with_a_bearing_beside_it():
    bearings = lambda x: (Bearing(x, 5e7, 0.0, 2e3), Bearing(L, 5e7, 0.0, 2e3))  # noqa: E731
    x = 0.7
    rotors = [_disk_rotor(x, bearings(x + dx), basis=Basis(12, 4, 2, "paper")) for dx in (0.0, -1e-7, 1e-7)]
    modes = tr.solve(rotors, rpm=[0.0, 3000.0])
    lam = modes.eigenvalues
    assert torch.isfinite(lam).all()
    # the eigenvalues move smoothly: a 1e-7 m shift changes them by ~1e-7 relative, no jump
    for other in (1, 2):
        assert ((lam[other] - lam[0]).abs() / lam[0].abs()).max() < 1e-5


@pytest.mark.parametrize("end", ["left", "right"])
def test_overhung_disk_at_a_shaft_end_matches_the_rigid_rotor(end):
    x = 0.0 if end == "left" else L
    bearings = (Bearing(0.5, 2e7, 0.0, 800.0), Bearing(1.5, 2e7, 0.0, 800.0))
    rotor = _disk_rotor(x, bearings, stiff=True)
    rpm = torch.tensor([0.0, 6000.0])
    modes = tr.solve(rotor, rpm=rpm)
    for s, speed in enumerate(rpm.tolist()):
        lam = modes.stationary_eigenvalues[0, s].numpy()
        for e in rigid_rotor_eigenvalues(rotor, speed * 2 * math.pi / 60):
            # shaft flexibility (first bending ~1e5 Hz vs rigid modes ~50 Hz) enters as (f/f_flex)^2
            assert np.abs(lam - e).min() < 1e-6 * abs(e)


def test_disks_at_both_ends_mirror_each_other():
    bearings = (Bearing(0.3, 5e7, 1e6, 2e3, 10.0), Bearing(L - 0.3, 5e7, 1e6, 2e3, 10.0))
    left, right = (_disk_rotor(x, bearings, basis=Basis(10, 4, 1, "paper")) for x in (0.0, L))
    modes = tr.solve([left, right], rpm=[0.0, 3000.0])
    lam = modes.eigenvalues
    assert ((lam[1] - lam[0]).abs() / lam[0].abs()).max() < 1e-9


# --- a very thin disk --------------------------------------------------------------------------------


def test_very_thin_disk_keeps_its_plate_frequency_and_stiffens_with_spin():
    a, b = 0.05, 0.40
    shaft = Material(7800.0, 2.1e13, 0.3)  # 100x steel: the disk is nearly clamped
    speeds = [0.0, 50.0, 150.0]  # rad/s

    def disk_hz(h, nd):
        rotor = Rotor(
            shaft,
            (Section(0.0, 0.2, a),),
            disks=(Disk(0.1, a, b, h, material=STEEL),),
            bearings=(Bearing(0.0, 1e11), Bearing(0.2, 1e11)),
            basis=Basis(6, 2, nd, "paper"),
        )
        return tr.solve(rotor, omega=speeds).rotating_hz[0].abs()

    refs = [
        spinning_plate_frequencies(a, b, 1e-3, STEEL.density, STEEL.youngs_modulus, STEEL.poisson_ratio, om, 1)[0]
        / (2 * math.pi)
        for om in speeds
    ]
    errors = {}
    for nd in (4, 8):
        f = disk_hz(1e-3, nd)
        errors[nd] = [((f[s] - ref).abs().min() / ref).item() for s, ref in enumerate(refs)]
    # at rest the plate mode is exact (error ~1e-7 from the shaft coupling); with spin the
    # centrifugal membrane stress dominates (5.9 Hz -> 25.9 Hz at 150 rad/s) and the stationary
    # plate modes converge to it from above: 6e-4 with 4, 5e-5 with 8 of them
    assert errors[8][0] < 1e-6 and errors[8][1] < 1e-5 and errors[8][2] < 1e-4
    assert errors[8][2] < errors[4][2] / 5
    assert refs[2] > 4 * refs[0]


@pytest.mark.parametrize("ratio", [0.005, 0.001])
def test_disk_with_a_small_hub_keeps_its_plate_frequency(ratio):
    """The disk's matrices in its own exact modes must be M = I and K = diag(w^2), whatever a/b:
    a disk of 1 m on a 10 mm shaft (a/b = 0.01) is legal."""
    from torchrotor.basis.disk import disk_modes

    modes = disk_modes(ratio, 1.0, 0.01, STEEL.density, STEEL.youngs_modulus, STEEL.poisson_ratio, 2)
    mats = modes.matrices()
    assert np.abs(mats.mass - np.eye(2)).max() < 1e-9
    assert np.abs(np.sqrt(np.diag(mats.elastic)) / modes.omegas - 1).max() < 1e-9


# --- zero speed: repeated eigenvalues -----------------------------------------------------------------


def test_symmetric_rotor_at_rest_gives_equal_forward_and_backward_pairs():
    bearings = (Bearing(0.2, 1e8), Bearing(L - 0.2, 1e8))
    disks = (Disk(0.6, R, 0.3, 0.04), Disk(L - 0.6, R, 0.3, 0.04))
    rotor = Rotor(STEEL, SHAFT, disks=disks, bearings=bearings, basis=Basis(12, 4, 2, "paper"))
    modes = tr.solve(rotor, rpm=[0.0, 1e-3])
    f, whirl = modes.shaft_view_hz[0], modes.whirl[0]
    # at rest each frequency is a +-pair (one forward and one backward whirl, the v and w planes
    # of the real form): sorted backward first, then forward, equal to round-off
    assert torch.equal(whirl[0], torch.tensor([-1.0, 1.0] * (modes.n_modes // 2)))
    assert ((f[0, 1::2] + f[0, 0::2]).abs() <= 1e-9 * f[0, 1::2]).all()
    fwd, bwd = modes.lowest(10, "forward"), modes.lowest(10, "backward")
    assert torch.allclose(fwd.shaft_view_hz[0, 0], -bwd.shaft_view_hz[0, 0], rtol=1e-9, atol=0)
    # a tiny spin splits each pair (gyroscopics) without reordering: backward below forward
    assert torch.equal(whirl[1], whirl[0])
    assert ((f[1].abs() - f[0].abs()).abs() < 1e-4 * f[0].abs()).all()
    # the two pair members are distinct modes: both solve eq. (17) to round-off
    assert (modes.residual()[0] < 1e-10).all()


def test_two_identical_disks_give_two_independent_disk_modes():
    """Two equal disks on a nearly rigid shaft: their plate modes are (nearly) repeated
    eigenvalues; the solver must return two independent modes, not the same one twice."""
    shaft = Material(7800.0, 2.1e13, 0.3)
    disks = (Disk(0.6, R, 0.4, 0.005, material=STEEL), Disk(L - 0.6, R, 0.4, 0.005, material=STEEL))
    rotor = Rotor(
        shaft, SHAFT, disks=disks, bearings=(Bearing(0.0, 1e11), Bearing(L, 1e11)), basis=Basis(10, 4, 2, "paper")
    )
    modes = tr.solve(rotor, rpm=[0.0])
    from torchrotor.basis.disk import disk_modes

    plate = disk_modes(R, 0.4, 0.005, STEEL.density, STEEL.youngs_modulus, STEEL.poisson_ratio, 1).frequencies_hz[0]
    f = modes.shaft_view_hz[0, 0]
    pair = ((f - plate).abs() < 1e-4 * plate).nonzero().flatten()  # forward only: f > 0
    assert len(pair) == 2, f[:8]
    Z = modes.vectors[0, 0][:, pair]
    assert torch.linalg.svdvals(Z).min() > 0.5  # unit vectors, ~orthogonal
    energy = modes.strain_energy_fractions()[0, 0][pair]
    parts = modes.part_names
    # between them the two modes hold all of each disk's strain energy
    assert torch.allclose(energy[:, parts.index("disk_0")].sum(), torch.tensor(1.0, dtype=torch.float64), atol=1e-4)
    assert torch.allclose(energy[:, parts.index("disk_1")].sum(), torch.tensor(1.0, dtype=torch.float64), atol=1e-4)
    assert (modes.residual()[0, 0, pair] < 1e-10).all()


# --- cross-coupled bearings that destabilise the rotor -----------------------------------------------


def _cylindrical_rotor(k_cross):
    """A nearly rigid symmetric rotor, bearings at both ends: its cylindrical (bounce) mode
    m U'' + 2 c U' + 2 (k - j k_x) U = 0 loses stability at k_x = c sqrt(2 k / m), exactly."""
    shaft = Material(7800.0, 2.1e17, 0.3)
    bearing = lambda x: Bearing(x, 1e7, k_cross, 1e3)  # noqa: E731
    return Rotor(
        shaft,
        SHAFT,
        disks=(Disk(L / 2, R, 0.3, 0.04, material=STEEL),),
        bearings=(bearing(0.0), bearing(L)),
        basis=Basis(10, 4, 0, "paper"),
    )


def test_cross_coupling_destabilises_at_the_closed_form_threshold():
    probe = _cylindrical_rotor(0.0)
    m = MASS + probe.disk_mass(0)
    w_c = math.sqrt(2 * 1e7 / m)
    w_t = math.sqrt(2 * 1e7 * (L / 2) ** 2 / (J_T + probe.disk_diametral_inertia(0)))
    assert w_c < w_t  # the bounce mode goes first
    threshold = 1e3 * w_c
    rotors = [_cylindrical_rotor(f * threshold) for f in (0.0, 0.97, 1.03, 30.0)]
    modes = tr.solve(rotors, rpm=[0.0])
    unstable = modes.unstable[:, 0]
    assert unstable.sum(-1).tolist()[:3] == [0, 0, 1] and unstable[3].sum() >= 2  # 30x: the tilt mode too
    # reported, not hidden: a positive real part, negative damping ratio and log decrement,
    # forward whirl, and lowest() still lists it
    for i in (2, 3):
        lam = modes.eigenvalues[i, 0][unstable[i]]
        assert (lam.real > 0).all()
        assert (modes.damping_ratio[i, 0][unstable[i]] < 0).all()
        assert (modes.log_decrement[i, 0][unstable[i]] < 0).all()
        assert (modes.whirl[i, 0][unstable[i]] == 1).all()
        first = modes.lowest(1, "forward")
        assert first.unstable[i, 0, 0]
        # the eigenvalue is the rigid rotor's, with cross-coupling; the shaft's flexibility
        # (first bending ~1.2e5 rad/s under the disk) enters as (|lambda|/w_flex)^2 ~ 1e-6
        exact = rigid_rotor_eigenvalues(rotors[i], 0.0)
        for e in lam.numpy():
            assert np.abs(exact - e).min() < 1e-5 * abs(e)


def test_large_cross_coupling_on_the_paper_rotor_is_reported(paper_rotor):
    rotor = paper_rotor.with_basis(family="paper", bending=10, shear=4, disk=1).with_value("bearings[*].k_cross", 2e9)
    modes = tr.solve(rotor, rpm=[0.0, 3000.0])
    unstable = modes.unstable
    assert unstable.any(-1).all()  # at both speeds
    lam = modes.eigenvalues[unstable]
    assert (lam.real > 1e-4 * lam.abs()).all()  # clearly, not round-off (the flag needs 1e-9)
    assert (modes.log_decrement[unstable] < 0).all() and (modes.damping_ratio[unstable] < 0).all()
    rows = modes.table(0, 1, n_modes=modes.n_modes, whirl=None)
    assert sum(r["damping_ratio"] < 0 for r in rows) == int(unstable[0, 1].sum())


# --- a batch member that fails numerically -----------------------------------------------------------

STEEL_TABLE = {"density": 7700.0, "youngs_modulus": 1.9e11, "poisson_ratio": 0.3}


def _batch_with_a_failing_member(paper_rotor, basis=(10, 4, 1)):
    """A shaft 1e15 times lighter than its (steel) disks is a legal rotor whose mass matrix is
    not positive definite in float64 (the disks' rigid-body terms alone have rank 8)."""
    good = paper_rotor.with_basis(family="paper", bending=basis[0], shear=basis[1], disk=basis[2]).with_value(
        "disks[*].material", STEEL_TABLE
    )
    return [good, good.with_value("bearings[*].k", 1e9), good.with_value("material.density", 1e-12)]


def test_a_valid_rotor_that_fails_numerically_is_reported_and_the_batch_still_solves(paper_rotor):
    batch = _batch_with_a_failing_member(paper_rotor)
    rpm = [0.0, 3000.0]
    modes = tr.solve(batch, rpm=rpm)
    assert modes.failed.tolist() == [False, False, True]
    assert modes.failure_reasons[:2] == (None, None)
    assert "positive definite" in modes.failure_reasons[2]
    assert torch.isnan(modes.eigenvalues[2]).all()
    f = modes.lowest(5, "forward").shaft_view_hz
    assert torch.isnan(f[2]).all()
    for i in (0, 1):
        alone = tr.solve(batch[i], rpm=rpm).lowest(5, "forward").shaft_view_hz[0]
        assert torch.isfinite(f[i]).all() and (f[i] - alone).abs().max() < 1e-12 * alone.abs().max()


def test_a_failing_member_does_not_change_how_the_others_are_reduced(paper_rotor):
    batch = _batch_with_a_failing_member(paper_rotor, basis=(26, 10, 2))
    alone = tr.solve(batch[:2], rpm=[0.0], cutoff_hz=10.0, margin=4.0)
    mixed = tr.solve(batch, rpm=[0.0], cutoff_hz=10.0, margin=4.0)
    assert mixed.failed.tolist() == [False, False, True]
    assert alone.n_modes < 88 and mixed.n_modes == alone.n_modes


@pytest.mark.parametrize("radius", [1e4, 1e22])
def test_a_rotor_too_disparate_for_float64_is_reported(paper_rotor, radius):
    """A last section 1e4 (1e22) m in radius on the paper rotor: legal, every property finite,
    but cond(M) >= 5e18 (4e90) > 1/eps.  (At rest: spun, such a section is refused before any
    work, outside the small-strain model.)"""
    rotor = paper_rotor.with_basis(family="paper", bending=8, shear=2, disk=1).with_value(
        "sections[5].outer_radius", radius
    )
    modes = tr.solve(rotor, rpm=[0.0])
    assert modes.failed.tolist() == [True]
    with pytest.raises(ValueError, match="small-strain"):
        tr.solve(rotor, rpm=[3000.0])


@pytest.mark.parametrize("family", ["paper", "local"])
@pytest.mark.parametrize("field, value", [("k", 1e14), ("c", 1e12)])
def test_the_stiffest_allowed_bearings_are_not_reported_unstable(paper_rotor, family, field, value):
    """Bearing stiffness and damping are capped (rotor.MAX_BEARING_*): there the damped rotor's
    round-off is still not read as growth (at k = 1e16 N/m or c = 1e13 N s/m it was), while a
    real instability (cross-coupling) still shows."""
    rotor = paper_rotor if family == "paper" else paper_rotor.with_basis(family="local", elements_per_span=1)
    rpm = torch.linspace(0, 3600, 7)
    modes = tr.solve(rotor.with_value(f"bearings[*].{field}", value), rpm=rpm)
    assert not modes.unstable.any()
    assert torch.isfinite(modes.lowest(4, "forward").shaft_view_hz).all()
    assert tr.solve(rotor.with_value("bearings[*].k_cross", 1e9), rpm=rpm).unstable.any()
    with pytest.raises(RotorValidationError, match=rf"bearings\[0\]\.{field} = .*: must be at most"):
        rotor.with_value(f"bearings[*].{field}", 10 * value)
