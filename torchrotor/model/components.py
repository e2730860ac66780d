"""The parts of a rotor (material, shaft section, disk, bearing), each validating itself, with
the formulas of its rigid-body properties written once: the functions below take floats or
batched tensors alike (RotorBatch calls them on (B, n) tensors).

All quantities are SI: m, kg/m^3, Pa, N/m, N s/m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..validation import RotorValidationError, non_negative_field, number_field, positive_field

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

    def __post_init__(self) -> None:
        number_field(self, "position")
        hub = positive_field(self, "hub_radius")
        rim = positive_field(self, "rim_radius")
        if rim <= hub:
            raise RotorValidationError("rim_radius", rim, f"must be larger than hub_radius ({hub!r})")
        positive_field(self, "thickness")
        _optional_material(self)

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
class Bearing:
    """Isotropic journal bearing: direct and cross-coupled stiffness and damping."""

    position: float  #: m, within [0, shaft length]
    k: float  #: N/m, direct stiffness >= 0
    k_cross: float = 0.0  #: N/m, cross-coupled stiffness (any sign)
    c: float = 0.0  #: N s/m, direct damping >= 0
    c_cross: float = 0.0  #: N s/m, cross-coupled damping (any sign)

    def __post_init__(self) -> None:
        number_field(self, "position")
        non_negative_field(self, "k")
        number_field(self, "k_cross")
        non_negative_field(self, "c")
        number_field(self, "c_cross")
        # Far beyond any bearing.  Past them float64 cannot tell the damped modes' growth rates
        # from round-off: the paper rotor (both bases, 0-3600 rpm) was reported unstable with
        # k = 1e16 N/m or c = 1e13 N s/m, and was right up to 1e15 and 1e12.
        for name, limit in (
            ("k", MAX_BEARING_STIFFNESS),
            ("k_cross", MAX_BEARING_STIFFNESS),
            ("c", MAX_BEARING_DAMPING),
            ("c_cross", MAX_BEARING_DAMPING),
        ):
            if abs(getattr(self, name)) > limit:
                raise RotorValidationError(
                    name,
                    getattr(self, name),
                    f"must be at most {limit:g} N/m in magnitude (a rigid support is about 1e12 N/m)"
                    if name.startswith("k")
                    else f"must be at most {limit:g} N s/m in magnitude",
                )
