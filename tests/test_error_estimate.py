"""Modes.error_estimate() bounds the true error: against much finer solves, on six rotors, at
rest and at speed, for the default basis and for coarse ones (where the error is large)."""

from __future__ import annotations

import pytest
import torch
from conftest import ROOT
from test_converged_default import three_metre_rotor

import torchrotor as tr
from torchrotor.dataset import DesignSpace
from torchrotor.model import Bearing, Disk, Rotor, Section
from torchrotor.testing import ALLOY_STEEL

N_MODES = 20


def overhung_rotor(**basis) -> Rotor:
    """A 1.2 m shaft, an elastic disk overhung at its end and one at mid-span."""
    return Rotor(
        material=ALLOY_STEEL,
        sections=(Section(0.0, 0.9, 0.05), Section(0.9, 1.2, 0.04)),
        disks=(Disk(0.45, 0.05, 0.3, 0.02), Disk(1.2, 0.04, 0.22, 0.015)),
        bearings=(Bearing(0.0, 2e8, c=5e3), Bearing(0.9, 2e8, c=5e3, k_cross=1e7)),
        basis=tr.Basis(**basis),
    )


def design_space_rotors(n: int = 3):
    space = DesignSpace.from_toml(ROOT / "data" / "design_spaces" / "turbine_generator.toml")
    return [space.rotor_at(u) for u in space.sample(n)]


def _finer(rotor: Rotor, system) -> Rotor:
    """Three times the chosen mesh and six more plate modes per disk."""
    counts = tuple(3 * n for n in system.shaft_basis.elements_per_span)
    nd = system.layout.n_disk_modes
    return rotor.with_basis(elements_per_span=counts, disk=nd + 6 if nd else 0)


def _check(rotor: Rotor, rpm, n=N_MODES):
    modes = tr.solve(rotor, rpm=rpm)
    low = modes.lowest(n)
    est = low.error_estimate()
    ref = tr.solve(_finer(rotor, modes.system), rpm=rpm).lowest(n)
    true = (low.eigenvalues - ref.eigenvalues).abs() / ref.stationary_eigenvalues.abs()
    assert torch.isfinite(est).all()
    # the estimate bounds the error of every mode (round-off below 1e-10 aside) ...
    assert bool((true <= torch.maximum(est, torch.full_like(est, 1e-10))).all()), (true / est).max()
    # ... and is not a uselessly loose bound
    big = true > 1e-8
    if big.any():
        assert float((est[big] / true[big]).median()) < 10
    return est, true


@pytest.mark.parametrize("rpm", [[0.0], [3000.0]])
def test_paper_rotor(paper_rotor, rpm):
    est, _ = _check(paper_rotor, rpm)
    assert float(est.max()) < paper_rotor.basis.tolerance  # the default meets its tolerance


def test_design_space_rotors_at_the_top_speed():
    for rotor in design_space_rotors(3):
        est, _ = _check(rotor, [0.0, 3600.0])
        assert float(est.max()) < 1e-4


def test_three_metre_rotor_at_speed():
    _check(three_metre_rotor(max_frequency_hz=2500.0), [0.0, 6000.0], n=12)


def test_overhung_elastic_disks_with_cross_coupling():
    _check(overhung_rotor(), [0.0, 8000.0])


def test_coarse_bases_where_the_error_is_large(paper_rotor):
    """One element per span and ND = 1: errors of 1e-5..1e-2, still bounded."""
    coarse = paper_rotor.with_basis(elements_per_span=1, disk=1)
    est, true = _check(coarse, [0.0, 3000.0])
    assert float(true.max()) > 1e-5


def test_paper_basis_estimate_is_honest(paper_rotor):
    """The paper's 26/10/2 is percent-level off; its estimate says so (doubling NS1, NS2)."""
    paper = paper_rotor.with_basis(**tr.PAPER_BASIS)
    est = tr.solve(paper, rpm=[0.0]).lowest(10, "forward").error_estimate()
    ref = tr.solve(paper_rotor, rpm=[0.0]).lowest(10, "forward")
    got = tr.solve(paper, rpm=[0.0]).lowest(10, "forward")
    true = (got.shaft_view_hz / ref.shaft_view_hz - 1).abs()
    assert float(true.max()) > 0.01
    assert float(est.max()) > 0.01 and float((est / true).median()) > 0.5
