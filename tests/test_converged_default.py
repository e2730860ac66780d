"""Converged by default: a rotor without a [basis] table gets the continuum's answer.

References: the independent finite-element Timoshenko rotor of tests/fe_reference.py (rigid
disks; Richardson-extrapolated, about 1e-6 of its own) and much finer solves of our own.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch
from fe_reference import extrapolated_whirl_hz
from test_local_basis import _fe_rotor

import torchrotor as tr
from torchrotor.model import Basis, Bearing, Disk, Rotor, Section
from torchrotor.testing import ALLOY_STEEL
from torchrotor.validation import RotorValidationError

RPM = 2 * np.pi / 60


def three_metre_rotor(**basis) -> Rotor:
    """A 3 m bored, stepped shaft on four bearings 1 m apart, with two rigid disks."""
    sections = (Section(0.0, 1.0, 0.06, 0.02), Section(1.0, 2.0, 0.08, 0.03), Section(2.0, 3.0, 0.06, 0.02))
    disks = (Disk(0.5, 0.06, 0.25, 0.03), Disk(2.5, 0.06, 0.25, 0.03))
    bearings = tuple(Bearing(x, 5e8, c=2e3) for x in (0.0, 1.0, 2.0, 3.0))
    return Rotor(material=ALLOY_STEEL, sections=sections, disks=disks, bearings=bearings, basis=Basis(disk=0, **basis))


def _lowest_by_magnitude(fe: dict, n: int) -> np.ndarray:
    f = np.concatenate([fe["forward"], fe["backward"]])
    return np.sort(np.abs(f))[:n]


def _ours(modes: tr.Modes, n: int) -> np.ndarray:
    return np.sort(modes.lowest(n).shaft_view_hz[0, 0].abs().numpy())


@pytest.mark.parametrize("rpm", [0.0, 3000.0])
def test_default_matches_the_fe_rotor_on_the_20_lowest_modes_of_the_paper_rotor(paper_rotor, rpm):
    rotor = paper_rotor.rigid_disks()  # the FE model has rigid disks
    assert rotor.basis.family == "local" and rotor.basis.elements_per_span is None
    fe = _lowest_by_magnitude(extrapolated_whirl_hz(_fe_rotor(rotor), rpm * RPM, 20, h=0.2), 20)
    err = np.abs(_ours(tr.solve(rotor, rpm=[rpm]), 20) / fe - 1).max()
    assert err < 1e-4  # the tolerance (measured ~2e-6, the FE model's own error)


@pytest.mark.parametrize("rpm", [0.0, 6000.0])
def test_default_matches_the_fe_rotor_up_to_2_5_khz_on_a_three_metre_rotor(rpm):
    rotor = three_metre_rotor(max_frequency_hz=2500.0)
    modes = tr.solve(rotor, rpm=[rpm])
    # 1 m spans and 2.5 kHz need more than the paper rotor's one or two elements per span
    assert max(modes.system.shaft_basis.elements_per_span) > 2
    ours = modes.shaft_view_hz[0, 0].abs().numpy()
    n = int((ours < 2500.0).sum())
    assert n >= 12
    fe = _lowest_by_magnitude(extrapolated_whirl_hz(_fe_rotor(rotor), rpm * RPM, n, h=0.05), n)
    assert np.abs(np.sort(ours)[:n] / fe - 1).max() < 1e-4


def test_the_mesh_follows_the_rotor(paper_rotor):
    """Elements per span from the span and the frequency ceiling: the paper rotor's 20 lowest
    modes need about one per span, a 3 m rotor's modes up to 2.5 kHz more, a tighter tolerance more."""
    paper = tr.discretise(paper_rotor).shaft_basis.elements_per_span
    assert max(paper) <= 2
    low = tr.discretise(three_metre_rotor(max_frequency_hz=500.0)).shaft_basis.elements_per_span
    high = tr.discretise(three_metre_rotor(max_frequency_hz=2500.0)).shaft_basis.elements_per_span
    tight = tr.discretise(three_metre_rotor(max_frequency_hz=2500.0, tolerance=1e-7))
    assert all(h >= lo for h, lo in zip(high, low)) and sum(high) > sum(low)
    assert sum(tight.shaft_basis.elements_per_span) > sum(high)


def test_paper_basis_by_name_is_the_papers(paper_rotor):
    paper = paper_rotor.with_basis(**tr.PAPER_BASIS)
    assert paper.basis.n_disk_modes == 2 and paper.basis.bending == 26 and paper.basis.shear == 10
    layout = tr.discretise(paper).layout
    assert (layout.n_bending, layout.n_shear, layout.n_disk_modes) == (26, 10, 2)
    # and it is the one that is off: mode 2 forward at 3000 rpm, 21.11 Hz against 19.03 Hz
    f_paper = tr.solve(paper, rpm=[3000.0]).lowest(2, "forward").shaft_view_hz[0, 0, 1]
    f_default = tr.solve(paper_rotor, rpm=[3000.0]).lowest(2, "forward").shaft_view_hz[0, 0, 1]
    assert abs(float(f_paper) - 21.11) < 0.01 and abs(float(f_default) - 19.03) < 0.01


@pytest.mark.parametrize(
    "field,value",
    [
        ("tolerance", 0.0),
        ("tolerance", 1.0),
        ("tolerance", -1e-3),
        ("max_frequency_hz", 0.0),
        ("max_frequency_hz", -5.0),
        ("family", "spectral"),
        ("elements_per_span", [1, 0]),
        ("modes", 0),
    ],
)
def test_bad_convergence_settings_are_refused_by_name(field, value):
    with pytest.raises(RotorValidationError, match=field):
        Basis(**{field: value})


def test_elements_per_span_may_be_given_per_span(paper_rotor):
    counts = tr.discretise(paper_rotor).shaft_basis.elements_per_span
    explicit = paper_rotor.with_basis(elements_per_span=list(counts))
    assert explicit.basis.elements_per_span == tuple(counts)
    a = tr.solve(paper_rotor, rpm=[0.0], cutoff_hz=None).eigenvalues  # the same mesh, in full
    b = tr.solve(explicit, rpm=[0.0]).eigenvalues
    torch.testing.assert_close(a, b, rtol=1e-12, atol=0.0)
    with pytest.raises(ValueError, match="names 2 spans"):
        tr.solve(paper_rotor.with_basis(elements_per_span=[1, 1]), rpm=[0.0])
    assert Rotor.from_toml_string(explicit.to_toml_string()).basis == explicit.basis


@pytest.mark.parametrize("rpm", [0.0, 3600.0])
def test_the_default_solve_is_reduced_and_within_its_estimate_of_the_full_one(paper_rotor, rpm):
    """The default basis is solved on its reduction at its own frequency ceiling: a state matrix
    the size of the paper basis's (86 states against 88), the 20 lowest modes within 1e-5 of the
    full solve of the same mesh (measured 1.2e-6 at rest, 1.4e-6 at 3600 rpm), and the error
    estimate covers that difference too (it bounds mesh and reduction together)."""
    system = tr.discretise(paper_rotor)
    full = tr.solve(system, rpm=[rpm], cutoff_hz=None).lowest(20)
    red = tr.solve(system, rpm=[rpm])
    assert red.reduction is not None and 2 * int(red.reduction.sizes.max()) <= 88
    red = red.lowest(20)
    err = (full.eigenvalues - red.eigenvalues).abs() / full.stationary_eigenvalues.abs()
    assert err.max() < 1e-5
    assert (red.error_estimate() >= err).all()
    # and the mode shapes are the full solve's (MAC of the mass-weighted shapes)
    from torchrotor.analyses.tracking import mac

    macs = torch.stack(
        [
            mac(full.vectors[0, 0, :, k : k + 1], red.vectors[0, 0, :, k : k + 1], system.mass[0])[0, 0]
            for k in range(20)
        ]
    )
    assert macs.min() > 1 - 1e-6
