"""Numbers that look like the wrong units, or beyond the model: a rotor file is SI (m, Pa,
kg/m^3, N/m, N s/m).

A rotor written in millimetres, with moduli in GPa, densities in g/cm^3 or a bearing stiffness in
GN/m written as N/m, is a valid rotor and solves, to modes at 1e-6 of the real ones, so it is
refused by name with the unit it looks like (`check_plausible`, run by `Rotor.from_toml` and the
command line), unless the user accepts it explicitly (`accept_unusual=True`, `--accept-unusual`):
then each finding is a `UnitsWarning`.  The bounds are far outside real machines (rotors from
dental drills to 50 m turbine trains, moduli of polymers to tungsten carbide, densities of foams
to tungsten, supports from rubber mounts to rigid pedestals) and far inside the wrong-unit values.
A disk thicker than half its radial width is beyond the thin-plate (Kirchhoff) model of its
elastic modes; it is flagged the same way.
"""

from __future__ import annotations

import math
import warnings
from typing import NamedTuple

from .validation import RotorValidationError, user_stacklevel

__all__ = [
    "SpinStrainWarning",
    "UnitsWarning",
    "UnusualValueError",
    "check_plausible",
    "support_scales",
    "unit_findings",
    "warn_units",
]

MAX_LENGTH_M = 100.0  # the longest turbine-generator trains are ~50 m; in mm they are 1e4+
MIN_YOUNGS_PA = 1e7  # soft polymers ~1e8 Pa; steel in GPa is 190-210, in MPa 2e5
MIN_DENSITY = 100.0  # foams ~30-100 kg/m^3 are not rotors; steel in g/cm^3 is 7.8
MAX_DENSITY = 1e5  # tungsten 19 300 kg/m^3; in g/m^3 or kg/m^3 x 1000 it is 1e7
# A support this far below the shaft's own scale (48 EI / L^3 for stiffness, sqrt(that x the
# rotor's mass) for damping) does not carry the rotor: rubber mounts and magnetic bearings sit at
# 1e-3..1e-2 of it, the paper's bearings at 30-40; N/m written for GN/m is ~1e-8, for MN/m ~3e-5.
MIN_SUPPORT_RATIO = 1e-4
#: a point mass or a pedestal lighter than this share of the rotor's mass looks like tonnes for kg
MIN_LUMPED_RATIO = 1e-5
# thickness / (rim - hub) past which a disk is no thin plate (the paper's disks: 0.15-0.17)
MAX_THIN_PLATE_RATIO = 0.5
#: a journal bearing's radial clearance over its radius: plain bearings run at 1e-3..3e-3
MIN_CLEARANCE_RATIO, MAX_CLEARANCE_RATIO = 1e-4, 1e-2
#: a journal's diameter this many times from the shaft's there (either way) looks like mm for m
MAX_DIAMETER_RATIO = 4.0
#: L / D of a plain bearing: 0.1..1.5 in practice
MIN_SLENDERNESS, MAX_SLENDERNESS = 0.05, 4.0
#: oils in a running bearing are 0.005-0.2 Pa s; 20 written for 0.02 is mPa s (cP) for Pa s
MAX_VISCOSITY_PA_S = 2.0
ACCEPT_HINT = "if this is meant, accept it with accept_unusual=True (command line: --accept-unusual)"


# rho (Omega r)^2 / E past which no real rotor runs: steel at a rim speed of ~800 m/s.  Solid steel
# disks of 1 GPa strength burst near 0.012, the paper's own rotor runs at 0.012 (3000 rpm) and the
# shipped design space reaches 0.021 (3600 rpm, 1.925 m rims): 0.025 warns for what no material
# survives, without a warning on every solve of the paper's rotor.
BURST_STRAIN = 0.025


class UnitsWarning(UserWarning):
    """A rotor number that looks like it is not in SI units."""


class UnusualValueError(RotorValidationError):
    """A rotor number that looks like a unit mistake or lies beyond the model, refused by name
    (accept it with accept_unusual=True / --accept-unusual); its message gives the value with its unit."""

    def __init__(self, finding: Finding, more: str = "", *, source: str | None = None):
        super().__init__(finding.field, finding.value, f"{finding.rule}{more}; {ACCEPT_HINT}", source=source)
        message = f"{finding}{more}; {ACCEPT_HINT}"
        self.args = (f"{source}: {message}" if source else message,)


class Finding(NamedTuple):
    """One number that looks wrong: its field (a rotor-file path), its value with unit, and why."""

    field: str
    value: float
    unit: str
    rule: str

    def __str__(self) -> str:
        return f"{self.field} = {self.value:g} {self.unit}: {self.rule}"


class SpinStrainWarning(UserWarning):
    """A speed at which some part would strain past what real rotors survive (BURST_STRAIN)."""


def _materials(rotor):
    yield "material", rotor.material
    for i, s in enumerate(rotor.sections):
        if s.material is not None:
            yield f"sections[{i}].material", s.material
    for i, d in enumerate(rotor.disks):
        if d.material is not None:
            yield f"disks[{i}].material", d.material


def _length_and_material_findings(rotor) -> list[Finding]:
    out = []
    length = rotor.length
    if length > MAX_LENGTH_M:
        out.append(
            Finding(
                "shaft length",
                length,
                "m",
                f"longer than any rotor ({MAX_LENGTH_M:g} m); lengths look like millimetres"
                " (a rotor file is in metres)",
            )
        )
    radii = [(f"sections[{i}].outer_radius", s.outer_radius) for i, s in enumerate(rotor.sections)]
    radii += [(f"disks[{i}].rim_radius", d.rim_radius) for i, d in enumerate(rotor.disks)]
    where, biggest = max(radii, key=lambda t: t[1])
    if biggest > 0.5 * MAX_LENGTH_M:
        out.append(
            Finding(where, biggest, "m", "the largest radius; radii look like millimetres (a rotor file is in metres)")
        )
    for where, m in _materials(rotor):
        if m.youngs_modulus < MIN_YOUNGS_PA:
            unit = "GPa" if m.youngs_modulus < 1e4 else "MPa"
            out.append(
                Finding(
                    f"{where}.youngs_modulus",
                    m.youngs_modulus,
                    "Pa",
                    f"softer than any structural material; it looks like {unit}"
                    " (a rotor file is in Pa, steel is 2.1e11)",
                )
            )
        if m.density < MIN_DENSITY:
            out.append(
                Finding(
                    f"{where}.density",
                    m.density,
                    "kg/m^3",
                    "it looks like g/cm^3 (a rotor file is in kg/m^3, steel is 7850)",
                )
            )
        elif m.density > MAX_DENSITY:
            out.append(
                Finding(
                    f"{where}.density",
                    m.density,
                    "kg/m^3",
                    "denser than any metal (tungsten is 19300); check its units (kg/m^3)",
                )
            )
    return out


def support_scales(rotor) -> tuple[float, float]:
    """(stiffness N/m, damping N s/m) of the shaft itself: 48 EI / L^3, the midspan stiffness of
    the whole shaft simply supported at its ends (EI averaged along it), and sqrt(that x the
    rotor's mass), the damping that would make that spring with the rotor's mass critical / 2."""
    ei = sum(
        rotor.section_material(i).youngs_modulus * math.pi / 4 * (s.outer_radius**4 - s.inner_radius**4) * s.length
        for i, s in enumerate(rotor.sections)
    )
    stiffness = 48 * (ei / rotor.length) / rotor.length**3
    return stiffness, math.sqrt(stiffness * rotor_mass(rotor))


def _likely_unit(ratio: float, units: tuple[str, ...]) -> str:
    """The SI prefix (k, M, G) that brings a support `ratio` below the shaft's scale nearest to 1..100."""
    decades = math.log10(ratio)
    steps = min(3, max(1, round((1.0 - decades) / 3)))
    return units[steps - 1]


def _support_findings(rotor) -> list[Finding]:
    k_scale, c_scale = support_scales(rotor)
    out = []
    checks = (
        (("k", "k_yy"), k_scale, "N/m", ("kN/m", "MN/m", "GN/m")),
        (("c", "c_yy"), c_scale, "N s/m", ("kN s/m", "MN s/m", "GN s/m")),
    )
    parts = [(f"bearings[{i}]", b) for i, b in enumerate(rotor.bearings)]
    parts += [(f"bearings[{i}].pedestal", b.pedestal) for i, b in enumerate(rotor.bearings) if b.pedestal]
    for where, part in parts:
        for names, scale, unit, bigger in checks:
            for name in names:
                value = getattr(part, name)
                values = () if value is None else value if isinstance(value, tuple) else (value,)
                small = [v for v in values if 0 < v < MIN_SUPPORT_RATIO * scale]
                if small:
                    ratio = small[0] / scale
                    what = "bending stiffness" if unit == "N/m" else "damping"
                    out.append(
                        Finding(
                            f"{where}.{name}",
                            small[0],
                            unit,
                            f"{ratio:.0e} of the shaft's {what} scale ({scale:.2g} {unit});"
                            f" {_likely_unit(ratio, bigger)}?",
                        )
                    )
    return out


def rotor_mass(rotor) -> float:
    """The shaft's and the disks' mass, kg (the scale of a point mass or a pedestal)."""
    mass = sum(
        rotor.section_material(i).density * math.pi * (s.outer_radius**2 - s.inner_radius**2) * s.length
        for i, s in enumerate(rotor.sections)
    )
    return mass + sum(rotor.disk_mass(i) for i in range(len(rotor.disks)))


def _lumped_findings(rotor) -> list[Finding]:
    """A point mass or a pedestal lighter than MIN_LUMPED_RATIO of the rotor (tonnes for kg?), a
    point mass's inertia larger than its mass at the shaft's length (kg mm^2 or kg cm^2 for kg m^2?)."""
    scale, out = rotor_mass(rotor), []
    masses = [(f"masses[{i}].mass", m.mass) for i, m in enumerate(rotor.masses)]
    masses += [(f"bearings[{i}].pedestal.mass", b.pedestal.mass) for i, b in enumerate(rotor.bearings) if b.pedestal]
    for where, m in masses:
        if 0 < m < MIN_LUMPED_RATIO * scale:
            out.append(Finding(where, m, "kg", f"{m / scale:.0e} of the rotor's mass ({scale:.3g} kg); tonnes? (kg)"))
    for i, m in enumerate(rotor.masses):
        for name in ("polar_inertia", "transverse_inertia"):
            inertia = getattr(m, name)
            if inertia > m.mass * rotor.length**2:
                out.append(
                    Finding(
                        f"masses[{i}].{name}",
                        inertia,
                        "kg m^2",
                        f"more than its mass at the shaft's length ({m.mass * rotor.length**2:.3g} kg m^2):"
                        " kg cm^2 or kg mm^2? (a rotor file is in kg m^2)",
                    )
                )
    return out


def _thin_plate_findings(rotor) -> list[Finding]:
    out = []
    for i, d in enumerate(rotor.disks):
        if rotor.disk_is_rigid(i):  # a rigid disk: its thickness only sets its mass and inertia
            continue
        width = d.rim_radius - d.hub_radius
        if d.thickness > MAX_THIN_PLATE_RATIO * width:
            out.append(
                Finding(
                    f"disks[{i}].thickness",
                    d.thickness,
                    "m",
                    f"{d.thickness / width:.2g} x its radial width ({width:g} m): beyond the thin-plate (Kirchhoff)"
                    f" model of its elastic modes (at most {MAX_THIN_PLATE_RATIO:g}); model it as a rigid disk"
                    " (rigid = true) or check its units",
                )
            )
    return out


def _journal_findings(rotor) -> list[Finding]:
    """A journal bearing whose numbers look like mm for m or cP for Pa s: a clearance ratio c / R
    outside [MIN_CLEARANCE_RATIO, MAX_CLEARANCE_RATIO], a diameter far from the shaft's there,
    L / D outside [MIN_SLENDERNESS, MAX_SLENDERNESS], a viscosity above MAX_VISCOSITY_PA_S."""
    out = []
    for i, b in enumerate(rotor.bearings):
        j, where = b.journal, f"bearings[{i}].journal"
        if j is None:
            continue
        ratio = j.radial_clearance / j.radius
        if not MIN_CLEARANCE_RATIO <= ratio <= MAX_CLEARANCE_RATIO:
            out.append(
                Finding(
                    f"{where}.radial_clearance",
                    j.radial_clearance,
                    "m",
                    f"{ratio:.1e} of the radius (plain bearings run at 1e-3..3e-3); um or mm for m?",
                )
            )
        shaft = 2 * rotor.outer_radius_at(b.position)
        if not 1 / MAX_DIAMETER_RATIO <= j.diameter / shaft <= MAX_DIAMETER_RATIO:
            out.append(
                Finding(
                    f"{where}.diameter",
                    j.diameter,
                    "m",
                    f"{j.diameter / shaft:.2g} x the shaft's {shaft:g} m there; mm?",
                )
            )
        if not MIN_SLENDERNESS <= j.length / j.diameter <= MAX_SLENDERNESS:
            out.append(Finding(f"{where}.length", j.length, "m", f"L / D = {j.length / j.diameter:.3g}; mm?"))
        if j.viscosity > MAX_VISCOSITY_PA_S:
            out.append(
                Finding(
                    f"{where}.viscosity",
                    j.viscosity,
                    "Pa s",
                    "oils are 0.005-0.2 Pa s in a running bearing (ISO VG 32 near 0.02 at 50 C); mPa s (cP) for Pa s?",
                )
            )
    return out


def findings(rotor) -> list[Finding]:
    """What looks like the wrong units, or beyond the model, in `rotor` (empty if nothing)."""
    return (
        _length_and_material_findings(rotor)
        + _support_findings(rotor)
        + _lumped_findings(rotor)
        + _thin_plate_findings(rotor)
        + _journal_findings(rotor)
    )


def unit_findings(rotor) -> list[str]:
    """`findings` as sentences, one per finding."""
    return [str(f) for f in findings(rotor)]


def check_plausible(rotor, accept_unusual: bool = False, source: str | None = None) -> None:
    """Refuse the first finding by name (UnusualValueError, naming how many more there are), or
    with accept_unusual=True issue each as a UnitsWarning."""
    found = findings(rotor)
    if not found:
        return
    if accept_unusual:
        for f in found:
            warnings.warn(f"{source}: {f}" if source else str(f), UnitsWarning, stacklevel=user_stacklevel())
        return
    first = found[0]
    more = f" (and {len(found) - 1} more: {'; '.join(f.field for f in found[1:])})" if len(found) > 1 else ""
    raise UnusualValueError(first, more, source=source)


def warn_units(rotor, source: str | None = None) -> None:
    """Issue each finding as a UnitsWarning (prefixed by the file name): check_plausible, accepted."""
    check_plausible(rotor, accept_unusual=True, source=source)
