"""The finite-length plain journal bearing: its equilibrium and eight coefficients from
Reynolds' equation solved by finite differences (reynolds.py), in the frames and units of
journal.py (docs/journal-bearings.md)."""

from __future__ import annotations

import math

import numpy as np

from ..model.journal import Journal
from ..validation import bounded
from .journal import GRAVITY, JournalCoefficients, checked_eccentricity, checked_load, checked_speed, eccentricity_root
from .reynolds import film

#: the finite-length solution refuses beyond this one (a 60 x 20 grid resolves the film to about 0.95)
FINITE_MAX_ECCENTRICITY = 0.95
#: perturbations of the finite-length film: position (in c) and velocity (in c Omega).  Each
#: perturbed film finds its own ruptured zone: holding the equilibrium's instead (first-order exact
#: in the continuum) made the coefficients jump by 1-2 % where one node of the grid changed sides
#: under a load change of 1e-9; a step of 1 % of c spans such changes (smooth to 1e-6)
STEP = 1e-2


def finite_bearing_load_capacity(
    geometry: Journal,
    eccentricity_ratio: float,
    speed_rad_s: float,
    *,
    n_theta: int = 60,
    n_z: int = 20,
    cavitation: str = "reynolds",
) -> tuple[float, float]:
    """(W in N, attitude angle phi in rad) of the finite-length film at this eccentricity ratio."""
    e = checked_eccentricity(eccentricity_ratio)
    speed = bounded(speed_rad_s, "speed_rad_s", 0.0)
    f = film(geometry.slenderness, (max(e, 1e-9), 0.0), n_theta=n_theta, n_z=n_z, cavitation=cavitation).force
    size = float(np.hypot(*f)) * (e / max(e, 1e-9))  # the film is linear in epsilon near 0
    return _finite_scale(geometry, speed) * size, math.atan2(f[1], -f[0])


def finite_bearing(
    geometry: Journal,
    load_n: float,
    speed_rad_s: float,
    load_angle_rad: float = GRAVITY,
    *,
    n_theta: int = 60,
    n_z: int = 20,
    cavitation: str = "reynolds",
    max_eccentricity: float = FINITE_MAX_ECCENTRICITY,
) -> JournalCoefficients:
    """The finite-length bearing's equilibrium (a root search on epsilon) and its eight coefficients
    by central differences of the film force in the journal's position and velocity (STEP), each
    perturbed film with its own ruptured zone."""
    load, speed = checked_load(load_n), checked_speed(speed_rad_s, load_n)
    scale = _finite_scale(geometry, speed)
    grid = {"n_theta": n_theta, "n_z": n_z, "cavitation": cavitation}
    ld = geometry.slenderness

    def excess(e: float) -> float:
        return scale * float(np.hypot(*film(ld, (e, 0.0), **grid).force)) - load  # type: ignore[arg-type]

    capacity = excess(max_eccentricity) + load
    e = eccentricity_root(excess, load, capacity, max_eccentricity)
    f = film(ld, (max(e, 1e-9), 0.0), **grid).force  # type: ignore[arg-type]
    phi = math.atan2(f[1], -f[0])  # the load is -f: the line of centres lies phi ahead of it
    at = (e * math.cos(phi), e * math.sin(phi))  # the journal in the load frame
    centre = film(ld, at, **grid)  # type: ignore[arg-type]

    def force(dq: tuple[float, float], dq_dot: tuple[float, float]) -> np.ndarray:
        moved = (at[0] + dq[0], at[1] + dq[1])
        return film(ld, moved, dq_dot, start=centre, **grid).force  # type: ignore[arg-type]

    k, c = np.empty((2, 2)), np.empty((2, 2))
    for j, (plus, minus) in enumerate((((STEP, 0.0), (-STEP, 0.0)), ((0.0, STEP), (0.0, -STEP)))):
        k[:, j] = -(force(plus, (0.0, 0.0)) - force(minus, (0.0, 0.0))) / (2 * STEP)
        c[:, j] = -(force((0.0, 0.0), plus) - force((0.0, 0.0), minus)) / (2 * STEP)
    r_c = geometry.radius**4 / geometry.radial_clearance**3
    return JournalCoefficients(
        f"finite ({n_theta} x {n_z}, {cavitation})",
        geometry,
        load,
        speed,
        bounded(load_angle_rad, "load_angle_rad"),
        e,
        phi,
        geometry.viscosity * speed * r_c * k,
        geometry.viscosity * r_c * c,
    )


def _finite_scale(geometry: Journal, speed: float) -> float:
    """mu Omega R^4 / c^2: the film force in N."""
    return geometry.viscosity * speed * geometry.radius**4 / geometry.radial_clearance**2
