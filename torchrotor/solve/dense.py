"""Dense linear algebra of the reduction for a batch of small rotors (its sparse counterpart for
long ones is solve/sparse.py): the batched generalised eigh, the shifted SPD solves and the
congruences of real bases."""

from __future__ import annotations

import torch

from ..units import rad_s_to_hz
from .state_space import congruence
from .threads import solve_each


def real_congruence(P: torch.Tensor, X: torch.Tensor) -> torch.Tensor:
    """P^T X P (complex) for a real P: two real products for a complex X."""
    part = lambda A: P.transpose(-1, -2) @ A @ P  # noqa: E731
    return torch.complex(part(X.real), part(X.imag)) if X.is_complex() else part(X).to(torch.complex128)


class SPDSolver:
    """X -> A^{-1} X for a batch of symmetric positive definite A (X (B, N, k)), or for member b
    alone (X (N, k)), by one Cholesky factorisation.  (Not a batched LU, torch.linalg.solve: on
    the CPU it can hang once torch.set_num_threads has been called, pytorch/pytorch#141358.)  A
    member that is not positive definite (`not_positive_definite`, (B,) bool) is solved on its own."""

    def __init__(self, A: torch.Tensor):
        self.A = A
        self.L, info = torch.linalg.cholesky_ex(A)
        self.not_positive_definite = info != 0
        self._bad = torch.nonzero(self.not_positive_definite).flatten().tolist()

    def __call__(self, X: torch.Tensor, b: int | None = None) -> torch.Tensor:
        if b is not None:
            return torch.linalg.solve(self.A[b], X) if b in self._bad else torch.cholesky_solve(X, self.L[b])
        out = torch.cholesky_solve(X, self.L)
        if self._bad:
            out[self._bad] = solve_each(self.A[self._bad], X[self._bad])  # no batched LU
        return out


def generalized_eigh(K: torch.Tensor, M: torch.Tensor):
    """K psi = M psi w^2 for symmetric K and SPD M (batched): frequencies (Hz) and M-orthonormal psi."""
    L = torch.linalg.cholesky(M)
    Kt = congruence(L, K)
    w2, vec = torch.linalg.eigh(0.5 * (Kt + Kt.transpose(-1, -2)))
    psi = torch.linalg.solve_triangular(L.transpose(-1, -2), vec, upper=True)
    return rad_s_to_hz(w2.clamp_min(0).sqrt()), psi
