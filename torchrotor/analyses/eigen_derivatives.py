"""How an eigenvalue of either form of eq. (17) moves with a number its matrices depend on.

At a speed, either form is a quadratic eigenproblem T(s) x = 0, T(s) = s^2 A2 + s A1 + A0:

- the complex form, rotating frame: (A2, A1, A0) = (M, C(Omega), K(Omega)); every block is
  complex symmetric (T^T = T), so x itself is the left eigenvector;
- the stationary real form (solve/stationary.py): (M2, D2, K2), real and not symmetric
  (gyroscopics and cross-coupling are not), whose left eigenvector y (y^T T(s) = 0) is found
  by inverse iteration on T^T.

Differentiating T(s(p)) x(p) = 0 and multiplying by y^T from the left,

    d s / d p = - y^T (s^2 dA2 + s dA1 + dA0) x / y^T (2 s A2 + A1) x,

dA = dA/dp of the matrices at that speed, each bearing table's value there included: so a
table's entry or scale is differentiated like any number.  d s / d Omega is the same formula
with dA/dOmega (central differences in the speed: exact for eq. 17's polynomial dependence, a
table's cubic to O(step^2); a held table's end is a kink, where it is the mean of its sides;
one-sided at rest).

A solved vector that is a Ritz vector (a reduced solve) is first made the full problem's by
inverse iteration at its eigenvalue, and the eigenvalue by a Newton step on y^T T(s) x (two
rounds for the stationary form, whose left vector comes from the same factorisation), so the
derivative is the converged answer's.
"""

from __future__ import annotations

import torch

from ..assembly import MATRIX_FIELDS, SystemMatrices
from ..solve import one_thread
from ..solve.stationary import stationary_real_form

#: bytes of the (chunk, n, n) complex matrices held at once
CHUNK_BYTES = 1 << 27
#: relative step of the central differences in the speed (floor 1 rad/s)
SPEED_STEP = 1e-6
#: the inverse iteration's shift from the eigenvalue, relative: T(s) itself is singular to round-off
SHIFT = 1e-11


def matrices_at(system: SystemMatrices, omega: torch.Tensor, form: str) -> tuple[torch.Tensor, ...]:
    """(A2, A1, A0) (B, S, n, n) complex of `form` at speeds omega (B, S) rad/s."""
    if form == "complex":
        return system.at(omega)
    return tuple(X.to(torch.complex128) for X in stationary_real_form(system, omega))


def _forms(y: torch.Tensor, A: tuple[torch.Tensor, ...], x: torch.Tensor) -> list[torch.Tensor]:
    """y_k^T X x_k (c, k) per mode of each matrix X (c, n, n) of A; y, x (c, n, k)."""
    return [torch.einsum("cnk,cnk->ck", y, X @ x) for X in A]


def _at(forms: list[torch.Tensor], s: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """y^T T(s) x and y^T T'(s) x (c, k) from the forms of (A2, A1, A0)."""
    f2, f1, f0 = forms
    return (f2 * s + f1) * s + f0, 2 * s * f2 + f1


def _inverse_iteration(A, s: torch.Tensor, x: torch.Tensor, left: bool):
    """T(s)^-1 T'(s) x per mode (c, n, k), and with left=True T(s)^-H x too (the left vector's
    conjugate direction), from one LU of T(s) = (A2 s + A1) s + A0 per mode, built one at a time
    (a (c, k, n, n) stack would be most of the cost) on one thread."""
    A2, A1, A0 = A
    rhs = 2 * s[:, None, :] * (A2 @ x) + A1 @ x  # T'(s) x: (c, n, k)
    right, adjoint = torch.empty_like(x), torch.empty_like(x)
    with one_thread():
        for c in range(x.shape[0]):
            for k in range(x.shape[-1]):
                T = (A2[c] * s[c, k] + A1[c]) * s[c, k] + A0[c]
                lu, pivots = torch.linalg.lu_factor(T)
                right[c, :, k] = torch.linalg.lu_solve(lu, pivots, rhs[c, :, k, None])[:, 0]
                if left:
                    adjoint[c, :, k] = torch.linalg.lu_solve(lu, pivots, x[c, :, k, None], adjoint=True)[:, 0]
    return right, adjoint


def _unit(v: torch.Tensor) -> torch.Tensor:
    return v / torch.linalg.vector_norm(v, dim=-2, keepdim=True)


def refined(A, s: torch.Tensor, x: torch.Tensor, symmetric: bool, ritz: bool):
    """(s, x, y) of modes s (c, k), x (c, n, k) of the matrices A (c, n, n): the right and left
    eigenvectors (unit) and the eigenvalue made the full problem's (module docstring); a
    symmetric form's exact vectors (ritz=False) are returned as they are, y = x."""
    if symmetric and not ritz:
        return s, x, x
    for _ in range(1 if symmetric else 2):
        right, adjoint = _inverse_iteration(A, s * (1 + SHIFT), x, left=not symmetric)
        x = _unit(right)
        y = x if symmetric else _unit(adjoint.conj())  # T^T y = 0 is T^H conj(y) = 0
        value, slope = _at(_forms(y, A, x), s)
        s = s - value / slope  # Newton on y^T T(s) x = 0
    return s, x, y


def eigenvalue_derivatives(
    system: SystemMatrices,
    variants: SystemMatrices,
    spans: torch.Tensor,
    omega: torch.Tensor,
    s: torch.Tensor,
    x: torch.Tensor,
    form: str,
    ritz: bool,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(s, d s / d p (S, k, P), d s / d Omega (S, k)) of one rotor's modes s (S, k), vectors x
    (S, n, k) of `form` at speeds omega (S,) rad/s; `variants` holds each number's two
    perturbed rotors (2P members, plus then minus), `spans` (P,) the differences between them."""
    n, P = x.shape[-2], len(spans)
    chunk = max(1, CHUNK_BYTES // (16 * n * n * (2 * P + 4) * 3))
    ds_dp, ds_dom, s_out = [], [], []
    fields = None
    if form == "complex" and variants.bearing_tables is None and system.bearing_tables is None:
        # eq. (17)'s speed dependence is then C0 + Omega C1 and K0 + Omega K1 + Omega^2 K2 alone
        fields = [
            ((getattr(variants, f)[0::2] - getattr(variants, f)[1::2]) / spans[:, None, None]).to(torch.complex128)
            for f in MATRIX_FIELDS
        ]
    for start in range(0, len(omega), chunk):
        om = omega[start : start + chunk]
        A = tuple(X[0] for X in matrices_at(system, om[None], form))
        si, xi, yi = refined(A, s[start : start + chunk], x[start : start + chunk], form == "complex", ritz)
        denominator = _at(_forms(yi, A, xi), si)[1]
        step = SPEED_STEP * om.abs().clamp(min=1.0)
        high, low = om + step, (om - step).clamp(min=0.0)  # one-sided at rest: speeds are >= 0
        up, down = (matrices_at(system, speeds[None], form) for speeds in (high, low))
        dA = tuple((a[0] - b[0]) / (high - low)[:, None, None] for a, b in zip(up, down))
        ds_dom.append(-_at(_forms(yi, dA, xi), si)[0] / denominator)
        if fields is not None:  # from the speed-independent fields: no (P, c, n, n) matrices
            fM, fC0, fC1, fK0, fK1, fK2 = (torch.einsum("cnk,pnm,cmk->ckp", yi, X, xi) for X in fields)
            o = om.to(torch.complex128)[:, None, None]
            forms = [fM, fC0 + o * fC1, fK0 + o * fK1 + o**2 * fK2]  # eq. (17)'s C(Omega), K(Omega)
        else:
            variant_speeds = om[None].expand(len(variants.batch), -1)
            Av = matrices_at(variants, variant_speeds, form)  # (2P, c, n, n) each
            dAv = tuple((X[0::2] - X[1::2]) / spans[:, None, None, None] for X in Av)  # (P, c, n, n)
            forms = [torch.einsum("cnk,pcnm,cmk->ckp", yi, X, xi) for X in dAv]  # y^T dA x: (c, k, P)
        sp = si[..., None]
        ds_dp.append(-((forms[0] * sp + forms[1]) * sp + forms[2]) / denominator[..., None])
        s_out.append(si)
    return torch.cat(s_out), torch.cat(ds_dp), torch.cat(ds_dom)
