"""Plain cylindrical fluid-film journal bearings: from the geometry, the static load and the
speed to the equilibrium and the eight linearised coefficients (docs/journal-bearings.md).

Frames and signs.  The journal spins at Omega > 0 about +z, from x towards y (the rotor's v
towards w).  The load frame (u, v) has u along the static load W on the journal (the weight it
carries: the bearing pushes back along -u) and v = z x u, 90 deg ahead of u in the sense of
rotation.  The journal's centre settles at e = epsilon c, the attitude angle phi ahead of u in
that sense; the film is thinnest there, h_min = c (1 - epsilon).  Small motions q about it give
the bearing's force on the journal F = -W u - K q - C q_dot, k_ij = -dF_i/dq_j, c_ij =
-dF_i/dq_dot_j.  In the fixed frame, the load at `load_angle_rad` from x towards y (default
-pi/2: along -y, gravity), K_xy = T K_uv T^T with T = [u v] = rotation by that angle.

Sommerfeld number (Raimondi & Boyd; Childs; Someya): S = mu N L D / W (R / c)^2, N = Omega / 2 pi
in rev/s.  The short bearing's modified one (Friswell et al., section 5.5): S_s = mu Omega D L^3 /
(8 W c^2) = pi (L / D)^2 S.  Dimensionless coefficients: k_ij c / W and c_ij c Omega / W, in the
load frame these are Someya's K_ij, B_ij (x along the load); in the fixed frame with the load along
-y, Friswell's a_ij, b_ij (their u horizontal, v up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..model.journal import Journal
from ..validation import bounded

#: the short bearing refuses a load that needs a larger eccentricity ratio (h_min < 1 % of c)
SHORT_MAX_ECCENTRICITY = 0.99

GRAVITY = -math.pi / 2  # the load along -y


@dataclass(frozen=True, eq=False)
class JournalCoefficients:
    """A bearing at its equilibrium: eccentricity, attitude and the eight coefficients."""

    model: str  #: "short (Ocvirk)" or "finite (n_theta x n_z, cavitation)"
    geometry: Journal  #: the bearing
    load_n: float  #: W
    speed_rad_s: float  #: Omega
    load_angle_rad: float  #: direction of the load from x towards y
    eccentricity_ratio: float  #: epsilon = e / c
    attitude_angle_rad: float  #: phi, from the load to the line of centres in the sense of rotation
    stiffness_load_frame: np.ndarray  #: [[k_uu, k_uv], [k_vu, k_vv]], N/m
    damping_load_frame: np.ndarray  #: [[c_uu, c_uv], [c_vu, c_vv]], N s/m

    @property
    def sommerfeld_number(self) -> float:
        return self.geometry.sommerfeld_number(self.load_n, self.speed_rad_s)

    @property
    def modified_sommerfeld_number(self) -> float:
        """S_s = pi (L / D)^2 S = mu Omega D L^3 / (8 W c^2)."""
        return math.pi * self.geometry.slenderness**2 * self.sommerfeld_number

    @property
    def min_film_thickness_m(self) -> float:
        return self.geometry.radial_clearance * (1.0 - self.eccentricity_ratio)

    @property
    def journal_position_m(self) -> np.ndarray:
        """(x, y) of the journal's centre from the bearing's, m."""
        angle = self.load_angle_rad + self.attitude_angle_rad
        return self.eccentricity_ratio * self.geometry.radial_clearance * np.array([math.cos(angle), math.sin(angle)])

    @property
    def stiffness(self) -> np.ndarray:
        """[[k_xx, k_xy], [k_yx, k_yy]], N/m, fixed frame."""
        return load_frame_to_fixed(self.stiffness_load_frame, self.load_angle_rad)

    @property
    def damping(self) -> np.ndarray:
        """[[c_xx, c_xy], [c_yx, c_yy]], N s/m, fixed frame."""
        return load_frame_to_fixed(self.damping_load_frame, self.load_angle_rad)

    @property
    def dimensionless_stiffness(self) -> np.ndarray:
        """k_ij c / W, load frame (Someya's K_ij)."""
        return self.stiffness_load_frame * self.geometry.radial_clearance / self.load_n

    @property
    def dimensionless_damping(self) -> np.ndarray:
        """c_ij c Omega / W, load frame (Someya's B_ij)."""
        return self.damping_load_frame * self.geometry.radial_clearance * self.speed_rad_s / self.load_n

    def coefficients(self) -> dict[str, float]:
        """The eight fixed-frame coefficients by name: k_xx, k_xy, k_yx, k_yy (N/m), c_xx ... (N s/m)."""
        out = {}
        for letter, matrix in (("k", self.stiffness), ("c", self.damping)):
            for (i, j), value in np.ndenumerate(matrix):
                out[f"{letter}_{'xy'[i]}{'xy'[j]}"] = float(value)
        return out


def load_frame_to_fixed(matrix: np.ndarray, load_angle_rad: float = GRAVITY) -> np.ndarray:
    """A 2x2 coefficient matrix of the load frame (u, v) in the fixed frame (x, y)."""
    a = bounded(load_angle_rad, "load_angle_rad")
    turn = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    return turn @ np.asarray(matrix, dtype=np.float64) @ turn.T


# --- the short bearing (Ocvirk): pressure confined to the half of the film that converges ---


def short_bearing_load_capacity(geometry: Journal, eccentricity_ratio: float, speed_rad_s: float) -> float:
    """W = mu Omega R L^3 / c^2 * epsilon sqrt(pi^2 (1 - epsilon^2) + 16 epsilon^2) / (4 (1 - epsilon^2)^2), N."""
    e = checked_eccentricity(eccentricity_ratio)
    speed = bounded(speed_rad_s, "speed_rad_s", 0.0)
    return _short_scale(geometry, speed) * _short_load(e)


def short_bearing_attitude_angle(eccentricity_ratio: float) -> float:
    """tan(phi) = pi sqrt(1 - epsilon^2) / (4 epsilon), rad."""
    e = checked_eccentricity(eccentricity_ratio)
    return math.atan2(math.pi * math.sqrt(1 - e * e), 4 * e)


def short_bearing_eccentricity(
    geometry: Journal, load_n: float, speed_rad_s: float, *, max_eccentricity: float = SHORT_MAX_ECCENTRICITY
) -> float:
    """The eccentricity ratio that carries the load: the root of W(epsilon) = load (brentq)."""
    load, speed = checked_load(load_n), checked_speed(speed_rad_s, load_n)
    scale = _short_scale(geometry, speed)
    return eccentricity_root(
        lambda e: scale * _short_load(e) - load, load, scale * _short_load(max_eccentricity), max_eccentricity
    )


def short_bearing_dimensionless(eccentricity_ratio: float) -> tuple[np.ndarray, np.ndarray]:
    """k_ij c / W and c_ij c Omega / W of the short bearing in the load frame, 0 < epsilon < 1 (Friswell
    et al., section 5.5, give them as a_ij, b_ij in the fixed frame with the load along -y)."""
    e = bounded(eccentricity_ratio, "eccentricity_ratio", 0.0, strict=True)
    if e >= 1.0:
        raise ValueError(f"eccentricity_ratio = {eccentricity_ratio!r}: must be below 1")
    k, c = _short_coefficients(e)
    return k / _short_load(e), c / _short_load(e)


def short_bearing(
    geometry: Journal,
    load_n: float,
    speed_rad_s: float,
    load_angle_rad: float = GRAVITY,
    *,
    max_eccentricity: float = SHORT_MAX_ECCENTRICITY,
) -> JournalCoefficients:
    """The short bearing's equilibrium and closed-form coefficients (no load: epsilon = 0, phi = pi/2)."""
    load, speed = checked_load(load_n), checked_speed(speed_rad_s, load_n)
    e = short_bearing_eccentricity(geometry, load, speed, max_eccentricity=max_eccentricity)
    k, c = _short_coefficients(e)
    scale = _short_scale(geometry, speed) / geometry.radial_clearance  # mu Omega R L^3 / c^3
    return JournalCoefficients(
        "short (Ocvirk)",
        geometry,
        load,
        speed,
        bounded(load_angle_rad, "load_angle_rad"),
        e,
        math.atan2(math.pi * math.sqrt(1 - e * e), 4 * e),
        scale * k,
        scale / speed * c,
    )


def _short_load(e: float) -> float:
    return e * math.sqrt(math.pi**2 * (1 - e * e) + 16 * e * e) / (4 * (1 - e * e) ** 2)


def _short_scale(geometry: Journal, speed: float) -> float:
    """mu Omega R L^3 / c^2."""
    g = geometry
    return g.viscosity * speed * g.radius * g.length**3 / g.radial_clearance**2


def _short_coefficients(e: float) -> tuple[np.ndarray, np.ndarray]:
    """The load frame's K in mu Omega R L^3 / c^3 and C in mu R L^3 / c^3: Friswell's a_ij and b_ij
    times W(epsilon) / (mu Omega R L^3 / c^2), with their 1 / epsilon cancelled (finite at epsilon = 0).
    Friswell et al. write them in the fixed frame with the load along -y (their u horizontal, v up):
    our uu, uv, vu, vv are their vv, -vu, -uv, uu."""
    pi2, e2, s = math.pi**2, e * e, 1 - e * e
    q = pi2 * s + 16 * e2
    k = np.array(
        [
            [
                e * (pi2 * (1 + 2 * e2) + 32 * e2 * (1 + e2) / s) / (q * s**2),
                math.pi * (pi2 * s * (1 + 2 * e2) + 32 * e2 * (1 + e2)) / (4 * q * s**2.5),
            ],
            [-math.pi * (pi2 * s**2 - 16 * e2 * e2) / (4 * q * s**2.5), e * (pi2 * (2 - e2) + 16 * e2) / (q * s**2)],
        ]
    )
    cross = 2 * e * (pi2 * (1 + 2 * e2) - 16 * e2) / (q * s**2)
    c = np.array(
        [
            [math.pi * (pi2 * s**2 + 48 * e2) / (2 * q * s**2.5), cross],
            [cross, math.pi * (pi2 * (1 + 2 * e2) - 16 * e2) / (2 * q * s**1.5)],
        ]
    )
    return k, c


# --- input checks and the root search ---


def checked_load(load_n: float) -> float:
    return bounded(load_n, "load_n", 0.0)


def checked_speed(speed_rad_s: float, load_n: float) -> float:
    speed = bounded(speed_rad_s, "speed_rad_s", 0.0)
    if speed == 0.0:
        raise ValueError(
            f"load_n = {float(load_n):g} N at speed_rad_s = 0: a journal bearing at rest carries no load"
            " (its hydrodynamic capacity, proportional to the speed, is 0 N)"
        )
    return speed


def checked_eccentricity(value: float) -> float:
    e = bounded(value, "eccentricity_ratio", 0.0)
    if e >= 1.0:
        raise ValueError(f"eccentricity_ratio = {value!r}: must be below 1 (the journal touches the bore at 1)")
    return e


def eccentricity_root(excess, load: float, capacity: float, max_eccentricity: float) -> float:
    """The eccentricity ratio where excess(epsilon) = W(epsilon) - load crosses zero, in [0, max]."""
    if load == 0.0:
        return 0.0
    if capacity < load:
        raise ValueError(
            f"load_n = {load:g} N: more than the bearing carries at this speed, {capacity:g} N"
            f" (at eccentricity ratio {max_eccentricity:g}, minimum film {1 - max_eccentricity:g} c)"
        )
    return float(brentq(excess, 0.0, max_eccentricity, xtol=1e-13, rtol=1e-13))
