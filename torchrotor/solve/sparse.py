"""Sparse linear algebra for rotors with many coordinates: a cost that grows like the rotor.

In the local basis every shaft function lives on one or two elements (the two rigid-body
functions aside), a disk or a bearing couples the few functions that are not zero at its
point, so eq. (17)'s matrices have O(N) entries.  The dense path's eigh, Cholesky and
congruences cost O(N^3); here, for a rotor with at least SPARSE_FROM coordinates on a local
basis (`sparse_matrix.wants_sparse`):

  * the lowest undamped modes at rest, K_r psi = w^2 M psi, come from ARPACK's shift-invert
    Lanczos (scipy.sparse.linalg.eigsh) about sigma = -SHIFT_RAD_S^2, where K_r - sigma M is
    positive definite even for a free rotor's rigid-body modes, asking for more modes until one
    lies past the frequency the caller needs (`lowest_modes`);
  * the shifted solves (K_r + s^2 M)^-1 X come from one sparse LU (SuperLU, scipy.sparse.linalg.splu)
    per member (`ShiftedFactors`, the dense `SPDSolver`'s interface);
  * products X psi and congruences P^T X P are sparse-times-dense (`MemberMatrices`).

Each member is solved on its own (the sparse factors are per matrix; a long rotor is one member
or a few).  tests/test_sparse.py checks that both paths give the same modes to 1e-10.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
import torch
from scipy.sparse.linalg import eigsh, splu

from ..units import rad_s_to_hz

#: the Lanczos shift, -(1 rad/s)^2: below every natural frequency, and K_r + M stays positive
#: definite on a free rotor's rigid-body modes
SHIFT_RAD_S = 1.0


class MemberMatrices:
    """One member's eq. (17) matrices in CSR, from the system's sparse ones: M, K_r (the real,
    symmetrised K0), and any speed-split matrix or its real or imaginary part on demand."""

    def __init__(self, system, b: int):
        self.system, self.b = system, b
        self.mass = system.sparse("mass").csr(b)
        Kr = system.sparse("stiffness").real.csr(b)
        self.stiffness_real = (0.5 * (Kr + Kr.T)).tocsr()
        self._csr: dict[str, sp.csr_matrix] = {}

    def matrix(self, field: str, part: str | None = None) -> sp.csr_matrix:
        """A speed-split matrix of eq. (17) (`assembly.MATRIX_FIELDS`), or its real or imaginary part."""
        key = f"{field}.{part}"
        if key not in self._csr:
            X = self.system.sparse(field)
            self._csr[key] = (X if part is None else getattr(X, part)).csr(self.b)
        return self._csr[key]

    def times(self, A: sp.spmatrix, X: torch.Tensor) -> torch.Tensor:
        """A X for a dense X (N, k), as a tensor of X's device."""
        return torch.as_tensor(A @ X.detach().cpu().numpy(), device=X.device)

    def congruence(self, field: str, P: torch.Tensor) -> torch.Tensor:
        """P^T X P (complex) of a speed-split matrix X for a real P (N, r)."""
        X = self.matrix(field)
        Pn = P.detach().cpu().numpy()
        return torch.as_tensor(Pn.T @ (X @ Pn), device=P.device).to(torch.complex128)


def spd_factor(A: sp.spmatrix):
    """SuperLU of a symmetric positive definite A without pivoting, on a minimum-degree ordering
    of A + A^T: the band's fill-in alone (37 k entries for the 16-rotor train's 2114 coordinates,
    against 1.7 M with the default column ordering: 0.3 ms a solve instead of 8)."""
    return splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options=dict(SymmetricMode=True))


def _inverse(A: sp.spmatrix) -> sp.linalg.LinearOperator:
    """X -> A^-1 X for a symmetric positive definite A, as ARPACK's shift-invert operator."""
    factor = spd_factor(A)
    return sp.linalg.LinearOperator(A.shape, matvec=factor.solve, dtype=np.float64)


def lowest_modes(member: MemberMatrices, enough: Callable[[np.ndarray], bool], start: int):
    """The lowest undamped modes at rest of one member, K_r psi = w^2 M psi, ascending: signed
    w^2 (k,) and M-orthonormal psi (N, k), with k >= start grown (doubled) until `enough(hz)`
    holds for the frequencies hz (k,) in Hz found so far (or k reaches N - 1)."""
    K, M = member.stiffness_real, member.mass
    n = M.shape[0]
    k = max(1, min(start, n - 1))
    # one factorisation of K_r - sigma M for every call (ARPACK's operator in shift-invert mode)
    operator = _inverse(K + SHIFT_RAD_S**2 * M)
    while True:
        w2, psi = eigsh(K, k, M, sigma=-(SHIFT_RAD_S**2), which="LM", OPinv=operator, tol=0.0)
        order = np.argsort(w2)
        w2, psi = w2[order], psi[:, order]
        if enough(rad_s_to_hz(np.sqrt(np.clip(w2, 0.0, None)))) or k >= n - 1:
            # ARPACK's vectors are M-orthonormal to its tolerance: once more to round-off
            psi = psi / np.sqrt(np.einsum("nk,nk->k", psi, M @ psi))
            return torch.as_tensor(w2), torch.as_tensor(psi)
        k = min(2 * k, n - 1)


def scaled_mass_extremes(M: sp.csr_matrix) -> tuple[float, float]:
    """The lowest and highest eigenvalues of the Jacobi-scaled mass matrix D M D (D = diag(M)^-1/2),
    by Lanczos (the lowest by shift-invert about 0); (-inf, highest) where it cannot be factorised
    (singular: not positive definite)."""
    d = 1.0 / np.sqrt(np.clip(np.abs(M.diagonal()), 1e-300, None))
    Ms = sp.diags(d) @ M @ sp.diags(d)
    highest = float(eigsh(Ms, 1, which="LA", return_eigenvectors=False, tol=1e-8)[0])
    try:
        operator = _inverse(Ms)
        lowest = float(eigsh(Ms, 1, sigma=0.0, which="LM", OPinv=operator, return_eigenvectors=False, tol=1e-8)[0])
    except RuntimeError:  # SuperLU: exactly singular (or no pivot: not positive definite)
        lowest = -float("inf")
    return lowest, highest


class ShiftedFactors:
    """X -> (K_r + s^2 M)^-1 X per member by one sparse LU each: `dense.SPDSolver`'s
    interface (X (B, N, k), or member b's X (N, k)).  `not_positive_definite` (B,) bool: a member
    whose lowest w^2 lies below -s^2 (K_r + s^2 M is indefinite there)."""

    def __init__(self, members: list[MemberMatrices], s2: torch.Tensor, lowest_w2: torch.Tensor):
        self.lu = [spd_factor(m.stiffness_real + float(s2[b]) * m.mass) for b, m in enumerate(members)]
        self.not_positive_definite = lowest_w2.cpu() <= -s2.cpu()

    def __call__(self, X: torch.Tensor, b: int | None = None) -> torch.Tensor:
        if b is not None:
            return torch.as_tensor(self.lu[b].solve(np.ascontiguousarray(X.detach().cpu().numpy())), device=X.device)
        return torch.stack([self(X[i], i) for i in range(X.shape[0])])
