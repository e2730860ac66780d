"""The bearings: virtual work of eq. (11) in matrices.

A bearing at x_b with direct/cross stiffness k, k_x and damping c, c_x acts in the inertial
frame as F = -(k - j k_x) U - (c - j c_x) U_dot (U = V + j W, eq. 9).  In the rotating frame
(U = u e^{j Omega t}) this is f = -(c - j c_x) u_dot - [(k + Omega c_x) - j (k_x - Omega c)] u,
i.e. e_1 - j e_2 and e_3 - j e_4 of Appendix C.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from ..basis import deflection
from ..batch import RotorBatch


@dataclass
class BearingMatrices:
    """Sum over bearings of coefficient * Phi_b^T Phi_b, Phi_b = [Phi1 Phi2] at x_b: (B, NS, NS)."""

    stiffness: torch.Tensor  # k
    cross_stiffness: torch.Tensor  # k_cross
    damping: torch.Tensor  # c
    cross_damping: torch.Tensor  # c_cross
    units: torch.Tensor  # (B, n_bearings, NS, NS): Phi_b^T Phi_b of each bearing (speed-dependent coefficients)


def bearing_matrices(batch: RotorBatch, basis) -> BearingMatrices:
    """The bearings' stiffness and damping on the shaft coordinates (docs/theory.md, bearings)."""
    x = batch.bearing_position
    phi = deflection(basis, x)  # (B, NS, n_bearings)

    def weighted(coef: torch.Tensor) -> torch.Tensor:
        return torch.einsum("bk,bik,bjk->bij", coef, phi, phi)

    return BearingMatrices(
        weighted(batch.bearing_k),
        weighted(batch.bearing_k_cross),
        weighted(batch.bearing_c),
        weighted(batch.bearing_c_cross),
        torch.einsum("bik,bjk->bkij", phi, phi),
    )
