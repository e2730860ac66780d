"""Eq. (17) as a first-order problem, eigenvalues by torch.linalg.eig (the full solve).

With M = L L^T (Cholesky) and Z = L^{-T} y the system becomes y'' + C~ y' + K~ y = 0, and
d/dt [y; y'] = [[0, I], [-K~, -C~]] [y; y'], whose eigenvalues are those of eq. (17) (rotating
frame) and whose eigenvectors' upper halves give Z.  The matrices that do not depend on speed
are transformed once per geometry; a sweep only recombines them.
"""

from __future__ import annotations

import torch

from ..assembly import BearingTables, SystemMatrices, at_speeds
from .threads import eig


def congruence(L: torch.Tensor, X: torch.Tensor) -> torch.Tensor:
    """L^{-1} X L^{-T} for a lower-triangular L (..., n, n) and X of the same leading dimensions."""
    Y = torch.linalg.solve_triangular(L, X, upper=False)
    return torch.linalg.solve_triangular(L, Y.transpose(-1, -2), upper=False).transpose(-1, -2)


def companion(C: torch.Tensor, K: torch.Tensor) -> torch.Tensor:
    """The first-order state matrix [[0, I], [-K, -C]] (..., 2n, 2n) of y'' + C y' + K y = 0."""
    N = C.shape[-1]
    A = C.new_zeros(*C.shape[:-2], 2 * N, 2 * N)
    A[..., :N, N:] = torch.eye(N, dtype=C.dtype, device=C.device)
    A[..., N:, :N] = -K
    A[..., N:, N:] = -C
    return A


class StateSpace:
    """Speed-independent pieces of the state matrix of M Z'' + C(Omega) Z' + K(Omega) Z = 0."""

    def __init__(
        self, mass, damping, gyroscopic, stiffness, stiffness_1, stiffness_2, tables: BearingTables | None = None
    ):
        """mass None: M = I (a reduction's M-orthonormal coordinates), so the congruence and
        Z = L^-T y are identities.  tables: bearings tabulated against speed, on the same
        coordinates as the matrices (transformed here like them)."""
        self.chol = None if mass is None else torch.linalg.cholesky(mass).to(torch.complex128)
        t = (lambda X: X.to(torch.complex128)) if mass is None else self._congruence
        self.C0, self.C1 = t(damping), t(gyroscopic)
        self.K0, self.K1, self.K2 = t(stiffness), t(stiffness_1), t(stiffness_2)
        self.tables = None if tables is None else tables.transformed(lambda U: t(U.to(torch.complex128)))

    @property
    def n(self) -> int:
        """Coordinates N (the state has 2N)."""
        return self.C0.shape[-1]

    @classmethod
    def of(cls, system: SystemMatrices) -> StateSpace:
        """The state space of an assembled eq. (17)."""
        return cls(
            system.mass,
            system.damping,
            system.gyroscopic,
            system.stiffness,
            system.stiffness_1,
            system.stiffness_2,
            system.bearing_tables,
        )

    def _congruence(self, X: torch.Tensor) -> torch.Tensor:
        """L^{-1} X L^{-T} (X (B, n, n) or (B, k, n, n): k matrices per member)."""
        assert self.chol is not None
        return congruence(self.chol if X.dim() == self.chol.dim() else self.chol[:, None], X)

    def matrix(self, omega: torch.Tensor) -> torch.Tensor:
        """State matrices (B, S, 2N, 2N) at spin speeds omega (B, S) in rad/s."""
        return companion(*at_speeds(self.C0, self.C1, self.K0, self.K1, self.K2, omega, self.tables))

    def member(self, b: int) -> StateSpace:
        """The same state space for batch member b alone (a batch of one)."""
        one = StateSpace.__new__(StateSpace)
        for name in ("chol", "C0", "C1", "K0", "K1", "K2"):
            value = getattr(self, name)
            setattr(one, name, None if value is None else value[b : b + 1])
        one.tables = None if self.tables is None else self.tables.transformed(lambda U: U[b : b + 1], (b,))
        return one

    def coordinates(self, y: torch.Tensor) -> torch.Tensor:
        """Z = L^{-T} y for the upper half y (B, S, N, m)."""
        if self.chol is None:
            return y
        L = self.chol[:, None].expand(y.shape[0], y.shape[1], -1, -1)
        return torch.linalg.solve_triangular(L.transpose(-1, -2), y, upper=True)

    def solve(self, omega: torch.Tensor, vectors: bool = True):
        """Eigenvalues (B, S, 2N) and coordinates Z (B, S, N, 2N) at speeds omega (B, S), rad/s
        (vectors=False: Z is None)."""
        lam, vec = eig(self.matrix(omega), vectors=vectors)
        return lam, None if vec is None else self.coordinates(vec[..., : self.n, :])
