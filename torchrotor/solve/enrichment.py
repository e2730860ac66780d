"""The reduction's enriched basis: its modes and an M-orthonormal basis of what the static shapes
and the Krylov vectors add to their span (solve/reduction.py; docs/local-basis.md)."""

from __future__ import annotations

import torch

#: a direction of what the enrichment adds, once the modes are taken out of its columns, whose
#: energy (K_r + s^2 M) is below this share of the largest one's is dropped as dependent.  In the
#: energy norm, not the mass norm: a static shape under a point force adds little mass-weighted
#: motion and much strain energy (at 1e-10 of the mass norm an essential one went, and the paper
#: basis lost a mode).  Kept down to 1e-14 of the mass norm, a direction turned by the columns'
#: round-off (1e-13 from eigh or ARPACK alike) made the dense and sparse paths differ by 1e-9;
#: here they agree to 1e-11 (tests/test_sparse.py).
DEPENDENT = 1e-10


def enriched(shapes: torch.Tensor, extra: torch.Tensor, mass_times, energy_times) -> torch.Tensor:
    """[shapes, E] (n, m + e'): the modes `shapes` (n, m, M-orthonormal eigenvectors of K_r) and an
    M-orthonormal basis E of what the columns of `extra` (n, e) add to their span, e' <= e, for
    X -> M X `mass_times` and X -> (K_r + s^2 M) X `energy_times`.  The modes stay exactly in the
    span (the reduction's error bound rests on it); taking them out is the same in either norm,
    psi^T (K_r + s^2 M) = (w^2 + s^2) psi^T M."""

    def without_modes(E: torch.Tensor) -> torch.Tensor:
        for _ in range(2):  # twice: round-off
            E = E - shapes @ (shapes.transpose(-1, -2) @ mass_times(E))
        return E

    def orthonormal(E: torch.Tensor, times, threshold: float) -> torch.Tensor:
        E = E / (E * times(E)).sum(0).sqrt()[None, :]
        G = E.transpose(-1, -2) @ times(E)
        w, V = torch.linalg.eigh(0.5 * (G + G.transpose(-1, -2)))
        keep = int((w > threshold * w[-1]).sum())
        return without_modes(E @ (V[:, -keep:] / w[-keep:].sqrt()[None, :]))

    E = without_modes(extra)
    E = orthonormal(E, energy_times, DEPENDENT)
    E = orthonormal(orthonormal(E, mass_times, 0.0), mass_times, 0.0)
    return torch.cat([shapes, E], dim=-1)
