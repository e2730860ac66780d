"""The stationary real form reduced on the complex form's modal basis (solve/stationary_reduced.py)
against the full stationary solve: its eigenvalues within their own error estimate, the estimate
itself small where the basis resolves a mode and infinite where it does not, the same whirl;
for isotropic supports the complex form's reduced solve on the same basis (its conjugates
added) and the same critical speeds."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import torchrotor as tr

ROOT = Path(__file__).resolve().parents[1]
RPM_PER_RAD_S = 30 / np.pi


def _anisotropic(paper_rotor):
    """The paper's rotor on anisotropic, cross-coupled, damped bearings."""
    bearings = tuple(
        dataclasses.replace(b, k_cross=0.05 * b.k, k_yy=1.6 * b.k, k_yx=-0.3 * b.k, c_yy=2.0 * b.c, c_cross=0.1 * b.c)
        for b in paper_rotor.bearings
    )
    return paper_rotor.replace(bearings=bearings)


def _rotors(paper_rotor):
    return {
        "anisotropic paper rotor": (_anisotropic(paper_rotor), [0.0, 3000.0]),
        "journal train": (tr.Rotor.from_toml(ROOT / "data" / "turbine_generator_journal.toml"), [600.0, 3000.0]),
    }


@pytest.mark.parametrize("name", ["anisotropic paper rotor", "journal train"])
def test_the_reduced_stationary_modes_are_the_full_ones_within_their_estimate(paper_rotor, name):
    """The 20 lowest oscillating modes (above 1 Hz): |lambda - lambda_full| / |lambda_full| below
    the estimate and the estimate below 1e-4; the forward fraction to 1e-4."""
    rotor, rpm = _rotors(paper_rotor)[name]
    full = tr.stationary_modes(rotor, rpm=rpm, cutoff_hz=None)
    reduced = tr.stationary_modes(rotor, rpm=rpm)
    assert reduced.reduction is not None and full.reduction is None
    assert reduced.eigenvalues.shape[-1] < full.eigenvalues.shape[-1] / 2
    estimate = reduced.error_estimate().numpy()
    for s in range(len(rpm)):
        lam, want = reduced.eigenvalues[0, s].numpy(), full.eigenvalues[0, s].numpy()
        oscillating = np.nonzero(lam.imag > 2 * np.pi)[0][:20]
        assert len(oscillating) == 20
        for i in oscillating:
            j = int(np.argmin(np.abs(want - lam[i])))
            error = abs(lam[i] - want[j]) / abs(want[j])
            assert error <= estimate[0, s, i] <= 1e-4, (name, rpm[s], i, error, estimate[0, s, i])
            ff = float(reduced.forward_fraction[0, s, i]) - float(full.forward_fraction[0, s, j])
            assert abs(ff) < 1e-4


def test_a_mode_the_basis_does_not_resolve_has_an_infinite_estimate():
    """The journal train's stiffest overdamped modes (the films' damping against the shaft,
    |lambda| far above the basis's lowest excluded frequency) are not in the basis: said by an
    infinite estimate, not by a small one."""
    rotor = tr.Rotor.from_toml(ROOT / "data" / "turbine_generator_journal.toml")
    reduced = tr.stationary_modes(rotor, rpm=[600.0])
    lam = reduced.eigenvalues[0, 0].numpy()
    excluded = 2 * np.pi * float(reduced.reduction.reduction.excluded_hz[0])
    beyond = np.abs(lam) >= excluded
    assert beyond.any()
    assert np.isinf(reduced.error_estimate()[0, 0].numpy()[beyond]).all()


def test_for_isotropic_supports_it_is_the_complex_reduced_solve(paper_rotor):
    """The same basis P for x and y: the complex form's reduced eigenvalues, moved to the
    stationary frame with their conjugates, are the reduced stationary ones (1e-9)."""
    rpm = [0.0, 1500.0, 3000.0]
    complex_modes = tr.solve(paper_rotor, rpm=rpm)
    stationary = tr.stationary_modes(paper_rotor, rpm=rpm)
    for s, r in enumerate(rpm):
        lam = complex_modes.eigenvalues[0, s].numpy() + 1j * r / RPM_PER_RAD_S
        both = np.concatenate([lam, lam.conj()])
        want = np.sort_complex(both[both.imag >= 0])[:40]
        got = stationary.eigenvalues[0, s].numpy()
        nearest = np.array([got[np.argmin(np.abs(got - w))] for w in want])
        assert np.abs(nearest - want).max() < 1e-9 * np.abs(want).max()


def test_the_stationary_sweep_finds_the_complex_sweeps_critical_speeds(paper_rotor):
    rpm = np.linspace(0, 3600, 31)
    a = tr.campbell(paper_rotor, rpm=rpm, form="complex").critical_speeds()
    b = tr.campbell(paper_rotor, rpm=rpm, form="stationary").critical_speeds()
    assert len(a) == len(b) >= 8
    np.testing.assert_allclose([c.rpm for c in b], [c.rpm for c in a], rtol=1e-8)


def test_on_isotropic_supports_the_split_is_the_real_forms_own_eig(paper_rotor):
    """Nothing acts on conj(U): the 4r real form splits into the complex 2r one and its conjugate
    (StationaryReduction._eig).  Against the 4r real eig on the same basis: the same eigenvalues
    (1e-11), vectors that solve the real form (residual 1e-11), each mode on one circle."""
    import torch

    from torchrotor.solve.state_space import companion
    from torchrotor.solve.stationary import conjugate_blocks, real_blocks
    from torchrotor.solve.threads import eig

    modes = tr.stationary_modes(paper_rotor, rpm=[0.0, 3000.0])
    reduction = modes.reduction
    group = reduction.groups[0]
    omega = modes.omega[group.idx]
    k = 2 * reduction.reduction.n_modes
    lam, upper = reduction._eig(group, omega, k, vectors=True)
    Cs, Ks, Bc, Bk = reduction._parts(group, omega)
    assert bool((Bc == 0).all()) and bool((Bk == 0).all())  # the split was taken
    D2, K2 = real_blocks(Cs) + conjugate_blocks(Bc), real_blocks(Ks) + conjugate_blocks(Bk)
    real = eig(companion(D2, K2), vectors=False)[0]
    real = real[real.imag >= 0]
    nearest = (lam[..., :, None] - real[None, None, None, :]).abs().min(-1).values
    assert float((nearest / lam.abs().amax(-1, keepdim=True)).max()) < 1e-11
    s = lam[..., None, :]
    residual = s**2 * upper + s * (D2.to(s.dtype) @ upper) + K2.to(s.dtype) @ upper
    size = (
        s.abs() ** 2
        + s.abs() * torch.linalg.matrix_norm(D2)[..., None, None]
        + torch.linalg.matrix_norm(K2)[..., None, None]
    )
    assert (
        float(
            (
                torch.linalg.vector_norm(residual, dim=-2) / (size[..., 0, :] * torch.linalg.vector_norm(upper, dim=-2))
            ).max()
        )
        < 1e-11
    )
    assert set(modes.whirl.flatten().tolist()) <= {-1, 1}
    np.testing.assert_array_equal(modes.forward_fraction.numpy() > 0.5, modes.whirl.numpy() == 1)
