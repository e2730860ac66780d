"""The bearings and their pedestals: virtual work of eq. (11) in matrices.

A bearing at x_b with direct/cross stiffness k, k_x and damping c, c_x acts in the inertial
frame as F = -(k - j k_x) R - (c - j c_x) R_dot on the relative deflection R = U(x_b) - P_b (U =
V + j W, eq. 9; P_b its pedestal's deflection, or 0 where it stands on the ground).  In the
rotating frame (R = r e^{j Omega t}) this is f = -(c - j c_x) r_dot - [(k + Omega c_x) - j (k_x
- Omega c)] r, i.e. e_1 - j e_2 and e_3 - j e_4 of Appendix C, on the connection a_b = [Phi_b;
-e_p], r = a_b^T Z.  A pedestal with a mass m_p, held to the ground by k_p and c_p, has the
kinetic energy of a point mass (its rotating-frame terms are the shaft's translational mass's:
m_p, Coriolis 2 j Omega m_p, spin softening -Omega^2 m_p) and the virtual work of a bearing
without cross terms (docs/theory.md, section 3).  A massless one is condensed into its bearing
(Bearing.stiffness_matrix: the series of the two).

Every matrix here is on the support coordinates: the shaft's (NS), then the pedestals' (P).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from ..basis import deflection
from ..batch import RotorBatch
from ..sparse_matrix import Sparse


@dataclass
class BearingMatrices:
    """Sum over bearings of coefficient * a_b a_b^T, and the pedestals' own terms: (B, S, S) sparse
    (sparse_matrix.Sparse), S = NS + P support coordinates."""

    stiffness: Sparse  # k
    cross_stiffness: Sparse  # k_cross
    damping: Sparse  # c
    cross_damping: Sparse  # c_cross
    connections: torch.Tensor  # (B, S, n_bearings): a_b = [Phi_b; -e_p]
    pedestal_mass: Sparse  # (B, S, S): m_p on the pedestals' coordinates
    pedestal_stiffness: Sparse  # (B, S, S): the isotropic part (k_xx + k_yy) / 2 of k_p
    pedestal_damping: Sparse  # (B, S, S): the isotropic part of c_p

    @property
    def units(self) -> torch.Tensor:
        """(B, n_bearings, S, S): a_b a_b^T of each bearing, for speed-dependent coefficients (made
        when asked: n_bearings dense S x S matrices are 2 GB on a train of 64 bearings)."""
        a = self.connections
        return torch.einsum("bik,bjk->bkij", a, a)


def _on_pedestals(values: torch.Tensor, ns: int) -> Sparse:
    """diag(values (B, P)) on the pedestal rows and columns of (B, S, S)."""
    P = values.shape[1]
    at = ns + torch.arange(P, device=values.device)
    return Sparse(at, at, values, (ns + P, ns + P))


def bearing_matrices(batch: RotorBatch, basis) -> BearingMatrices:
    """The bearings' and pedestals' stiffness, damping and mass on the support coordinates."""
    phi = deflection(basis, batch.bearing_position)  # (B, NS, n_bearings)
    B, ns, nb = phi.shape
    P = len(batch.pedestal_bearings)
    a = torch.cat([phi, phi.new_zeros(B, P, nb)], dim=1)
    for p, b in enumerate(batch.pedestal_bearings):
        a[:, ns + p, b] = -1.0

    def weighted(coef: torch.Tensor) -> Sparse:
        return Sparse.gram(coef, a)

    return BearingMatrices(
        weighted(batch.bearing_k),
        weighted(batch.bearing_k_cross),
        weighted(batch.bearing_c),
        weighted(batch.bearing_c_cross),
        a,
        _on_pedestals(batch.pedestal_mass, ns),
        _on_pedestals(batch.pedestal_k, ns),
        _on_pedestals(batch.pedestal_c, ns),
    )


def pedestal_anisotropy(batch: RotorBatch, ns: int) -> tuple[torch.Tensor, torch.Tensor]:
    """(B_k, B_c) (B, S, S) dense: the pedestals' anisotropic parts ((k_xx - k_yy) / 2, (c_xx - c_yy) / 2),
    which act on conj(P) (solve/stationary.py)."""
    k, c = batch.pedestal_anisotropy[..., 0], batch.pedestal_anisotropy[..., 1]
    return _on_pedestals(k, ns).dense(), _on_pedestals(c, ns).dense()
