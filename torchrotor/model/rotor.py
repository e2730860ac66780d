"""A rotor: a shaft of contiguous sections with disks and bearings placed on it, validated and
immutable, with geometry queries, derived rotors (another basis, rigid disks, a changed path)
and its file (TOML) in and out.

All quantities are SI: m, kg/m^3, Pa, N/m, N s/m. Every object validates itself on construction
and raises `RotorValidationError` naming the offending field, its value and the rule it breaks.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

from ..plausibility import check_plausible
from ..units import STANDARD_GRAVITY
from ..validation import NO_VALUE, RotorValidationError, is_number, snap, to_float, within
from .basis_settings import Basis
from .checks import axial_tolerance, check_disks, check_on_shaft, check_representable, check_sections, place_on_shaft
from .components import Bearing, Disk, Material, PointMass, Section
from .paths import read, resolve, several, slot_values
from .stages import Stage
from .tables import OMIT_DEFAULT, dump_toml, from_table, to_dict


def _gravity(value: Any) -> tuple[float, float]:
    """(a_x, a_y) as floats, both finite, or refused by name."""
    items = value if isinstance(value, (tuple, list)) else None
    if items is None or len(items) != 2 or not all(is_number(v) and math.isfinite(to_float(v)) for v in items):
        raise RotorValidationError("gravity", value, "must be [a_x, a_y], two finite numbers, m/s^2")
    return (to_float(items[0]), to_float(items[1]))


class Layout(NamedTuple):
    """What two rotors must share to be solved in one batch."""

    n_sections: int
    n_disks: int
    n_bearings: int
    n_masses: int
    rigid_disks: tuple[bool, ...]
    pedestals: tuple[bool, ...]  #: per bearing: True where it sits on a pedestal with a mass
    basis: Basis
    paper_shear_scaling: bool
    section_has_material: tuple[bool, ...]
    disk_has_material: tuple[bool, ...]
    section_has_shear_coefficient: tuple[bool, ...]


@dataclass(frozen=True)
class Rotor:
    """A shaft of contiguous sections starting at x = 0, with disks and bearings placed on it.

    Disks and bearings keep the order they were given in.
    """

    material: Material  #: default material of sections and disks
    sections: tuple[Section, ...]  #: contiguous, in axial order, the first starting at 0
    disks: tuple[Disk, ...] = ()
    bearings: tuple[Bearing, ...] = ()
    #: rigid parts lumped at points ([[masses]]): couplings, impellers, collars
    masses: tuple[PointMass, ...] = dataclasses.field(default=(), metadata={OMIT_DEFAULT: True})
    #: aerodynamic stages ([[stages]]): API 617's anticipated cross-coupling (tr.level1_stability)
    stages: tuple[Stage, ...] = dataclasses.field(default=(), metadata={OMIT_DEFAULT: True})
    basis: Basis = Basis()
    #: multiply kGA by S^2 (S = shaft length), as the paper's Table 2 appears to do; off by default
    paper_shear_scaling: bool = False
    name: str = ""
    description: str = ""
    #: (a_x, a_y), m/s^2: the acceleration of gravity, whose weight loads the journal bearings
    #: (analyses/journals.py) and tr.static by default; (0, 0) for a vertical machine
    gravity: tuple[float, float] = dataclasses.field(default=(0.0, -STANDARD_GRAVITY), metadata={OMIT_DEFAULT: True})

    def __post_init__(self) -> None:
        if not isinstance(self.material, Material):
            raise RotorValidationError("material", self.material, "must be a Material")
        parts = (
            ("sections", Section),
            ("disks", Disk),
            ("bearings", Bearing),
            ("masses", PointMass),
            ("stages", Stage),
        )
        for name, cls in parts:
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
        object.__setattr__(self, "gravity", _gravity(self.gravity))
        check_sections(self)
        check_disks(self)
        place_on_shaft(self, "bearings")
        place_on_shaft(self, "masses")
        place_on_shaft(self, "stages")
        for i, x in enumerate(self.basis.extra_knots or ()):
            check_on_shaft(self, f"basis.extra_knots[{i}]", x)
        check_representable(self)

    # --- geometry and materials ---

    @property
    def length(self) -> float:
        """Shaft length S (end of the last section), m."""
        return self.sections[-1].end

    def _touching(self, x: float) -> list[int]:
        tol = axial_tolerance(self)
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

    def disk_is_rigid(self, i: int) -> bool:
        """disks[i] has no plate modes: its own `rigid`, or every disk's (basis.disk = 0)."""
        return self.disks[i].rigid or self.basis.n_disk_modes == 0

    def layout(self) -> Layout:
        """Hashable summary of everything that must match for rotors to be batched together."""
        return Layout(
            n_sections=len(self.sections),
            n_disks=len(self.disks),
            n_bearings=len(self.bearings),
            n_masses=len(self.masses),
            rigid_disks=tuple(self.disk_is_rigid(i) for i in range(len(self.disks))),
            pedestals=tuple(b.has_pedestal_coordinates for b in self.bearings),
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
        with within("basis"):
            basis = dataclasses.replace(self.basis, **changes)
        return self.replace(basis=basis)

    def rigid_disks(self) -> Rotor:
        """A copy whose disks carry no flexible modes (basis.disk = 0)."""
        return self.with_basis(disk=0)

    def get(self, path: str) -> Any:
        """The value at `path`, e.g. 'sections[2].outer_radius'; a tuple of every entry's value for
        'bearings[*].k' and 'bearings[each].k'.

        An optional field that is not set (a section's shear_coefficient) reads as None.
        """
        slots = resolve(self.to_dict(), Rotor, path)
        values = tuple(read(container, key) for container, key, _ in slots)
        return values if several(path) else values[0]

    def with_value(self, path: str, value: Any) -> Rotor:
        """A validated copy with the value at `path` replaced (all entries for a wildcard path).

        None unsets an optional field, e.g. a section's shear_coefficient (back to Cowper's formula).
        """
        return self.with_values({path: value})

    def with_values(self, changes: Mapping[str, Any]) -> Rotor:
        """A copy with several paths replaced, validated once after all changes (so tied changes work).

        'bearings[*].k': one value set on every bearing; 'bearings[each].k': one value per bearing
        (a list, in order)."""
        tree = self.to_dict()
        for path, value in changes.items():
            slots = resolve(tree, Rotor, path)
            for (container, key, _), one in zip(slots, slot_values(path, value, len(slots))):
                if one is None and isinstance(container, dict):
                    container.pop(key, None)
                else:
                    container[key] = one
        return Rotor.from_dict(tree)

    # --- dict and TOML ---

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict in the TOML layout; fields that are None are left out."""
        return to_dict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Rotor:
        """Build and validate a rotor from the TOML layout; unknown and missing keys are errors."""
        return from_table(cls, data)

    def to_toml_string(self) -> str:
        """The rotor file's text (what from_toml_string reads back to an equal Rotor)."""
        return dump_toml(self.to_dict())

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
    def from_toml(cls, path: str | os.PathLike, accept_unusual: bool = False, quiet: bool = False) -> Rotor:
        """Load a rotor file; errors are prefixed by the file name.  A number that looks like a unit
        mistake (mm for m, GPa for Pa, N/m for GN/m) or lies beyond the model (a disk too thick for a
        thin plate) is refused by name (UnusualValueError), unless accept_unusual=True: then each is a
        UnitsWarning (none with quiet=True)."""
        with open(path, "rb") as file:
            raw = file.read()
        try:
            rotor = cls.from_toml_string(raw.decode("utf-8-sig"))  # a byte-order mark is tolerated
        except UnicodeDecodeError as err:
            raise RotorValidationError("", NO_VALUE, f"not valid TOML ({err})", source=os.fspath(path)) from None
        except RotorValidationError as err:
            raise err.in_file(path) from None
        if not quiet:  # numbers that look like mm, GPa, g/cm^3 or N/m for GN/m
            check_plausible(rotor, accept_unusual, os.fspath(path))
        return rotor
