"""The parts of a rotor (material, shaft section, disk, bearing), each validating itself, with
the formulas of its rigid-body properties written once: the functions below take floats or
batched tensors alike (RotorBatch calls them on (B, n) tensors).

All quantities are SI: m, kg/m^3, Pa, N/m, N s/m.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..validation import NO_VALUE, RotorValidationError, non_negative_field, number_field, positive_field
from .journal import Journal
from .speed_tables import (
    ANISOTROPIC,
    COEFFICIENTS,
    SpeedTable,
    is_table,
    outside_field,
    speed_field,
    split_support,
    table_field,
)
from .tables import OMIT_DEFAULT

MAX_BEARING_STIFFNESS = 1e14  # N/m; journal bearings are 1e7..1e10, a rigid support 1e12
MAX_BEARING_DAMPING = 1e12  # N s/m; journal bearings are 1e4..1e7


def annulus_area(outer, inner):
    """A = pi (ro^2 - ri^2), m^2."""
    return math.pi * (outer**2 - inner**2)


def annulus_second_moment(outer, inner):
    """I = pi (ro^4 - ri^4) / 4, m^4."""
    return math.pi * (outer**4 - inner**4) / 4.0


def plate_mass(density, thickness, hub, rim):
    """m = rho h pi (b^2 - a^2) of an annular plate, kg."""
    return density * thickness * math.pi * (rim**2 - hub**2)


def plate_polar_inertia(density, thickness, hub, rim):
    """J_x = rho h pi (b^4 - a^4) / 2 about the spin axis, kg m^2; J_y = J_x / 2 (thin plate)."""
    return density * thickness * math.pi * (rim**4 - hub**4) / 2.0


def _optional_material(obj: Any) -> None:
    if obj.material is not None and not isinstance(obj.material, Material):
        raise RotorValidationError("material", obj.material, "must be a Material or None")


@dataclass(frozen=True)
class Material:
    """Isotropic linear-elastic material."""

    density: float  #: kg/m^3, > 0
    youngs_modulus: float  #: Pa, > 0
    poisson_ratio: float  #: dimensionless, in (-1, 0.5)

    def __post_init__(self) -> None:
        positive_field(self, "density")
        positive_field(self, "youngs_modulus")
        nu = number_field(self, "poisson_ratio")
        if not -1.0 < nu < 0.5:
            raise RotorValidationError("poisson_ratio", nu, "must lie in the open interval (-1, 0.5)")

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)), Pa."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


@dataclass(frozen=True)
class Section:
    """Shaft segment of constant annular cross-section on [start, end]."""

    start: float  #: m, axial coordinate from the left shaft end
    end: float  #: m, > start
    outer_radius: float  #: m, > 0
    inner_radius: float = 0.0  #: m, bore radius, 0 <= inner < outer
    shear_coefficient: float | None = None  #: Timoshenko k in (0, 1.5]; None -> Cowper's formula
    material: Material | None = None  #: None -> the rotor's material

    def __post_init__(self) -> None:
        start = number_field(self, "start")
        end = number_field(self, "end")
        if end <= start:
            raise RotorValidationError("end", end, f"must be greater than start ({start!r})")
        outer = positive_field(self, "outer_radius")
        inner = non_negative_field(self, "inner_radius")
        if inner >= outer:
            raise RotorValidationError("inner_radius", inner, f"must be smaller than outer_radius ({outer!r})")
        if self.shear_coefficient is not None:
            k = number_field(self, "shear_coefficient")
            if not 0.0 < k <= 1.5:
                raise RotorValidationError("shear_coefficient", k, "must lie in (0, 1.5]")
        _optional_material(self)

    @property
    def length(self) -> float:
        """m."""
        return self.end - self.start

    @property
    def area(self) -> float:
        """A = pi (ro^2 - ri^2), m^2."""
        return annulus_area(self.outer_radius, self.inner_radius)

    @property
    def second_moment(self) -> float:
        """I = pi (ro^4 - ri^4) / 4, m^4."""
        return annulus_second_moment(self.outer_radius, self.inner_radius)

    def cowper_shear_coefficient(self, poisson_ratio: float) -> float:
        """Cowper's (1966) Timoshenko shear coefficient of a hollow circle."""
        nu = poisson_ratio
        m2 = (self.inner_radius / self.outer_radius) ** 2
        q = (1.0 + m2) ** 2
        return 6.0 * (1.0 + nu) * q / ((7.0 + 6.0 * nu) * q + (20.0 + 12.0 * nu) * m2)


@dataclass(frozen=True)
class Disk:
    """Elastic annular plate clamped to the shaft at its hub (radius a) and free at its rim (radius b)."""

    position: float  #: m, axial coordinate of the mid-plane, within [0, shaft length]
    hub_radius: float  #: m, a > 0
    rim_radius: float  #: m, b > a
    thickness: float  #: m, h > 0
    material: Material | None = None  #: None -> the rotor's material
    #: True: the disk's inertia alone, no plate modes of its own (a coupling hub, a stiff impeller)
    rigid: bool = dataclasses.field(default=False, metadata={OMIT_DEFAULT: True})

    def __post_init__(self) -> None:
        number_field(self, "position")
        hub = positive_field(self, "hub_radius")
        rim = positive_field(self, "rim_radius")
        if rim <= hub:
            raise RotorValidationError("rim_radius", rim, f"must be larger than hub_radius ({hub!r})")
        positive_field(self, "thickness")
        _optional_material(self)
        if not isinstance(self.rigid, bool):
            raise RotorValidationError("rigid", self.rigid, "must be true or false")

    def mass(self, material: Material) -> float:
        """m = rho h pi (b^2 - a^2), kg."""
        return plate_mass(material.density, self.thickness, self.hub_radius, self.rim_radius)

    def polar_inertia(self, material: Material) -> float:
        """J_x = rho h pi (b^4 - a^4) / 2 about the spin axis, kg m^2."""
        return plate_polar_inertia(material.density, self.thickness, self.hub_radius, self.rim_radius)

    def diametral_inertia(self, material: Material) -> float:
        """J_y = J_x / 2 about a diameter (thin-plate kinematics, as in the paper), kg m^2."""
        return self.polar_inertia(material) / 2.0


@dataclass(frozen=True)
class PointMass:
    """A rigid part lumped at a point of the shaft (a coupling, an impeller, a thrust collar): its
    mass and its moments of inertia about the spin axis (polar) and about a diameter (transverse)."""

    position: float  #: m, axial coordinate, within [0, shaft length]
    mass: float  #: kg, > 0
    polar_inertia: float = 0.0  #: I_p about the spin axis, kg m^2, >= 0
    transverse_inertia: float = 0.0  #: I_t about a diameter through it, kg m^2, >= 0

    def __post_init__(self) -> None:
        number_field(self, "position")
        positive_field(self, "mass")
        non_negative_field(self, "polar_inertia")
        non_negative_field(self, "transverse_inertia")


@functools.lru_cache(maxsize=4096)
def _speed_table(bearing: Bearing) -> SpeedTable:
    """A bearing's interpolants, made once (a sweep asks at every chunk of speeds)."""
    if bearing.tabulated:
        return SpeedTable(bearing)
    # constants: a two-point table; any k_yy ... given are isotropic here (equal to k ...)
    return SpeedTable(
        dataclasses.replace(
            bearing, rpm=(0.0, 1.0), outside="hold", k_yy=None, k_yx=None, c_yy=None, c_yx=None, pedestal=None
        )
    )


@dataclass(frozen=True)
class Pedestal:
    """What a bearing sits on: a mass on a spring and a damper to the ground, per direction (x; y
    where k_yy, c_yy are given, else the same).  The bearing then acts between the shaft and the
    pedestal, which has coordinates of its own (a massless pedestal is condensed: the series of
    the two springs; massless and damped is not modelled)."""

    k: float  #: N/m, > 0, to the ground (x; both directions unless k_yy)
    mass: float = 0.0  #: kg, >= 0
    c: float = 0.0  #: N s/m, >= 0 (x; both unless c_yy)
    k_yy: float | None = None  #: N/m, > 0
    c_yy: float | None = None  #: N s/m, >= 0

    def __post_init__(self) -> None:
        positive_field(self, "k")
        non_negative_field(self, "mass")
        non_negative_field(self, "c")
        if self.k_yy is not None:
            positive_field(self, "k_yy")
        if self.c_yy is not None:
            non_negative_field(self, "c_yy")
        for name in ("k", "k_yy"):
            value = getattr(self, name)
            if value is not None and value > MAX_BEARING_STIFFNESS:
                raise RotorValidationError(name, value, f"must be at most {MAX_BEARING_STIFFNESS:g} N/m")
        if self.mass == 0 and (self.c or self.c_yy):
            raise RotorValidationError(
                "mass", self.mass, "a massless pedestal with damping is a first-order element: give its mass (kg)"
            )

    @property
    def stiffness_xy(self) -> tuple[float, float]:
        """(k_xx, k_yy), N/m."""
        return (self.k, self.k if self.k_yy is None else self.k_yy)

    @property
    def damping_xy(self) -> tuple[float, float]:
        """(c_xx, c_yy), N s/m."""
        return (self.c, self.c if self.c_yy is None else self.c_yy)


@dataclass(frozen=True)
class Bearing:
    """A bearing: direct and cross-coupled stiffness and damping, constant or tabulated against
    speed (give `rpm` and any coefficient as a list of one value per speed; interpolated by PCHIP,
    torchrotor/model/speed_tables.py), isotropic or not; or a plain journal bearing from its
    geometry (`journal`, at the speeds `rpm`: its eight coefficients follow from the rotor's
    static equilibrium at each, analyses/journals.py)."""

    position: float  #: m, within [0, shaft length]
    k: float | tuple[float, ...] | None = None  #: N/m, direct stiffness >= 0 (None only for a journal)
    k_cross: float | tuple[float, ...] = 0.0  #: N/m, cross-coupled stiffness (any sign)
    c: float | tuple[float, ...] = 0.0  #: N s/m, direct damping >= 0
    c_cross: float | tuple[float, ...] = 0.0  #: N s/m, cross-coupled damping (any sign)
    rpm: tuple[float, ...] | None = None  #: rev/min, the speeds of the tables (increasing); None: constants
    #: speeds beyond the table: "refuse" (an error; None means this too) or "hold" (the end values)
    outside: str | None = None
    #: anisotropic supports (None: isotropic, k_yy = k, k_yx = -k_cross, c_yy = c, c_yx = -c_cross);
    #: k and k_cross are then k_xx and k_xy, c and c_cross c_xx and c_xy.  Constants, or tables against rpm.
    k_yy: float | tuple[float, ...] | None = None  #: N/m, >= 0
    k_yx: float | tuple[float, ...] | None = None  #: N/m
    c_yy: float | tuple[float, ...] | None = None  #: N s/m, >= 0
    c_yx: float | tuple[float, ...] | None = None  #: N s/m
    #: what the bearing sits on (None: the ground)
    pedestal: Pedestal | None = None
    #: a plain journal bearing from its geometry, instead of k ... c_yx (needs rpm)
    journal: Journal | None = None

    def __post_init__(self) -> None:
        number_field(self, "position")
        if self.journal is not None:
            self._check_journal()
            return
        if self.k is None:
            raise RotorValidationError(
                "k",
                NO_VALUE,
                "missing: give the bearing's stiffness k (N/m), or its geometry as a [bearings.journal] table",
            )
        if self.pedestal is not None and not isinstance(self.pedestal, Pedestal):
            raise RotorValidationError("pedestal", self.pedestal, "must be a Pedestal")
        outside_field(self)
        if self.rpm is None:
            for name in (*COEFFICIENTS, *ANISOTROPIC):
                if is_table(getattr(self, name)):
                    raise RotorValidationError(
                        name, getattr(self, name), "a table of values needs its speeds: give rpm = [...] (rev/min)"
                    )
        else:
            n = len(speed_field(self))
            for name in (*COEFFICIENTS, *ANISOTROPIC):
                table_field(self, name, n, non_negative=name in NON_NEGATIVE, limit=_limit(name))
        given = [name for name in ANISOTROPIC if getattr(self, name) is not None]
        for name in (*COEFFICIENTS, *given):
            if is_table(getattr(self, name)):
                continue
            (non_negative_field if name in NON_NEGATIVE else number_field)(self, name)
            # Far beyond any bearing.  Past them float64 cannot tell the damped modes' growth rates
            # from round-off: the paper rotor (both bases, 0-3600 rpm) was reported unstable with
            # k = 1e16 N/m or c = 1e13 N s/m, and was right up to 1e15 and 1e12.
            if abs(getattr(self, name)) > _limit(name):
                raise RotorValidationError(
                    name,
                    getattr(self, name),
                    f"must be at most {_limit(name):g} N/m in magnitude (a rigid support is about 1e12 N/m)"
                    if name.startswith("k")
                    else f"must be at most {_limit(name):g} N s/m in magnitude",
                )
        if self.condensed_pedestal and (self.tabulated or any(map(any, self.damping_matrix_own))):
            raise RotorValidationError(
                "pedestal.mass",
                0.0,
                "a massless pedestal is condensed into the series of the two springs, which needs a constant,"
                " undamped bearing: give the pedestal its mass (kg)",
            )

    def _check_journal(self) -> None:
        """A journal bearing gives its geometry, the speeds to tabulate at, and no coefficients."""
        if not isinstance(self.journal, Journal):
            raise RotorValidationError("journal", self.journal, "must be a Journal")
        if self.pedestal is not None and not isinstance(self.pedestal, Pedestal):
            raise RotorValidationError("pedestal", self.pedestal, "must be a Pedestal")
        given = {name: getattr(self, name) for name in ("k", *COEFFICIENTS[1:], *ANISOTROPIC)}
        for name, value in given.items():
            if value is not None and not (name in COEFFICIENTS[1:] and value == 0.0):
                raise RotorValidationError(
                    name, value, "a journal bearing's coefficients come from its geometry: leave k ... c_yx out"
                )
        if self.rpm is None:
            raise RotorValidationError(
                "rpm",
                NO_VALUE,
                "a journal bearing needs the speeds (rev/min) at which to find its coefficients: rpm = [...]",
            )
        speeds = speed_field(self)
        if speeds[0] <= 0:
            raise RotorValidationError(
                "rpm", speeds[0], "a journal bearing carries its load only while it turns: its speeds must be > 0"
            )
        outside_field(self)
        if self.condensed_pedestal:
            raise RotorValidationError(
                "pedestal.mass",
                0.0,
                "a journal bearing is damped, so it cannot sit on a massless pedestal: give the pedestal its mass (kg)",
            )

    @property
    def condensed_pedestal(self) -> bool:
        """True where the bearing sits on a massless pedestal: the two in series, no coordinates of its own."""
        return self.pedestal is not None and self.pedestal.mass == 0

    @property
    def has_pedestal_coordinates(self) -> bool:
        """True where the bearing sits on a pedestal with a mass: a coordinate of its own in eq. (17)."""
        return self.pedestal is not None and self.pedestal.mass > 0

    @property
    def stiffness_matrix_own(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """[[k_xx, k_xy], [k_yx, k_yy]] of the bearing itself, N/m (constant coefficients)."""
        k, kx = float(self.k), float(self.k_cross)  # type: ignore[arg-type]
        return ((k, kx), (-kx if self.k_yx is None else self.k_yx, k if self.k_yy is None else self.k_yy))  # type: ignore[return-value]

    @property
    def damping_matrix_own(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """[[c_xx, c_xy], [c_yx, c_yy]] of the bearing itself, N s/m (constant coefficients)."""
        c, cx = float(self.c), float(self.c_cross)  # type: ignore[arg-type]
        return ((c, cx), (-cx if self.c_yx is None else self.c_yx, c if self.c_yy is None else self.c_yy))  # type: ignore[return-value]

    @property
    def stiffness_matrix(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """[[k_xx, k_xy], [k_yx, k_yy]] as the shaft sees it, N/m: the bearing's own, or on a massless
        pedestal the series of the two, (K_b^-1 + K_p^-1)^-1."""
        own = self.stiffness_matrix_own
        if not self.condensed_pedestal:
            return own
        assert self.pedestal is not None
        kp = np.diag(self.pedestal.stiffness_xy)
        series = kp @ np.linalg.solve(np.array(own) + kp, np.array(own))  # = (K_b^-1 + K_p^-1)^-1
        return ((float(series[0, 0]), float(series[0, 1])), (float(series[1, 0]), float(series[1, 1])))

    @property
    def damping_matrix(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """[[c_xx, c_xy], [c_yx, c_yy]] as the shaft sees it, N s/m (a condensed pedestal's bearing is undamped)."""
        return self.damping_matrix_own

    @property
    def anisotropic(self) -> bool:
        """True where the supports differ between directions: k_xx != k_yy or k_xy != -k_yx (or c),
        the bearing's (with a massless pedestal, the series') or its pedestal's (k_yy, c_yy)."""
        if self.has_pedestal_coordinates:
            assert self.pedestal is not None
            kp, cp = self.pedestal.stiffness_xy, self.pedestal.damping_xy
            if kp[0] != kp[1] or cp[0] != cp[1]:
                return True
        return self._bearing_anisotropic()

    def _bearing_anisotropic(self) -> bool:
        """The bearing's coefficients (with a massless pedestal, the series') differ between directions."""
        if self.tabulated:
            return self.table().anisotropic
        return any(_split(A)[1] != (0.0, 0.0) for A in (self.stiffness_matrix, self.damping_matrix))

    @property
    def anisotropy(self) -> tuple[float, float, float, float]:
        """(dk, dk_x, dc, dc_x): the anisotropic parts b = dk + j dk_x of stiffness and damping that
        act on conj(U) (solve/stationary.py); zero for isotropic supports."""
        if self.tabulated:  # each table's mean (the solve adds the difference at each speed)
            return self.table().reference_anisotropy  # type: ignore[return-value]
        (_, bk), (_, bc) = _split(self.stiffness_matrix), _split(self.damping_matrix)
        return (*bk, *bc)

    @property
    def tabulated(self) -> bool:
        """True where the coefficients are given against speed (`rpm`)."""
        return self.rpm is not None

    def table(self) -> SpeedTable:
        """The coefficients as functions of speed (constants where not tabulated)."""
        return _speed_table(self)

    @property
    def reference(self) -> tuple[float, float, float, float]:
        """k, k_cross, c, c_cross as the speed-independent matrices carry them: the constants, or
        each table's mean (the solve adds each table's difference from it at every speed); for
        anisotropic supports their isotropic part a = k - j k_cross (solve/stationary.py)."""
        if self.tabulated:
            return self.table().reference  # type: ignore[return-value]
        (ak, _), (ac, _) = _split(self.stiffness_matrix), _split(self.damping_matrix)
        return (ak[0], ak[1], ac[0], ac[1])


#: the direct coefficients, which must not be negative
NON_NEGATIVE = ("k", "c", "k_yy", "c_yy")


def _limit(name: str) -> float:
    """The largest magnitude a bearing coefficient may have: MAX_BEARING_STIFFNESS or _DAMPING."""
    return MAX_BEARING_STIFFNESS if name.startswith("k") else MAX_BEARING_DAMPING


def _split(A) -> tuple[tuple[float, float], tuple[float, float]]:
    """speed_tables.split_support of a 2x2 support matrix A = ((xx, xy), (yx, yy))."""
    (xx, xy), (yx, yy) = A
    return split_support(xx, xy, yx, yy)
