"""Clamped-free one-nodal-diameter modes of an annular Kirchhoff plate (paper 2.3, 3.1, 4.1, App. A):
the mode set of a disk and its matrices (the roots: plate_roots.py).

The disk is clamped to a rigid hub at r = a and free at r = b.  Only modes with one nodal
diameter couple with shaft bending, so every mode is w = R(r) cos(theta) with

    R(r) = A J1(x) + B Y1(x) + C I1(x) + D K1(x),   x = beta r / b,   beta^4 = omega^2 rho h b^4 / D.

I1 grows and K1 decays like e^{+-x}, so the coefficients are stored scaled (``DiskModes.coefficients``):

    R(r) = c0 J1(x) + c1 Y1(x) + c2 e^{x - beta} ive(1, x) + c3 e^{x_a - x} kve(1, x),   x_a = beta a / b,

i.e. C = c2 e^{-beta} and D = c3 e^{x_a}.  Both exponential factors are <= 1 on [a, b], which keeps
the 4x4 boundary-condition system well conditioned for any number of nodal circles.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from .plate_roots import basis_derivatives, cached_unit_modes, clamped_free_betas, graded_rule

__all__ = [
    "PlateMatrices",
    "DiskModes",
    "centrifugal_stress_resultants",
    "clamped_free_betas",
    "disk_blocks",
    "disk_modes",
]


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
class PlateMatrices:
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
            for k, basis in enumerate(basis_derivatives(x, betas, x_a, k_max))
        ]

    def matrices(self, n_quad: int | None = None) -> PlateMatrices:
        """Modal mass, elastic, centrifugal (per Omega^2) and moment arrays by Gauss-Legendre on [a, b]
        (n_quad points per geometrically graded part; default 48 up to 10 modes, which agrees with
        64 to 5e-15 for hub ratios 0.15-0.6, else 16 + 4 n).  Every entry is summed on its own
        (einsum, no BLAS), so the first k modes' blocks are the same bits for any n >= k."""
        a, b, nu = self.inner_radius, self.outer_radius, self.poisson_ratio
        rho_h = self.density * self.thickness
        n_quad = (48 if self.n_modes <= 10 else 16 + 4 * self.n_modes) if n_quad is None else int(n_quad)
        r, w = graded_rule(a, b, n_quad)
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
        return PlateMatrices(mass=mass, elastic=elastic, centrifugal=centrifugal, moment=moment)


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
    betas, unit = cached_unit_modes(a / b, nu, n_modes)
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


_BLOCKS: OrderedDict[tuple, tuple[DiskModes, PlateMatrices]] = OrderedDict()
_BLOCKS_KEPT = 4096  # disks; a 1024-sample dataset of four disks fits


def disk_blocks(
    inner_radius: float,
    outer_radius: float,
    thickness: float,
    density: float,
    youngs_modulus: float,
    poisson_ratio: float,
    n_modes: int,
) -> tuple[DiskModes, PlateMatrices]:
    """`disk_modes(...)` and its `matrices()`, cached per disk: a disk asked for n modes is
    computed with n + 1 and later requests for up to that many are sliced from it, so the
    error estimate's richer basis (one more plate mode, Modes.error_estimate) costs nothing here."""
    key = tuple(float(v) for v in (inner_radius, outer_radius, thickness, density, youngs_modulus, poisson_ratio))
    # (the first k modes' blocks are the same bits whatever n they were computed with, so what
    # was computed before in this process does not change a result)
    hit = _BLOCKS.get(key)
    if hit is None or hit[0].n_modes < n_modes:
        a, b, h, rho, E, nu = key
        modes = disk_modes(a, b, h, rho, E, nu, n_modes + 1)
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
    return part, PlateMatrices(mats.mass[:n, :n], mats.elastic[:n, :n], mats.centrifugal[:n, :n], mats.moment[:n])
