"""Eq. (17) in the stationary frame and real 2N coordinates: the form anisotropic supports need.

The complex N-coordinate form holds only for isotropic supports: a bearing with k_xx != k_yy or
k_xy != -k_yx acts on the conjugate of the deflection too, and in the rotating frame its force
is periodic in time.  In the stationary frame it is constant.  With W = e^{j Omega t} Z (every
coordinate of eq. 17: shaft and disks' one-nodal-diameter modes alike) eq. (17) becomes

    M W'' + (C - 2 j Omega M) W' + (K - j Omega C - Omega^2 M) W
        + sum_b Phi_b^T (b_c,b Phi_b W' conj + b_k,b Phi_b W conj) = 0,

C = C(Omega), K = K(Omega) of eq. (17) carrying each bearing's isotropic part a, and b its
anisotropic part: a real 2x2 matrix A acting on (v, w) is a U + b conj(U) on U = v + j w with

    a = ((A_xx + A_yy) + j (A_yx - A_xy)) / 2,   b = ((A_xx - A_yy) + j (A_yx + A_xy)) / 2

(isotropic: A_yy = A_xx = k, A_xy = -A_yx = k_cross gives a = k - j k_cross, b = 0, eq. 11).
In real coordinates q = [x; y], W = x + j y, a complex matrix X on W is [[Xr, -Xi], [Xi, Xr]]
and on conj(W) it is [[Xr, Xi], [Xi, -Xr]]: M2 q'' + D2 q' + K2 q = 0, all real and constant
in time.  Its eigenvalues are the stationary ones (lambda + j Omega of the rotating frame where
the supports are isotropic: tested to 1e-9), each physical mode with its conjugate.
"""

from __future__ import annotations

import torch

from ..assembly import SystemMatrices, on_supports
from ..substructures.bearing import pedestal_anisotropy
from ..validation import speeds_per_member
from .state_space import companion, congruence
from .threads import eig


def real_blocks(X: torch.Tensor) -> torch.Tensor:
    """[[Xr, -Xi], [Xi, Xr]]: a complex matrix acting on W = x + j y, in q = [x; y]."""
    Xr, Xi = X.real, X.imag
    return torch.cat([torch.cat([Xr, -Xi], -1), torch.cat([Xi, Xr], -1)], -2)


def conjugate_blocks(X: torch.Tensor) -> torch.Tensor:
    """[[Xr, Xi], [Xi, -Xr]]: a complex matrix acting on conj(W) = x - j y, in q = [x; y]."""
    Xr, Xi = X.real, X.imag
    return torch.cat([torch.cat([Xr, Xi], -1), torch.cat([Xi, -Xr], -1)], -2)


def anisotropic_parts(system: SystemMatrices, omega: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(B_k, B_c) (B, S, N, N) complex at speeds omega (B, S) rad/s ((B, 1, N, N) where no table
    changes them with speed): sum_b b_b U_b of the bearings' anisotropic stiffness and damping, and
    the pedestals' (on their own coordinates)."""
    batch, L = system.batch, system.layout
    d = batch.bearing_anisotropy[:, None]  # (B, 1, nb, 4): dk, dk_x, dc, dc_x, the same at every speed...
    if batch.speed_dependent_bearings:  # ...unless a table changes them: (B, S, nb, 4)
        d = d + batch.bearing_anisotropy_changes(omega)
    d = d.to(torch.complex128)
    units = system.bearings.units.to(torch.complex128)  # (B, n_bearings, S, S)
    pk, pc = (X[:, None] for X in pedestal_anisotropy(batch, L.n_shaft))
    Bk = torch.einsum("bsk,bkij->bsij", d[..., 0] + 1j * d[..., 1], units) + pk
    Bc = torch.einsum("bsk,bkij->bsij", d[..., 2] + 1j * d[..., 3], units) + pc
    return on_supports(L, Bk), on_supports(L, Bc)


def stationary_real_form(system: SystemMatrices, omega) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(M2, D2, K2) (B, S, 2N, 2N) real at speeds omega (B, S) or (S,) rad/s (module docstring)."""
    om = speeds_per_member(omega, len(system.batch), system.device)
    M, C, K = system.at(om)
    o = om.to(torch.complex128)[..., None, None]
    Cs = C - 2j * o * M
    Ks = K - 1j * o * C - o**2 * M
    Bk, Bc = anisotropic_parts(system, om)
    M2 = real_blocks(M)  # real: M's imaginary part is zero
    D2 = real_blocks(Cs) + conjugate_blocks(Bc.expand_as(Cs))
    K2 = real_blocks(Ks) + conjugate_blocks(Bk.expand_as(Ks))
    return M2, D2, K2


def solve_stationary(system: SystemMatrices, omega: torch.Tensor, vectors: bool = True):
    """Eigenvalues (B, S, 4N) of the stationary real form and its coordinates q (B, S, 2N, 4N)
    (None: vectors=False), at speeds omega (B, S) rad/s; each mode appears with its conjugate."""
    M2, D2, K2 = stationary_real_form(system, omega)
    L = torch.linalg.cholesky(M2)
    lam, vec = eig(companion(congruence(L, D2), congruence(L, K2)), vectors=vectors)
    if vec is None:
        return lam, None
    n = M2.shape[-1]
    q = torch.linalg.solve_triangular(L.transpose(-1, -2).to(vec.dtype), vec[..., :n, :], upper=True)
    return lam, q
