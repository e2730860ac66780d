"""The checks across a rotor's parts that its __post_init__ runs (each part checks itself):
sections contiguous, disks and bearings on the shaft, disks apart and on their hubs, every
derived property a finite positive float64.  Values within round-off of a rule are moved onto
it (a float32 shaft end is on the shaft); anything further off is refused, naming the field."""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

from ..validation import FLOAT32_ROUNDING, NO_VALUE, RotorValidationError, snap, within
from .paths import read_path

if TYPE_CHECKING:
    from .rotor import Rotor

#: relative tolerance (times the shaft length) for matching axial coordinates
AXIAL_TOLERANCE = 1e-9
#: relative tolerance for comparing a disk's hub with the shaft radius under it
RADIUS_TOLERANCE = 1e-9


def axial_tolerance(rotor: Rotor) -> float:
    """Axial coordinates closer than this (m) are the same point."""
    return AXIAL_TOLERANCE * rotor.sections[-1].end


def check_sections(rotor: Rotor) -> None:
    """Sections start at 0, in axial order, touching (made to touch within round-off), none shorter
    than the axial tolerance."""
    sections = rotor.sections
    if not sections:
        raise RotorValidationError("sections", NO_VALUE, "shaft has no sections")
    if sections[0].start != 0.0:
        raise RotorValidationError("sections[0].start", sections[0].start, "must be 0.0 (the shaft starts at x = 0)")
    for i in range(1, len(sections)):
        if sections[i].start < sections[i - 1].start:
            raise RotorValidationError(
                f"sections[{i}].start",
                sections[i].start,
                f"sections must be listed in axial order (sections[{i - 1}] starts at {sections[i - 1].start!r})",
            )
    tol = axial_tolerance(rotor)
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
    object.__setattr__(rotor, "sections", sections)
    for i, section in enumerate(sections):
        # positions are matched to sections within tol: a shorter section could not be told from a boundary
        if section.length <= tol:
            raise RotorValidationError(
                f"sections[{i}].end",
                section.end,
                f"makes sections[{i}] {section.length!r} m long, not longer than the axial tolerance {tol!r} m "
                f"({AXIAL_TOLERANCE:g} x the shaft length {rotor.length!r})",
            )


def check_disks(rotor: Rotor) -> None:
    """Disks on the shaft, apart, their hubs not smaller than the shaft under them."""
    place_on_shaft(rotor, "disks")
    for j, later in enumerate(rotor.disks):
        for i, earlier in enumerate(rotor.disks[:j]):
            if abs(later.position - earlier.position) < (later.thickness + earlier.thickness) / 2:
                raise RotorValidationError(
                    f"disks[{j}].position",
                    later.position,
                    f"overlaps disks[{i}] (at {earlier.position!r}, thickness {earlier.thickness!r})",
                )
    disks = list(rotor.disks)
    for i, disk in enumerate(rotor.disks):
        shaft = rotor.outer_radius_at(disk.position)
        # a float32 hub (or shaft radius) may be rounded below the other by float32's rounding
        if disk.hub_radius < shaft * (1.0 - max(RADIUS_TOLERANCE, FLOAT32_ROUNDING)):
            raise RotorValidationError(
                f"disks[{i}].hub_radius",
                disk.hub_radius,
                f"must not be smaller than the shaft's outer radius at the disk ({shaft!r})",
            )
        if disk.hub_radius < shaft:  # by round-off: onto the shaft
            with within(f"disks[{i}]"):
                disks[i] = dataclasses.replace(disk, hub_radius=shaft)
    object.__setattr__(rotor, "disks", tuple(disks))


def check_representable(rotor: Rotor) -> None:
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
                field, read_path(rotor, field), f"out of range: {what} = {value!r} is not a finite positive float64"
            )

    for i, s in enumerate(rotor.sections):
        where = f"sections[{i}]"
        mat = f"{where}.material" if s.material is not None else "material"
        m = rotor.section_material(i)
        check(f"{where}.outer_radius", lambda: s.area, f"the area pi (ro^2 - ri^2) of {where}")
        check(f"{where}.outer_radius", lambda: s.second_moment, f"the second moment pi (ro^4 - ri^4)/4 of {where}")
        check(f"{where}.end", lambda: s.area * s.length, f"the volume A l of {where}")
        check(f"{mat}.density", lambda: m.density * s.area * s.length, f"the mass rho A l of {where}")
        check(
            f"{mat}.density", lambda: m.density * s.second_moment * s.length, f"the rotary inertia rho I l of {where}"
        )
        check(
            f"{mat}.youngs_modulus", lambda: m.youngs_modulus * s.second_moment, f"the bending stiffness E I of {where}"
        )
        check(f"{mat}.youngs_modulus", lambda: m.shear_modulus * s.area, f"the shear stiffness G A of {where}")
    for i, d in enumerate(rotor.disks):
        where = f"disks[{i}]"
        mat = f"{where}.material" if d.material is not None else "material"
        m = rotor.disk_material(i)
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


def check_on_shaft(rotor: Rotor, field: str, x: float) -> float:
    """x, moved onto [0, length] if it lies just off it by the round-off of the ends (a float32
    length: see torchrotor.validation.snap); refused further out."""
    on = snap(x, 0.0, rotor.length)
    if on is None:
        raise RotorValidationError(field, x, f"must lie on the shaft [0, {rotor.length!r}]")
    return on


def place_on_shaft(rotor: Rotor, name: str) -> None:
    """Check the positions of the disks or bearings (`name`), moving each onto the shaft."""
    placed = []
    for i, item in enumerate(getattr(rotor, name)):
        x = check_on_shaft(rotor, f"{name}[{i}].position", item.position)
        placed.append(item if x == item.position else dataclasses.replace(item, position=x))
    object.__setattr__(rotor, name, tuple(placed))
