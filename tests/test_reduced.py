"""The reduced-order solve: modal projection on the undamped, non-rotating modes."""

import pytest
import torch

import torchrotor as tr
from torchrotor.solve import ModalReduction


@pytest.fixture(scope="module")
def paper_system(paper_rotor):
    return tr.discretise(paper_rotor.with_basis(**tr.PAPER_BASIS))


def _modes_below(full, cutoff_hz):
    return int((full.shaft_view_hz.abs() < cutoff_hz).sum(-1).min())


@pytest.mark.parametrize("family", ["paper", "local"])
def test_reduced_solve_reproduces_the_full_one_below_the_cutoff(paper_rotor, family):
    rotor = (
        paper_rotor.with_basis(**tr.PAPER_BASIS)
        if family == "paper"
        else paper_rotor.with_basis(family="local", elements_per_span=2, disk=2)
    )
    system = tr.discretise(rotor)
    rpm = torch.linspace(0, 3000, 7)
    full = tr.solve(system, rpm=rpm, cutoff_hz=None)
    reduced = tr.solve(system, rpm=rpm, cutoff_hz=150.0)  # default margin: modes < 2 x cutoff
    k = _modes_below(full, 150.0)
    a, b = full.lowest(k), reduced.lowest(k)
    rel = (a.eigenvalues - b.eigenvalues).abs() / a.stationary_eigenvalues.abs()
    # damped, 0-3000 rpm: the enrichment (static shapes and each mode's first-order change
    # with speed) leaves ~1e-6; without the Krylov vectors it was 4.0e-5 at 8 x 150 Hz
    assert rel.max() < 1e-4
    if family == "local":
        assert reduced.n_modes < full.n_modes / 4


def test_residual_is_round_off_for_the_full_solve_and_flags_the_reduced_error(paper_system):
    rpm = torch.tensor([0.0, 3000.0])
    full = tr.solve(paper_system, rpm=rpm, cutoff_hz=None)
    assert full.residual().max() < 1e-13
    coarse = tr.solve(paper_system, rpm=rpm, cutoff_hz=60.0, margin=1.0)  # too few modes on purpose
    k = _modes_below(full, 60.0)
    err = (full.lowest(k).eigenvalues - coarse.lowest(k).eigenvalues).abs() / full.lowest(
        k
    ).stationary_eigenvalues.abs()
    res = coarse.lowest(k).residual()
    # a truncated basis is seen by its residual: where the error is large, so is the residual
    assert res.max() > 1e-6 and err.max() > 1e-3
    assert res[err > 10 * err.median()].min() > 10 * full.residual().max()


@pytest.mark.parametrize("cutoff_hz, margin", [(60.0, 1.0), (30.0, 1.0), (60.0, 1.5)])
def test_reduction_error_estimate_bounds_the_projection_error(paper_system, cutoff_hz, margin):
    """error_estimate.reduction_errors bounds |lambda_reduced - lambda_full| / |lambda + j Omega|
    for every mode below the cutoff (measured 2.3-3.3x the true error here, errors 8e-6 to 5e-2);
    modes past the lowest left-out frequency get no bound (inf), never a small number."""
    from torchrotor.modes.error_estimate import reduction_errors

    rpm = torch.tensor([0.0, 3000.0])
    full = tr.solve(paper_system, rpm=rpm, cutoff_hz=None)
    red = tr.solve(paper_system, rpm=rpm, cutoff_hz=cutoff_hz, margin=margin)
    k = _modes_below(full, cutoff_hz)
    a, b = full.lowest(k), red.lowest(k)
    err = (a.eigenvalues - b.eigenvalues).abs() / a.stationary_eigenvalues.abs()
    est = reduction_errors(b.eigenvalues, b.basis_coordinates()[1], b.omega, b.system, b.reduction)
    assert (est >= err).all()
    q = red.basis_coordinates()[1]
    assert torch.isinf(reduction_errors(red.eigenvalues, q, red.omega, red.system, red.reduction)).any()


def test_reduction_is_mass_orthonormal_and_sized_by_the_cutoff(paper_system):
    red = ModalReduction(paper_system, cutoff_hz=100.0, margin=2.0, enrich=False)
    ((_, P, natural_hz),) = red.groups
    eye = torch.eye(red.n_modes, dtype=torch.float64)
    assert (P.transpose(-1, -2) @ paper_system.mass @ P - eye).abs().max() < 1e-10
    assert (natural_hz < 200.0).all() and red.n_modes >= 4
    with pytest.raises(
        ValueError, match=r"cutoff_hz = -1\.0: must be a positive frequency"
    ):  # checked once, at the door
        tr.solve(paper_system, rpm=[0.0], cutoff_hz=-1.0)


def test_each_member_is_reduced_on_its_own_basis(paper_rotor):
    """A rotor's reduced solve does not depend on the rotors that share its batch: members
    needing different mode counts get their own bases (here 47, 34 and 52 functions), and each equals the
    rotor solved alone to round-off."""
    base = paper_rotor.with_basis(family="local", elements_per_span=2, disk=2)
    rotors = [base.with_value("material.density", f * base.material.density) for f in (1.0, 0.25, 2.0)]
    rpm = [0.0, 3000.0]
    system = tr.discretise(rotors)
    red = ModalReduction(system, cutoff_hz=100.0)
    assert len(set(red.sizes.tolist())) == 3
    together = tr.solve(system, rpm=rpm, cutoff_hz=100.0)
    for i, r in enumerate(rotors):
        alone = tr.solve(r, rpm=rpm, cutoff_hz=100.0)
        k = together.n_modes
        a, b = alone.lowest(k).eigenvalues[0], together.lowest(k).eigenvalues[i]
        assert (a - b).abs().max() < 1e-10 * a.abs().max()
    # and every basis is M-orthonormal
    for idx, P, _ in red.groups:
        G = P.transpose(-1, -2) @ system.mass[idx] @ P
        assert (G - torch.eye(P.shape[-1], dtype=torch.float64)).abs().max() < 1e-10


def test_energies_on_the_reduced_coordinates_equal_those_of_the_expanded_modes(paper_rotor):
    """Issue 17: a reduced solve's strain-energy split and disk-moment balance come from the
    projected part matrices and the coordinates q, never expanded: the same numbers (1e-10) as
    from the expanded mode shapes Z = P q."""
    import dataclasses

    reduced = tr.solve(paper_rotor, rpm=[0.0, 1500.0, 3000.0])
    P, q = reduced.basis_coordinates()
    assert reduced.reduction is not None and P is not None
    names = ("strain_energy_fractions", "disk_moment_balance")
    on_q = {what: getattr(reduced, what)() for what in names}
    assert reduced._vectors is None  # nothing was expanded
    expanded = dataclasses.replace(reduced, reduction=None, _coordinates=None, _vectors=reduced.vectors)
    for what in names:
        torch.testing.assert_close(on_q[what], getattr(expanded, what)(), rtol=1e-10, atol=1e-12)
