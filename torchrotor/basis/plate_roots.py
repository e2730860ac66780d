"""The characteristic equation of the clamped-free one-nodal-diameter annular plate and its roots.

R(r) = c0 J1(x) + c1 Y1(x) + c2 e^{x - beta} ive(1, x) + c3 e^{x_a - x} kve(1, x), x = beta r / b,
x_a = beta a / b (see disk.py for why the coefficients are scaled); clamped at the hub
(R = R' = 0 at x_a), free at the rim (zero moment and effective shear).  The roots beta are
bracketed by a scan in t = beta (1 - a/b) and polished together with scipy's elementwise find_root.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy.optimize.elementwise import find_root
from scipy.special import comb, ive, jv, kve, yv

from ..quadrature import gauss_legendre

# Root scan in t = beta (1 - a/b): roots are roughly pi apart in t (beam-like for narrow annuli;
# at least 2.8 apart for a/b from 0.01 to 0.99 and nu from 0 to 0.49, the first near t = 1.8),
# so a step of 0.25 cannot jump over a pair.  det ~ beta^8 -> 0 as beta -> 0 without changing sign.
_SCAN_START = 0.1


_SCAN_STEP = 0.25


_SCAN_CHUNK = 32  # 8 units of t: two or three roots per chunk


_SCAN_MAX_T = 1.0e4


_RTOL = 4 * np.finfo(float).eps  # brentq's tightest allowed relative tolerance


_NORM_QUAD = 96  # Gauss-Legendre points per graded part for the normalisation integrals in x


def graded_rule(lo: float, hi: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre on [lo, hi] split geometrically (each part spans at most a factor 4):
    the plate functions vary on the scale of r near a small hub, so a uniform rule would
    under-resolve them there."""
    parts = max(1, int(np.ceil(np.log(hi / lo) / np.log(4.0))))
    edges = lo * (hi / lo) ** (np.arange(parts + 1) / parts)
    t, w = gauss_legendre(n)
    x = (0.5 * np.diff(edges)[:, None] * (t + 1.0) + edges[:-1, None]).ravel()
    return x, (0.5 * np.diff(edges)[:, None] * w).ravel()


@functools.cache
def _derivative_weights(k_max: int) -> np.ndarray:
    """(k_max + 1, 4, k_max + 2): row k, function f (J, Y, I, K), the weight of order n in
    d^k Z_1/dx^k = 2^-k sum_j binom(k, j) (+-1)^j Z_{1-k+2j} (the sign (-1)^j for J and Y,
    none for I, (-1)^k for K), orders folded onto n = |1-k+2j| by J_-n = (-1)^n J_n (the same for
    Y), I_-n = I_n, K_-n = K_n."""
    w = np.zeros((k_max + 1, 4, k_max + 2))
    for k in range(k_max + 1):
        for j in range(k + 1):
            order = 1 - k + 2 * j
            n, weight = abs(order), comb(k, j) / 2.0**k
            flip = (-1.0) ** n if order < 0 else 1.0
            w[k, 0, n] += weight * (-1.0) ** j * flip
            w[k, 1, n] += weight * (-1.0) ** j * flip
            w[k, 2, n] += weight
            w[k, 3, n] += (-1.0) ** k * weight
    w.setflags(write=False)
    return w


def basis_derivatives(x, beta, x_a, k_max: int) -> list[np.ndarray]:
    """The four scaled basis functions and their x-derivatives 0..k_max, each (..., 4): every
    derivative needs only the orders 0..k_max + 1 (`_derivative_weights`), evaluated once; the
    scale factors e^{x - beta} (I) and e^{x_a - x} (K) are applied after."""
    x = np.asarray(x, dtype=float)
    xe = x[..., None]
    weights = _derivative_weights(k_max)
    n = np.arange(k_max + 2)
    if k_max == 0:  # the functions themselves: order 1 only
        n, weights = n[1:], weights[..., 1:]
    table = np.stack([jv(n, xe), yv(n, xe), ive(n, xe), kve(n, xe)], axis=-2)  # (..., 4, orders)
    scale = np.stack(np.broadcast_arrays(np.ones_like(x), np.ones_like(x), np.exp(x - beta), np.exp(x_a - x)), axis=-1)
    return [(table * weights[k]).sum(-1) * scale for k in range(k_max + 1)]


def _basis(x, beta, x_a, k: int) -> np.ndarray:
    """k-th x-derivative of the four scaled basis functions, stacked on a new last axis."""
    return basis_derivatives(x, beta, x_a, k)[k]


def _bc_matrix(beta, radius_ratio: float, poisson_ratio: float) -> np.ndarray:
    """Boundary-condition matrix (..., 4, 4) in x, each row scaled to unit norm."""
    beta = np.asarray(beta, dtype=float)
    nu = poisson_ratio
    x_a = radius_ratio * beta
    inner = basis_derivatives(x_a, beta, x_a, 1)
    r0, r1, r2, r3 = basis_derivatives(beta, beta, x_a, 3)
    x = beta[..., None]
    moment = r2 + nu * (r1 / x - r0 / x**2)
    shear = r3 + r2 / x - (3.0 - nu) * r1 / x**2 + (3.0 - nu) * r0 / x**3
    rows = np.stack([inner[0], inner[1], moment, shear], axis=-2)
    # Positive row scaling leaves the sign of det (and the null space) unchanged.
    return rows / np.linalg.norm(rows, axis=-1, keepdims=True)


def _bc_determinant(beta, radius_ratio: float, poisson_ratio: float):
    return np.linalg.det(_bc_matrix(beta, radius_ratio, poisson_ratio))


def _check_ratio_nu(radius_ratio: float, poisson_ratio: float) -> None:
    if not 0.0 < radius_ratio < 1.0:
        raise ValueError(f"radius ratio a/b must lie in (0, 1), got {radius_ratio}")
    if not -1.0 < poisson_ratio < 0.5 + 1e-12:
        raise ValueError(f"Poisson's ratio must lie in (-1, 0.5], got {poisson_ratio}")


def _bracketed_roots(f, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Roots of f in the brackets [lo, hi], all at once (Chandrupatla's method, scipy's
    elementwise find_root), to 1e-15 + 4 eps |x| as brentq's xtol/rtol.  Each bracket is
    iterated on its own, so a root is the same whichever others are found with it."""
    if not len(lo):
        return np.empty(0)
    res = find_root(f, (lo, hi), tolerances={"xatol": 1e-15, "xrtol": _RTOL, "fatol": 0.0, "frtol": 0.0})
    if not np.all(res.success):
        raise RuntimeError("clamped-free root polishing did not converge")
    return res.x


@functools.lru_cache(maxsize=256)
def _unit_modes(radius_ratio: float, poisson_ratio: float, n_modes: int):
    """Roots beta_n and scaled coefficients with int_{x_a}^{beta} R^2 x dx = 1 and int R x^2 dx > 0.

    The scan grid does not depend on n_modes, so the first k roots are identical for any n_modes >= k.
    """
    eps, nu = radius_ratio, poisson_ratio
    width = 1.0 - eps
    f = functools.partial(_bc_determinant, radius_ratio=eps, poisson_ratio=nu)
    betas: list[float] = []
    t0 = _SCAN_START
    while len(betas) < n_modes:
        if t0 > _SCAN_MAX_T:
            raise RuntimeError("clamped-free root scan did not find enough roots")
        # one chunk for all the roots still missing (about pi apart in t), at least _SCAN_CHUNK steps
        steps = max(_SCAN_CHUNK, math.ceil((3.2 * (n_modes - len(betas)) + 2.0) / _SCAN_STEP))
        grid = (t0 + _SCAN_STEP * np.arange(steps + 1)) / width
        det = f(grid)
        i = np.nonzero(np.signbit(det[:-1]) != np.signbit(det[1:]))[0][: n_modes - len(betas)]
        betas.extend(_bracketed_roots(f, grid[i], grid[i + 1]).tolist())
        t0 += _SCAN_STEP * steps

    coefficients = np.empty((n_modes, 4))
    for n, beta in enumerate(betas):
        _, _, vt = np.linalg.svd(_bc_matrix(beta, eps, nu))
        c = vt[-1]
        x_a = eps * beta
        x, w = graded_rule(x_a, beta, _NORM_QUAD)
        values = _basis(x, beta, x_a, 0) @ c
        c = c / np.sqrt(np.dot(w, values**2 * x))
        if np.dot(w, values * x**2) < 0.0:
            c = -c
        coefficients[n] = c
    betas_arr = np.array(betas, dtype=float)
    betas_arr.setflags(write=False)
    coefficients.setflags(write=False)
    return betas_arr, coefficients


_LARGEST: dict[tuple[float, float], int] = {}


def cached_unit_modes(radius_ratio: float, poisson_ratio: float, n_modes: int):
    radius_ratio, poisson_ratio = float(radius_ratio), float(poisson_ratio)
    n_modes = int(n_modes)
    if n_modes < 0:
        raise ValueError(f"n_modes must be >= 0, got {n_modes}")
    _check_ratio_nu(radius_ratio, poisson_ratio)
    # The first k roots do not depend on how many are found, so a request is served from the
    # largest set found so far (disk_blocks asks for the error estimate's spare mode up front).
    key = (radius_ratio, poisson_ratio)
    largest = _LARGEST.get(key, -1)
    if largest < n_modes:
        largest = _LARGEST[key] = n_modes
    betas, coefficients = _unit_modes(radius_ratio, poisson_ratio, largest)
    return betas[:n_modes], coefficients[:n_modes]


def clamped_free_betas(radius_ratio: float, poisson_ratio: float, n_modes: int) -> np.ndarray:
    """Frequency parameters beta_n (n = 0, 1, ... nodal circles), ascending, for inner/outer radius a/b."""
    betas, _ = cached_unit_modes(radius_ratio, poisson_ratio, n_modes)
    return betas.copy()
