"""Clamped-free one-nodal-diameter modes of an annular Kirchhoff plate (paper 2.3, 3.1, 4.1, App. A).

The disk is clamped to a rigid hub at r = a and free at r = b.  Only modes with one nodal
diameter couple with shaft bending, so every mode is w = R(r) cos(theta) with

    R(r) = A J1(x) + B Y1(x) + C I1(x) + D K1(x),   x = beta r / b,   beta^4 = omega^2 rho h b^4 / D.

I1 grows and K1 decays like e^{+-x}, so the coefficients are stored scaled (``DiskModes.coefficients``):

    R(r) = c0 J1(x) + c1 Y1(x) + c2 e^{x - beta} ive(1, x) + c3 e^{x_a - x} kve(1, x),   x_a = beta a / b,

i.e. C = c2 e^{-beta} and D = c3 e^{x_a}.  Both exponential factors are <= 1 on [a, b], which keeps
the 4x4 boundary-condition system well conditioned for any number of nodal circles.
"""

from __future__ import annotations

import functools
import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from scipy.optimize.elementwise import find_root
from scipy.special import comb, ive, jv, kve, yv

from ..quadrature import gauss_legendre

__all__ = [
    "DiskMatrices",
    "DiskModes",
    "centrifugal_stress_resultants",
    "clamped_free_betas",
    "disk_blocks",
    "disk_modes",
]

# Root scan in t = beta (1 - a/b): roots are roughly pi apart in t (beam-like for narrow annuli;
# at least 2.8 apart for a/b from 0.01 to 0.99 and nu from 0 to 0.49, the first near t = 1.8),
# so a step of 0.25 cannot jump over a pair.  det ~ beta^8 -> 0 as beta -> 0 without changing sign.
_SCAN_START = 0.1
_SCAN_STEP = 0.25
_SCAN_CHUNK = 32  # 8 units of t: two or three roots per chunk
_SCAN_MAX_T = 1.0e4
_RTOL = 4 * np.finfo(float).eps  # brentq's tightest allowed relative tolerance
_NORM_QUAD = 96  # Gauss-Legendre points per graded part for the normalisation integrals in x


def _graded_rule(lo: float, hi: float, n: int) -> tuple[np.ndarray, np.ndarray]:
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


def _basis_derivatives(x, beta, x_a, k_max: int) -> list[np.ndarray]:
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
    return _basis_derivatives(x, beta, x_a, k)[k]


def _bc_matrix(beta, radius_ratio: float, poisson_ratio: float) -> np.ndarray:
    """Boundary-condition matrix (..., 4, 4) in x, each row scaled to unit norm."""
    beta = np.asarray(beta, dtype=float)
    nu = poisson_ratio
    x_a = radius_ratio * beta
    inner = _basis_derivatives(x_a, beta, x_a, 1)
    r0, r1, r2, r3 = _basis_derivatives(beta, beta, x_a, 3)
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
        x, w = _graded_rule(x_a, beta, _NORM_QUAD)
        values = _basis(x, beta, x_a, 0) @ c
        c = c / np.sqrt(np.dot(w, values**2 * x))
        if np.dot(w, values * x**2) < 0.0:
            c = -c
        coefficients[n] = c
    betas_arr = np.array(betas, dtype=float)
    betas_arr.setflags(write=False)
    coefficients.setflags(write=False)
    return betas_arr, coefficients


def _cached_unit_modes(radius_ratio: float, poisson_ratio: float, n_modes: int):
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


_LARGEST: dict[tuple[float, float], int] = {}


def clamped_free_betas(radius_ratio: float, poisson_ratio: float, n_modes: int) -> np.ndarray:
    """Frequency parameters beta_n (n = 0, 1, ... nodal circles), ascending, for inner/outer radius a/b."""
    betas, _ = _cached_unit_modes(radius_ratio, poisson_ratio, n_modes)
    return betas.copy()


def centrifugal_stress_resultants(r, inner_radius, outer_radius, density, thickness, poisson_ratio):
    """Plane-stress resultants (N_r, N_theta) of the spinning annulus, in N/m per (rad/s)^2.

    Appendix A of the paper with Omega = 1: zero radial displacement at r = a, traction-free at r = b.
    """
    r = np.asarray(r, dtype=float)
    a, b, nu = float(inner_radius), float(outer_radius), float(poisson_ratio)
    scale = float(density) * float(thickness) / 8.0
    denominator = (1.0 + nu) * b**2 + (1.0 - nu) * a**2
    c1 = ((1.0 + nu) * (3.0 + nu) * b**4 + (1.0 - nu**2) * a**4) / denominator
    c2 = b**2 * a**2 * ((1.0 - nu) * (3.0 + nu) * b**2 - (1.0 - nu**2) * a**2) / denominator
    n_r = scale * (-(3.0 + nu) * r**2 + c1 + c2 / r**2)
    n_theta = scale * (-(1.0 + 3.0 * nu) * r**2 + c1 - c2 / r**2)
    return n_r, n_theta


# eq=False: the fields are arrays, so value equality/hashing would be ill-defined.
@dataclass(frozen=True, eq=False)
class DiskMatrices:
    """Modal matrices of one disk (theta already integrated); (n, n) or (n,), float64."""

    mass: np.ndarray  # pi rho h int R_i R_j r dr (identity for mass-normalised modes)
    elastic: np.ndarray  # plate bending stiffness (diag(omega^2) for exact modes)
    centrifugal: np.ndarray  # geometric stiffness per Omega^2
    moment: np.ndarray  # pi rho h int R_i r^2 dr, couples the disk to the shaft slope


@dataclass(frozen=True, eq=False)
class DiskModes:
    """Clamped-free one-nodal-diameter modes of an annular plate, mass-normalised.

    ``coefficients[n] = (c0, c1, c2, c3)`` in the scaled form of the module docstring:
    R_n(r) = c0 J1(x) + c1 Y1(x) + c2 e^{x-beta_n} ive(1, x) + c3 e^{x_a-x} kve(1, x), x = beta_n r/b,
    x_a = beta_n a/b, normalised so that pi rho h int_a^b R_n^2 r dr = 1 and int_a^b R_n r^2 dr > 0.
    """

    inner_radius: float
    outer_radius: float
    thickness: float
    density: float
    youngs_modulus: float
    poisson_ratio: float
    betas: np.ndarray  # (n,)
    coefficients: np.ndarray  # (n, 4)

    @property
    def n_modes(self) -> int:
        return int(np.shape(self.betas)[0])

    @property
    def flexural_rigidity(self) -> float:
        return self.youngs_modulus * self.thickness**3 / (12.0 * (1.0 - self.poisson_ratio**2))

    @property
    def omegas(self) -> np.ndarray:
        """Natural frequencies at rest, rad/s."""
        betas = np.asarray(self.betas, dtype=float)
        stiffness_per_mass = self.flexural_rigidity / (self.density * self.thickness)
        return betas**2 / self.outer_radius**2 * np.sqrt(stiffness_per_mass)

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omegas / (2.0 * np.pi)

    def radial(self, r, derivative: int = 0) -> np.ndarray:
        """d^k R_n / dr^k (k = ``derivative`` in 0..3, units 1/m^k times R); shape (n,) + shape(r)."""
        if derivative not in (0, 1, 2, 3):
            raise ValueError(f"derivative must be 0, 1, 2 or 3, got {derivative}")
        return self.radials(r, derivative)[derivative]

    def radials(self, r, k_max: int) -> list[np.ndarray]:
        """[R_n, dR_n/dr, ..., d^k_max R_n/dr^k_max] at r, each (n,) + shape(r): one Bessel
        evaluation for all of them."""
        r = np.asarray(r, dtype=float)
        betas = np.asarray(self.betas, dtype=float).reshape((-1,) + (1,) * r.ndim)
        x = betas * r / self.outer_radius
        x_a = betas * (self.inner_radius / self.outer_radius)
        coefficients = np.asarray(self.coefficients, dtype=float).reshape((-1,) + (1,) * r.ndim + (4,))
        return [
            (basis * coefficients).sum(-1) * (betas / self.outer_radius) ** k
            for k, basis in enumerate(_basis_derivatives(x, betas, x_a, k_max))
        ]

    def matrices(self, n_quad: int | None = None) -> DiskMatrices:
        """Modal mass, elastic, centrifugal (per Omega^2) and moment arrays by Gauss-Legendre on [a, b]
        (n_quad points per geometrically graded part; default 48 up to 10 modes, which agrees with
        64 to 5e-15 for hub ratios 0.15-0.6, else 16 + 4 n).  Every entry is summed on its own
        (einsum, no BLAS), so the first k modes' blocks are the same bits for any n >= k."""
        a, b, nu = self.inner_radius, self.outer_radius, self.poisson_ratio
        rho_h = self.density * self.thickness
        n_quad = (48 if self.n_modes <= 10 else 16 + 4 * self.n_modes) if n_quad is None else int(n_quad)
        r, w = _graded_rule(a, b, n_quad)
        w = w * r  # includes the polar Jacobian r
        r0, r1, r2 = self.radials(r, 2)
        p = r1 / r - r0 / r**2
        lap = r2 + p
        n_r, n_theta = centrifugal_stress_resultants(r, a, b, self.density, self.thickness, nu)

        def gram(f, g):
            return np.pi * np.einsum("iq,jq->ij", f * w, g)

        mass = rho_h * gram(r0, r0)
        elastic = self.flexural_rigidity * (
            gram(lap, lap) - (1.0 - nu) * (gram(r2, p) + gram(p, r2)) + 2.0 * (1.0 - nu) * gram(p, p)
        )
        centrifugal = gram(n_r * r1, r1) + gram(n_theta * r0 / r**2, r0)
        moment = np.pi * rho_h * np.einsum("iq,q->i", r0 * w, r)
        return DiskMatrices(mass=mass, elastic=elastic, centrifugal=centrifugal, moment=moment)


def disk_modes(
    inner_radius: float,
    outer_radius: float,
    thickness: float,
    density: float,
    youngs_modulus: float,
    poisson_ratio: float,
    n_modes: int,
) -> DiskModes:
    """Lowest ``n_modes`` clamped-free one-nodal-diameter modes (n = 0, 1, ... nodal circles)."""
    a, b = float(inner_radius), float(outer_radius)
    h, rho, e, nu = float(thickness), float(density), float(youngs_modulus), float(poisson_ratio)
    for name, value in (("inner_radius", a), ("thickness", h), ("density", rho), ("youngs_modulus", e)):
        if not value > 0.0:
            raise ValueError(f"{name} must be positive, got {value}")
    if not b > a:
        raise ValueError(f"outer_radius must exceed inner_radius, got a={a}, b={b}")
    betas, unit = _cached_unit_modes(a / b, nu, n_modes)
    # int R^2 r dr = (b/beta)^2 int R^2 x dx, so this scaling makes pi rho h int R^2 r dr = 1.
    scale = betas / (b * np.sqrt(np.pi * rho * h))
    return DiskModes(
        inner_radius=a,
        outer_radius=b,
        thickness=h,
        density=rho,
        youngs_modulus=e,
        poisson_ratio=nu,
        betas=betas.copy(),
        coefficients=unit * scale[:, None],
    )


_BLOCKS: OrderedDict[tuple, tuple[DiskModes, DiskMatrices]] = OrderedDict()
_BLOCKS_KEPT = 4096  # disks; a 1024-sample dataset of four disks fits


def disk_blocks(
    inner_radius: float,
    outer_radius: float,
    thickness: float,
    density: float,
    youngs_modulus: float,
    poisson_ratio: float,
    n_modes: int,
) -> tuple[DiskModes, DiskMatrices]:
    """`disk_modes(...)` and its `matrices()`, cached per disk: a disk asked for n modes is
    computed with n + 1 and later requests for up to that many are sliced from it, so the
    error estimate's richer basis (one more plate mode, Modes.error_estimate) costs nothing here."""
    key = tuple(float(v) for v in (inner_radius, outer_radius, thickness, density, youngs_modulus, poisson_ratio))
    # (the first k modes' blocks are the same bits whatever n they were computed with, so what
    # was computed before in this process does not change a result)
    hit = _BLOCKS.get(key)
    if hit is None or hit[0].n_modes < n_modes:
        modes = disk_modes(*key, n_modes + 1)
        hit = _BLOCKS[key] = (modes, modes.matrices())
        if len(_BLOCKS) > _BLOCKS_KEPT:
            _BLOCKS.popitem(last=False)
    _BLOCKS.move_to_end(key)
    modes, mats = hit
    n = int(n_modes)
    part = DiskModes(
        modes.inner_radius,
        modes.outer_radius,
        modes.thickness,
        modes.density,
        modes.youngs_modulus,
        modes.poisson_ratio,
        modes.betas[:n],
        modes.coefficients[:n],
    )
    return part, DiskMatrices(mats.mass[:n, :n], mats.elastic[:n, :n], mats.centrifugal[:n, :n], mats.moment[:n])
