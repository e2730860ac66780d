"""Numbers that look like the wrong units: a rotor file is SI (m, Pa, kg/m^3, N/m, N s/m).

A rotor written in millimetres, with moduli in GPa or densities in g/cm^3, is a valid rotor and
solves (a shaft 1000x too long has f1 ~ 1e-6 of the real one), so nothing is refused here: each
finding is a sentence saying which field looks wrong and what unit it looks like, and
`Rotor.from_toml` issues them as `UnitsWarning`s.  The bounds are far outside real machines
(rotors from dental drills to 50 m turbine trains, moduli of polymers to tungsten carbide,
densities of foams to tungsten) and far inside the wrong-unit values.
"""

from __future__ import annotations

import warnings

__all__ = ["SpinStrainWarning", "UnitsWarning", "unit_findings", "warn_units"]

MAX_LENGTH_M = 100.0  # the longest turbine-generator trains are ~50 m; in mm they are 1e4+
MIN_YOUNGS_PA = 1e7  # soft polymers ~1e8 Pa; steel in GPa is 190-210, in MPa 2e5
MIN_DENSITY = 100.0  # foams ~30-100 kg/m^3 are not rotors; steel in g/cm^3 is 7.8
MAX_DENSITY = 1e5  # tungsten 19 300 kg/m^3; in g/m^3 or kg/m^3 x 1000 it is 1e7


# rho (Omega r)^2 / E past which no real rotor runs: steel at a rim speed of ~800 m/s.  Solid steel
# disks of 1 GPa strength burst near 0.012, the paper's own rotor runs at 0.012 (3000 rpm) and the
# shipped design space reaches 0.021 (3600 rpm, 1.925 m rims): 0.025 warns for what no material
# survives, without a warning on every solve of the paper's rotor.
BURST_STRAIN = 0.025


class UnitsWarning(UserWarning):
    """A rotor number that looks like it is not in SI units."""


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


def unit_findings(rotor) -> list[str]:
    """What looks like the wrong units in `rotor`, one sentence per finding (empty if nothing)."""
    out = []
    length = rotor.length
    if length > MAX_LENGTH_M:
        out.append(
            f"shaft length = {length:g} m: longer than any rotor ({MAX_LENGTH_M:g} m);"
            " lengths look like millimetres (a rotor file is in metres)"
        )
    biggest = max([s.outer_radius for s in rotor.sections] + [d.rim_radius for d in rotor.disks])
    if biggest > 0.5 * MAX_LENGTH_M:
        out.append(f"largest radius = {biggest:g} m: radii look like millimetres (a rotor file is in metres)")
    for where, m in _materials(rotor):
        if m.youngs_modulus < MIN_YOUNGS_PA:
            unit = "GPa" if m.youngs_modulus < 1e4 else "MPa"
            out.append(
                f"{where}.youngs_modulus = {m.youngs_modulus:g} Pa: softer than any structural"
                f" material; it looks like {unit} (a rotor file is in Pa, steel is 2.1e11)"
            )
        if m.density < MIN_DENSITY:
            out.append(
                f"{where}.density = {m.density:g} kg/m^3: it looks like g/cm^3"
                " (a rotor file is in kg/m^3, steel is 7850)"
            )
        elif m.density > MAX_DENSITY:
            out.append(
                f"{where}.density = {m.density:g} kg/m^3: denser than any metal (tungsten is"
                " 19300); check its units (kg/m^3)"
            )
    return out


def warn_units(rotor, source: str | None = None) -> None:
    """Issue each finding of `unit_findings` as a UnitsWarning (prefixed by the file name)."""
    for finding in unit_findings(rotor):
        warnings.warn(f"{source}: {finding}" if source else finding, UnitsWarning, stacklevel=3)
