"""Validated, immutable description of a rotor (shaft sections, disks, bearings), with TOML in and out.

All quantities are SI: m, kg/m^3, Pa, N/m, N s/m. Every object validates itself on construction and
raises `RotorValidationError` naming the offending field, its value and the rule it breaks.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import os
import re
import tomllib
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, fields
from typing import Any, NamedTuple

import tomli_w

from ._inputs import FLOAT32_ROUNDING, is_integer, is_number, snap, to_float, to_int
from .plausibility import warn_units

__all__ = ["Basis", "Bearing", "Disk", "Layout", "Material", "Rotor", "RotorValidationError", "Section"]

# Relative tolerance (times the shaft length) for matching axial coordinates.
AXIAL_TOLERANCE = 1e-9
# Relative tolerance for comparing a disk's hub with the shaft radius under it.
RADIUS_TOLERANCE = 1e-9
FAMILIES = ("paper", "local")


class _NoValue:
    def __repr__(self) -> str:
        return "<no value>"


NO_VALUE: Any = _NoValue()


class RotorValidationError(ValueError):
    """Invalid rotor input.

    `field` is a path such as 'sections[1].inner_radius', `value` the offending value (`NO_VALUE` when the
    problem is the key itself, e.g. a missing or unknown key), `rule` what was violated and `source` the
    file it came from, if any.
    """

    def __init__(self, field: str, value: Any, rule: str, *, source: str | None = None):
        self.field = field
        self.value = value
        self.rule = rule
        self.source = source
        where = field if value is NO_VALUE else f"{field} = {_short_repr(value)}"
        message = f"{where}: {rule}" if where else rule
        super().__init__(f"{source}: {message}" if source else message)

    def __reduce__(self):
        return _rebuild_error, (self.field, self.value, self.rule, self.source)

    def within(self, prefix: str) -> RotorValidationError:
        """The same error with its field path placed under `prefix` (e.g. 'sections[1]')."""
        return RotorValidationError(_join(prefix, self.field), self.value, self.rule, source=self.source)

    def in_file(self, source: str | os.PathLike) -> RotorValidationError:
        """The same error, attributed to the file `source`."""
        return RotorValidationError(self.field, self.value, self.rule, source=os.fspath(source))


def _short_repr(value: Any, limit: int = 100) -> str:
    """repr(value), cut in the middle if longer than `limit` (a 400-digit integer, a long string)."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[: limit // 2]}...{text[-limit // 4 :]} ({len(text)} characters)"


def _rebuild_error(field, value, rule, source):
    return RotorValidationError(field, value, rule, source=source)


def _join(prefix: str, field: str) -> str:
    if not prefix:
        return field
    if not field:
        return prefix
    return prefix + field if field.startswith("[") else f"{prefix}.{field}"


@contextmanager
def _within(prefix: str) -> Iterator[None]:
    try:
        yield
    except RotorValidationError as err:
        raise err.within(prefix) from None


# --- field checks used by __post_init__; they coerce in place so ints from TOML become floats --------


def _number(obj: Any, name: str) -> float:
    value = getattr(obj, name)
    if not is_number(value):  # Python, numpy and 0-d torch reals of any dtype; not bools
        raise RotorValidationError(name, value, "must be a number")
    try:
        number = to_float(value)
    except OverflowError:  # an int beyond float64 (TOML and Python ints are unbounded here)
        raise RotorValidationError(name, value, "must be finite (too large for a float64)") from None
    if not math.isfinite(number):
        raise RotorValidationError(name, value, "must be finite")
    object.__setattr__(obj, name, number)
    return number


def _positive(obj: Any, name: str) -> float:
    value = _number(obj, name)
    if value <= 0:
        raise RotorValidationError(name, value, "must be positive")
    return value


def _non_negative(obj: Any, name: str) -> float:
    value = _number(obj, name)
    if value < 0:
        raise RotorValidationError(name, value, "must not be negative")
    return value


def _integer(obj: Any, name: str, minimum: int, maximum: int | None = None) -> int:
    value = getattr(obj, name)
    if not is_integer(value):  # Python, numpy and 0-d torch integers; not bools
        raise RotorValidationError(name, value, "must be an integer")
    value = to_int(value)
    if value < minimum:
        raise RotorValidationError(name, value, f"must be at least {minimum}")
    if maximum is not None and value > maximum:
        raise RotorValidationError(
            name, value, f"must be at most {maximum} (a larger basis would not fit in memory or in float64)"
        )
    object.__setattr__(obj, name, value)
    return value


def _optional_material(obj: Any) -> None:
    if obj.material is not None and not isinstance(obj.material, Material):
        raise RotorValidationError("material", obj.material, "must be a Material or None")


# --- components -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Material:
    """Isotropic linear-elastic material."""

    density: float  #: kg/m^3, > 0
    youngs_modulus: float  #: Pa, > 0
    poisson_ratio: float  #: dimensionless, in (-1, 0.5)

    def __post_init__(self) -> None:
        _positive(self, "density")
        _positive(self, "youngs_modulus")
        nu = _number(self, "poisson_ratio")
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
        start = _number(self, "start")
        end = _number(self, "end")
        if end <= start:
            raise RotorValidationError("end", end, f"must be greater than start ({start!r})")
        outer = _positive(self, "outer_radius")
        inner = _non_negative(self, "inner_radius")
        if inner >= outer:
            raise RotorValidationError("inner_radius", inner, f"must be smaller than outer_radius ({outer!r})")
        if self.shear_coefficient is not None:
            k = _number(self, "shear_coefficient")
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
        return math.pi * (self.outer_radius**2 - self.inner_radius**2)

    @property
    def second_moment(self) -> float:
        """I = pi (ro^4 - ri^4) / 4, m^4."""
        return math.pi * (self.outer_radius**4 - self.inner_radius**4) / 4.0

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
        _number(self, "position")
        hub = _positive(self, "hub_radius")
        rim = _positive(self, "rim_radius")
        if rim <= hub:
            raise RotorValidationError("rim_radius", rim, f"must be larger than hub_radius ({hub!r})")
        _positive(self, "thickness")
        _optional_material(self)

    def mass(self, material: Material) -> float:
        """m = rho h pi (b^2 - a^2), kg."""
        return material.density * self.thickness * math.pi * (self.rim_radius**2 - self.hub_radius**2)

    def polar_inertia(self, material: Material) -> float:
        """J_x = rho h pi (b^4 - a^4) / 2 about the spin axis, kg m^2."""
        return material.density * self.thickness * math.pi * (self.rim_radius**4 - self.hub_radius**4) / 2.0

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
        _number(self, "position")
        _non_negative(self, "k")
        _number(self, "k_cross")
        _non_negative(self, "c")
        _number(self, "c_cross")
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


MAX_BEARING_STIFFNESS = 1e14  # N/m; journal bearings are 1e7..1e10, a rigid support 1e12
MAX_BEARING_DAMPING = 1e12  # N s/m; journal bearings are 1e4..1e7


MAX_SHAFT_FUNCTIONS = 400
MAX_DISK_FUNCTIONS = 40
MAX_ELEMENTS_PER_SPAN = 64


@dataclass(frozen=True)
class Basis:
    """The shaft and disk admissible functions, and how converged they must be.

    family = "local" (default): piecewise polynomials on a mesh with knots at every section
    change, disk and bearing (docs/local-basis.md).  With `elements_per_span` and `disk` unset
    (None) both are chosen for the rotor so that its `modes` lowest modes (or every mode up to
    `max_frequency_hz`) are within `tolerance` (relative) of the continuum model; each mode's
    error estimate is `Modes.error_estimate()`.  family = "paper": the paper's free-free beam
    functions and cosines (section 4.1), NS1 = `bending`, NS2 = `shear`, ND = `disk` (2 if unset),
    for reproducing its tables; it converges only like 1/NS1 on a stepped shaft.
    """

    bending: int = 26  #: NS1 >= 1, shaft bending functions (paper family)
    shear: int = 10  #: NS2 >= 0, shaft shearing functions (paper family)
    disk: int | None = None  #: ND >= 0 transverse functions per disk (0 = rigid disks); None: chosen
    family: str = "local"  #: "local" (piecewise polynomials, converged) or "paper" (free-free beam + cosines)
    #: local family: elements between knots, one number for every span or one per span; None: chosen
    elements_per_span: int | tuple[int, ...] | None = None
    tolerance: float = 1e-4  #: relative error the chosen local basis aims at, in (0, 1)
    modes: int = 20  #: how many of the lowest modes the chosen basis converges
    max_frequency_hz: float | None = None  #: converge every mode up to this frequency instead

    def __post_init__(self) -> None:
        # upper bounds: far past convergence, well inside memory and the plate-mode root scan
        _integer(self, "bending", 1, MAX_SHAFT_FUNCTIONS)
        _integer(self, "shear", 0, MAX_SHAFT_FUNCTIONS)
        if self.disk is not None:
            _integer(self, "disk", 0, MAX_DISK_FUNCTIONS)
        if not isinstance(self.family, str) or self.family not in FAMILIES:
            raise RotorValidationError("family", self.family, f"must be one of: {', '.join(FAMILIES)}")
        counts = self.elements_per_span
        if getattr(counts, "ndim", None) == 1:  # a numpy array or torch tensor
            counts = list(counts)
        if isinstance(counts, (list, tuple)):
            if not counts:
                raise RotorValidationError("elements_per_span", counts, "must name at least one span")
            for i, n in enumerate(counts):
                if not is_integer(n) or not 1 <= to_int(n) <= MAX_ELEMENTS_PER_SPAN:
                    raise RotorValidationError(
                        f"elements_per_span[{i}]", n, f"must be an integer from 1 to {MAX_ELEMENTS_PER_SPAN}"
                    )
            object.__setattr__(self, "elements_per_span", tuple(to_int(n) for n in counts))
        elif counts is not None:
            _integer(self, "elements_per_span", 1, MAX_ELEMENTS_PER_SPAN)
        tol = _number(self, "tolerance")
        if not 0 < tol < 1:
            raise RotorValidationError("tolerance", tol, "must lie in (0, 1) (a relative error, e.g. 1e-4)")
        if tol < MIN_TOLERANCE:
            raise RotorValidationError("tolerance", tol, f"must be at least {MIN_TOLERANCE:g} (float64 round-off)")
        _integer(self, "modes", 1, MAX_CONVERGED_MODES)
        if self.max_frequency_hz is not None:
            _positive(self, "max_frequency_hz")

    @property
    def n_disk_modes(self) -> int:
        """ND: `disk`, or the count chosen for the tolerance (2, the paper's, for the paper family)."""
        if self.disk is not None:
            return self.disk
        if self.family == "paper":
            return 2
        # the clamped-free modes converge like ND^-4 against the coupling moment: 5 for 1e-4
        return min(MAX_DISK_FUNCTIONS, math.ceil(2 + 3 * (1e-4 / self.tolerance) ** 0.25))

    @property
    def chosen(self) -> bool:
        """True if the mesh is chosen for the tolerance (local family, elements_per_span unset)."""
        return self.family == "local" and self.elements_per_span is None


#: The paper's basis (section 4.1, Tables 1-3): what `torchrotor tables` and the paper tests use.
PAPER_BASIS = {"family": "paper", "bending": 26, "shear": 10, "disk": 2}
MIN_TOLERANCE = 1e-10
MAX_CONVERGED_MODES = 400


class Layout(NamedTuple):
    """What two rotors must share to be solved in one batch."""

    n_sections: int
    n_disks: int
    n_bearings: int
    basis: Basis
    paper_shear_scaling: bool
    section_has_material: tuple[bool, ...]
    disk_has_material: tuple[bool, ...]
    section_has_shear_coefficient: tuple[bool, ...]


# --- the rotor --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Rotor:
    """A shaft of contiguous sections starting at x = 0, with disks and bearings placed on it.

    Disks and bearings keep the order they were given in.
    """

    material: Material  #: default material of sections and disks
    sections: tuple[Section, ...]  #: contiguous, in axial order, the first starting at 0
    disks: tuple[Disk, ...] = ()
    bearings: tuple[Bearing, ...] = ()
    basis: Basis = Basis()
    #: multiply kGA by S^2 (S = shaft length), as the paper's Table 2 appears to do; off by default
    paper_shear_scaling: bool = False
    name: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.material, Material):
            raise RotorValidationError("material", self.material, "must be a Material")
        for name, cls in (("sections", Section), ("disks", Disk), ("bearings", Bearing)):
            items = getattr(self, name)
            if isinstance(items, (str, bytes, Mapping)) or not hasattr(items, "__iter__"):
                raise RotorValidationError(name, items, f"must be a sequence of {cls.__name__}")
            items = tuple(items)
            for i, item in enumerate(items):
                if not isinstance(item, cls):
                    raise RotorValidationError(f"{name}[{i}]", item, f"must be a {cls.__name__}")
            object.__setattr__(self, name, items)
        if not isinstance(self.basis, Basis):
            raise RotorValidationError("basis", self.basis, "must be a Basis")
        if not isinstance(self.paper_shear_scaling, bool):
            raise RotorValidationError("paper_shear_scaling", self.paper_shear_scaling, "must be true or false")
        for name in ("name", "description"):
            text = getattr(self, name)
            if not isinstance(text, str):
                raise RotorValidationError(name, text, "must be a string")
            try:
                text.encode("utf-8")
            except UnicodeEncodeError as err:
                raise RotorValidationError(
                    name, text, f"must be valid Unicode text (a rotor file is UTF-8: {err.reason})"
                ) from None
        self._check_sections()
        self._check_disks()
        self._place_on_shaft("bearings")
        self._check_representable()

    def _check_sections(self) -> None:
        sections = self.sections
        if not sections:
            raise RotorValidationError("sections", NO_VALUE, "shaft has no sections")
        if sections[0].start != 0.0:
            raise RotorValidationError(
                "sections[0].start", sections[0].start, "must be 0.0 (the shaft starts at x = 0)"
            )
        for i in range(1, len(sections)):
            if sections[i].start < sections[i - 1].start:
                raise RotorValidationError(
                    f"sections[{i}].start",
                    sections[i].start,
                    f"sections must be listed in axial order (sections[{i - 1}] starts at {sections[i - 1].start!r})",
                )
        tol = self._tolerance
        touching = list(sections)
        for i in range(1, len(sections)):
            previous_end, start = sections[i - 1].end, sections[i].start
            # a boundary given once in float32 and once in float64 differs by float32's rounding
            if (
                abs(start - previous_end) > max(tol, FLOAT32_ROUNDING * abs(previous_end))
                or sections[i].end <= previous_end
            ):
                problem = "overlaps" if start < previous_end else "leaves a gap after"
                raise RotorValidationError(
                    f"sections[{i}].start",
                    start,
                    f"{problem} sections[{i - 1}], which ends at {previous_end!r}; sections must touch",
                )
            if start != previous_end:  # made to touch
                touching[i] = dataclasses.replace(sections[i], start=previous_end)
        sections = tuple(touching)
        object.__setattr__(self, "sections", sections)
        for i, section in enumerate(sections):
            # positions are matched to sections within tol: a shorter section could not be told from a boundary
            if section.length <= tol:
                raise RotorValidationError(
                    f"sections[{i}].end",
                    section.end,
                    f"makes sections[{i}] {section.length!r} m long, not longer than the axial tolerance {tol!r} m "
                    f"({AXIAL_TOLERANCE:g} x the shaft length {self.length!r})",
                )

    def _check_disks(self) -> None:
        self._place_on_shaft("disks")
        for j, later in enumerate(self.disks):
            for i, earlier in enumerate(self.disks[:j]):
                if abs(later.position - earlier.position) < (later.thickness + earlier.thickness) / 2:
                    raise RotorValidationError(
                        f"disks[{j}].position",
                        later.position,
                        f"overlaps disks[{i}] (at {earlier.position!r}, thickness {earlier.thickness!r})",
                    )
        disks = list(self.disks)
        for i, disk in enumerate(self.disks):
            shaft = self.outer_radius_at(disk.position)
            # a float32 hub (or shaft radius) may be rounded below the other by float32's rounding
            if disk.hub_radius < shaft * (1.0 - max(RADIUS_TOLERANCE, FLOAT32_ROUNDING)):
                raise RotorValidationError(
                    f"disks[{i}].hub_radius",
                    disk.hub_radius,
                    f"must not be smaller than the shaft's outer radius at the disk ({shaft!r})",
                )
            if disk.hub_radius < shaft:  # by round-off: onto the shaft
                with _within(f"disks[{i}]"):
                    disks[i] = dataclasses.replace(disk, hub_radius=shaft)
        object.__setattr__(self, "disks", tuple(disks))

    def _check_representable(self) -> None:
        """Every derived property the model uses must be a finite, positive float64.

        Inputs can each be finite and positive while a product of their powers overflows to inf
        (outer_radius = 1e100: r^4) or underflows to 0 (thickness = 1e-120: h^3); the solver would
        then return NaN.  Refuse those here, naming the input the property grows with.
        """

        def check(field: str, value, what: str) -> None:
            try:
                value = float(value())
            except OverflowError:  # float ** int raises where float * float gives inf
                value = math.inf
            if not (math.isfinite(value) and value > 0.0):
                raise RotorValidationError(
                    field, _read_path(self, field), f"out of range: {what} = {value!r} is not a finite positive float64"
                )

        for i, s in enumerate(self.sections):
            where = f"sections[{i}]"
            mat = f"{where}.material" if s.material is not None else "material"
            m = self.section_material(i)
            check(f"{where}.outer_radius", lambda: s.area, f"the area pi (ro^2 - ri^2) of {where}")
            check(f"{where}.outer_radius", lambda: s.second_moment, f"the second moment pi (ro^4 - ri^4)/4 of {where}")
            check(f"{where}.end", lambda: s.area * s.length, f"the volume A l of {where}")
            check(f"{mat}.density", lambda: m.density * s.area * s.length, f"the mass rho A l of {where}")
            check(
                f"{mat}.density",
                lambda: m.density * s.second_moment * s.length,
                f"the rotary inertia rho I l of {where}",
            )
            check(
                f"{mat}.youngs_modulus",
                lambda: m.youngs_modulus * s.second_moment,
                f"the bending stiffness E I of {where}",
            )
            check(f"{mat}.youngs_modulus", lambda: m.shear_modulus * s.area, f"the shear stiffness G A of {where}")
        for i, d in enumerate(self.disks):
            where = f"disks[{i}]"
            mat = f"{where}.material" if d.material is not None else "material"
            m = self.disk_material(i)
            check(f"{where}.thickness", lambda: d.thickness**3, f"h^3 of {where}")
            check(
                f"{where}.rim_radius",
                lambda: d.thickness * math.pi * (d.rim_radius**4 - d.hub_radius**4),
                f"h pi (b^4 - a^4) of {where}",
            )
            check(f"{mat}.density", lambda: d.mass(m), f"the mass rho h pi (b^2 - a^2) of {where}")
            check(f"{mat}.density", lambda: d.polar_inertia(m), f"the polar inertia rho h pi (b^4 - a^4)/2 of {where}")
            check(
                f"{mat}.youngs_modulus",
                lambda: m.youngs_modulus * d.thickness**3 / (12.0 * (1.0 - m.poisson_ratio**2)),
                f"the flexural rigidity E h^3 / 12 (1 - nu^2) of {where}",
            )

    def _check_on_shaft(self, field: str, x: float) -> float:
        """x, moved onto [0, length] if it lies just off it by the round-off of the ends (a float32
        length: see torchrotor._inputs.snap); refused further out."""
        on = snap(x, 0.0, self.length)
        if on is None:
            raise RotorValidationError(field, x, f"must lie on the shaft [0, {self.length!r}]")
        return on

    def _place_on_shaft(self, name: str) -> None:
        """Check the positions of the disks or bearings (`name`), moving each onto the shaft."""
        placed = []
        for i, item in enumerate(getattr(self, name)):
            x = self._check_on_shaft(f"{name}[{i}].position", item.position)
            placed.append(item if x == item.position else dataclasses.replace(item, position=x))
        object.__setattr__(self, name, tuple(placed))

    @property
    def _tolerance(self) -> float:
        return AXIAL_TOLERANCE * self.sections[-1].end

    # --- geometry and materials ---

    @property
    def length(self) -> float:
        """Shaft length S (end of the last section), m."""
        return self.sections[-1].end

    def _touching(self, x: float) -> list[int]:
        tol = self._tolerance
        on = snap(to_float(x), 0.0, self.length) if is_number(x) else None  # a float32 x at an end is on it
        hits = [] if on is None else [i for i, s in enumerate(self.sections) if s.start - tol <= on <= s.end + tol]
        if not hits:
            raise ValueError(f"x = {x!r} is not on the shaft [0, {self.length!r}]")
        return hits

    def section_index_at(self, x: float) -> int:
        """Index of the section containing x (m); the left one at an interior section boundary."""
        return self._touching(x)[0]

    def outer_radius_at(self, x: float) -> float:
        """Outer shaft radius at x (m); the larger of the two at a section boundary."""
        return max(self.sections[i].outer_radius for i in self._touching(x))

    def section_material(self, i: int) -> Material:
        """Material of sections[i]: its own, else the rotor's."""
        own = self.sections[i].material
        return self.material if own is None else own

    def disk_material(self, i: int) -> Material:
        """Material of disks[i]: its own, else the rotor's."""
        own = self.disks[i].material
        return self.material if own is None else own

    def shear_coefficients(self) -> tuple[float, ...]:
        """Timoshenko k per section: the given value, else Cowper's with the section's Poisson ratio."""
        return tuple(
            s.shear_coefficient
            if s.shear_coefficient is not None
            else s.cowper_shear_coefficient(self.section_material(i).poisson_ratio)
            for i, s in enumerate(self.sections)
        )

    def disk_mass(self, i: int) -> float:
        """Mass of disks[i], kg."""
        return self.disks[i].mass(self.disk_material(i))

    def disk_polar_inertia(self, i: int) -> float:
        """J_x of disks[i], kg m^2."""
        return self.disks[i].polar_inertia(self.disk_material(i))

    def disk_diametral_inertia(self, i: int) -> float:
        """J_y = J_x / 2 of disks[i], kg m^2."""
        return self.disks[i].diametral_inertia(self.disk_material(i))

    def layout(self) -> Layout:
        """Hashable summary of everything that must match for rotors to be batched together."""
        return Layout(
            n_sections=len(self.sections),
            n_disks=len(self.disks),
            n_bearings=len(self.bearings),
            basis=self.basis,
            paper_shear_scaling=self.paper_shear_scaling,
            section_has_material=tuple(s.material is not None for s in self.sections),
            disk_has_material=tuple(d.material is not None for d in self.disks),
            section_has_shear_coefficient=tuple(s.shear_coefficient is not None for s in self.sections),
        )

    # --- derived rotors ---

    def replace(self, **changes: Any) -> Rotor:
        """A validated copy with the given top-level fields replaced."""
        return dataclasses.replace(self, **changes)

    def with_basis(self, **changes: Any) -> Rotor:
        """A copy with the given basis fields replaced."""
        with _within("basis"):
            basis = dataclasses.replace(self.basis, **changes)
        return self.replace(basis=basis)

    def rigid_disks(self) -> Rotor:
        """A copy whose disks carry no flexible modes (basis.disk = 0)."""
        return self.with_basis(disk=0)

    def get(self, path: str) -> Any:
        """The value at `path`, e.g. 'sections[2].outer_radius'; a tuple for wildcard paths ('bearings[*].k').

        An optional field that is not set (a section's shear_coefficient) reads as None.
        """
        slots = _resolve(self.to_dict(), path)
        values = tuple(_read(container, key) for container, key, _ in slots)
        return values if "[*]" in path else values[0]

    def with_value(self, path: str, value: Any) -> Rotor:
        """A validated copy with the value at `path` replaced (all entries for a wildcard path).

        None unsets an optional field, e.g. a section's shear_coefficient (back to Cowper's formula).
        """
        return self.with_values({path: value})

    def with_values(self, changes: Mapping[str, Any]) -> Rotor:
        """A copy with several paths replaced, validated once after all changes (so tied changes work)."""
        tree = self.to_dict()
        for path, value in changes.items():
            for container, key, _ in _resolve(tree, path):
                if value is None and isinstance(container, dict):
                    container.pop(key, None)
                else:
                    container[key] = value
        return Rotor.from_dict(tree)

    # --- dict and TOML ---

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict in the TOML layout; fields that are None are left out."""
        return _to_dict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Rotor:
        """Build and validate a rotor from the TOML layout; unknown and missing keys are errors."""
        return _from_table(cls, data, "")

    def to_toml_string(self) -> str:
        """The rotor file's text (what from_toml_string reads back to an equal Rotor)."""
        return _dump_toml(self.to_dict())

    def to_toml(self, path: str | os.PathLike) -> None:
        """Write the rotor file (UTF-8 TOML, SI units)."""
        with open(path, "w", encoding="utf-8") as file:
            file.write(self.to_toml_string())

    @classmethod
    def from_toml_string(cls, text: str) -> Rotor:
        """Parse and validate a rotor file's text; errors name the field (RotorValidationError)."""
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as err:
            raise RotorValidationError("", NO_VALUE, f"not valid TOML ({err})") from None
        if "base" in data and "parameters" in data:  # the file one level up: say what it is
            raise RotorValidationError(
                "",
                NO_VALUE,
                "this is a design-space file ([base] and [[parameters]]), not a"
                " rotor file: `torchrotor generate` reads it; its rotor is the file `base` names",
            )
        return cls.from_dict(data)

    @classmethod
    def from_toml(cls, path: str | os.PathLike) -> Rotor:
        """Load a rotor file; errors are prefixed by the file name."""
        with open(path, "rb") as file:
            raw = file.read()
        try:
            rotor = cls.from_toml_string(raw.decode("utf-8-sig"))  # a byte-order mark is tolerated
        except UnicodeDecodeError as err:
            raise RotorValidationError("", NO_VALUE, f"not valid TOML ({err})", source=os.fspath(path)) from None
        except RotorValidationError as err:
            raise err.in_file(path) from None
        warn_units(rotor, os.fspath(path))  # numbers that look like mm, GPa or g/cm^3
        return rotor


# --- dict conversion and paths ----------------------------------------------------------------------

# Keys of each table that hold a sub-table (False) or an array of tables (True).
_CHILDREN: dict[type, dict[str, tuple[type, bool]]] = {
    Rotor: {
        "material": (Material, False),
        "sections": (Section, True),
        "disks": (Disk, True),
        "bearings": (Bearing, True),
        "basis": (Basis, False),
    },
    Section: {"material": (Material, False)},
    Disk: {"material": (Material, False)},
}


def _field_names(cls: type) -> list[str]:
    return [f.name for f in fields(cls)]


def _unknown_key(where: str, cls: type) -> RotorValidationError:
    names = _field_names(cls)
    close = difflib.get_close_matches(str(where).rsplit(".", 1)[-1], names, n=1)
    hint = f"did you mean '{close[0]}'? " if close else ""
    return RotorValidationError(where, NO_VALUE, f"unknown key ({hint}expected one of: {', '.join(names)})")


def _to_dict(obj: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for f in fields(obj):
        value = getattr(obj, f.name)
        if value is None:
            continue  # TOML has no null
        if dataclasses.is_dataclass(value):
            value = _to_dict(value)
        elif isinstance(value, tuple):
            value = [_to_dict(item) if dataclasses.is_dataclass(item) else item for item in value]
        out[f.name] = value
    return out


def _from_table(cls: type, data: Any, path: str) -> Any:
    if not isinstance(data, Mapping):
        raise RotorValidationError(path or "(top level)", data, "must be a table")
    for key in data:
        if key not in _field_names(cls):
            raise _unknown_key(_join(path, key), cls)
    for f in fields(cls):
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        if required and f.name not in data:
            raise RotorValidationError(_join(path, f.name), NO_VALUE, "missing required key")
    kwargs = dict(data)
    for key, (child, is_array) in _CHILDREN.get(cls, {}).items():
        if key not in kwargs:
            continue
        where = _join(path, key)
        if not is_array:
            kwargs[key] = _from_table(child, kwargs[key], where)
        elif isinstance(kwargs[key], (list, tuple)):
            kwargs[key] = tuple(_from_table(child, item, f"{where}[{i}]") for i, item in enumerate(kwargs[key]))
        else:
            raise RotorValidationError(where, kwargs[key], f"must be an array of tables ([[{key}]])")
    with _within(path):
        return cls(**kwargs)


_SEGMENT = re.compile(r"([A-Za-z_]\w*)(?:\[(\d+|\*)\])?")


def _resolve(tree: dict[str, Any], path: str) -> list[tuple[Any, Any, str]]:
    """The slots (container, key or index, concrete path) that `path` names inside a to_dict() tree."""
    if not isinstance(path, str) or not path:
        raise RotorValidationError("path", path, "must be a non-empty string such as 'sections[2].outer_radius'")
    parts = path.split(".")
    nodes: list[tuple[dict[str, Any], type, str]] = [(tree, Rotor, "")]
    for depth, part in enumerate(parts):
        match = _SEGMENT.fullmatch(part)
        if match is None:
            raise RotorValidationError(path, NO_VALUE, "not a valid path (expected e.g. 'sections[2].outer_radius')")
        key, index = match.groups()
        last = depth == len(parts) - 1
        slots: list[tuple[Any, Any, str, type | None]] = []
        for table, cls, prefix in nodes:
            where = _join(prefix, key)
            if key not in _field_names(cls):
                raise _unknown_key(where, cls)
            child, is_array = _CHILDREN.get(cls, {}).get(key, (None, False))
            if index is None:
                if is_array and not last:
                    raise RotorValidationError(where, NO_VALUE, f"needs an index, e.g. {key}[0] or {key}[*]")
                slots.append((table, key, where, None if is_array else child))
                continue
            if not is_array:
                raise RotorValidationError(f"{where}[{index}]", NO_VALUE, f"{key} is not an array")
            items = table.get(key, [])
            if index == "*":
                indices = range(len(items))
            elif int(index) < len(items):
                indices = [int(index)]
            else:
                raise RotorValidationError(
                    f"{where}[{index}]", NO_VALUE, f"no such entry (there are {len(items)} {key})"
                )
            slots.extend((items, i, f"{where}[{i}]", child) for i in indices)
        if last:
            return [(container, slot, where) for container, slot, where, _ in slots]
        nodes = []
        for container, slot, where, child in slots:
            if child is None:
                raise RotorValidationError(f"{where}.{parts[depth + 1]}", NO_VALUE, f"{where} has no fields")
            value = _read(container, slot)
            if value is None:
                raise RotorValidationError(where, NO_VALUE, "not set (the rotor's default applies)")
            nodes.append((value, child, where))
    raise AssertionError("unreachable")


def _read_path(rotor: Rotor, field: str) -> Any:
    """The value of a concrete field path such as 'sections[1].material.density' (NO_VALUE if unset)."""
    obj: Any = rotor
    for name, index in _SEGMENT.findall(field):
        obj = getattr(obj, name, None)
        if index:
            obj = obj[int(index)]
    return NO_VALUE if obj is None else obj


def _read(container: Any, key: Any) -> Any:
    return container.get(key) if isinstance(container, dict) else container[key]


def _dump_toml(data: dict[str, Any]) -> str:
    # tomli_w writes short arrays of tables inline; spell them out as [[sections]] etc. to match hand-written files.
    arrays = {k: v for k, v in data.items() if isinstance(v, list) and v and all(isinstance(t, dict) for t in v)}
    text = tomli_w.dumps({k: v for k, v in data.items() if k not in arrays})
    for key, tables in arrays.items():
        for table in tables:
            text += f"\n[[{key}]]\n" + tomli_w.dumps({k: v for k, v in table.items() if not isinstance(v, dict)})
            for sub, value in table.items():
                if isinstance(value, dict):
                    text += f"\n[{key}.{sub}]\n" + tomli_w.dumps(value)
    return text
