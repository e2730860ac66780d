"""Numbers that look like the wrong units, or beyond the model, are refused by name with the unit
they look like unless accepted explicitly (issue 24, item 3; then they warn, as in issue 12), and
speeds past what real rotors survive warn."""

import warnings

import pytest
from conftest import PAPER_ROTOR

import torchrotor as tr
from torchrotor.plausibility import (
    BURST_STRAIN,
    SpinStrainWarning,
    UnitsWarning,
    UnusualValueError,
    check_plausible,
    findings,
    support_scales,
    unit_findings,
)


def _scaled_lengths(rotor: tr.Rotor, f: float) -> tr.Rotor:
    """The rotor with every length multiplied by f (a file written in mm: f = 1000)."""
    sections = tuple(
        s.__class__(s.start * f, s.end * f, s.outer_radius * f, s.inner_radius * f, s.shear_coefficient, s.material)
        for s in rotor.sections
    )
    disks = tuple(
        d.__class__(d.position * f, d.hub_radius * f, d.rim_radius * f, d.thickness * f, d.material)
        for d in rotor.disks
    )
    bearings = tuple(b.__class__(b.position * f, b.k, b.k_cross, b.c, b.c_cross) for b in rotor.bearings)
    return rotor.replace(sections=sections, disks=disks, bearings=bearings)


@pytest.fixture(scope="module")
def paper():
    return tr.Rotor.from_toml(PAPER_ROTOR)


def test_the_shipped_rotor_loads_without_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rotor = tr.Rotor.from_toml(PAPER_ROTOR)
    assert unit_findings(rotor) == []


def test_millimetres_gpa_and_grams_per_cubic_centimetre_are_named(paper, tmp_path):
    wrong = _scaled_lengths(paper, 1000.0).with_values({"material.youngs_modulus": 190.0, "material.density": 7.7})
    found = unit_findings(wrong)
    assert len(found) == 4
    assert "shaft length = 23599 m" in found[0] and "millimetres" in found[0]
    assert "largest radius" in found[1] and "millimetres" in found[1]
    assert found[2].startswith("material.youngs_modulus = 190 Pa") and "GPa" in found[2]
    assert found[3].startswith("material.density = 7.7 kg/m^3") and "g/cm^3" in found[3]
    # a disk's own material in MPa is named by its path
    mpa = paper.with_value("disks[2].material", {"density": 7700.0, "youngs_modulus": 1.9e5, "poisson_ratio": 0.3})
    (one,) = unit_findings(mpa)
    assert one.startswith("disks[2].material.youngs_modulus = 190000 Pa") and "MPa" in one
    # loading such a file is refused by name, with the file's name and how to accept it
    path = tmp_path / "gpa.toml"
    paper.with_value("material.youngs_modulus", 190.0).to_toml(path)
    with pytest.raises(UnusualValueError, match=r"gpa\.toml: material\.youngs_modulus = 190 Pa: .*GPa.*accept_unusual"):
        tr.Rotor.from_toml(path)
    # accepted explicitly, it warns and loads
    with pytest.warns(UnitsWarning, match=r"gpa\.toml: material\.youngs_modulus = 190 Pa.*GPa"):
        rotor = tr.Rotor.from_toml(path, accept_unusual=True)
    assert rotor.material.youngs_modulus == 190.0


def test_spin_strain_warns_past_burst_and_names_the_worst_part(paper):
    rotor = paper.with_basis(**tr.PAPER_BASIS)
    # rho (Omega r)^2 / E of the largest disk rim (1.75 m) sets the speeds of the thresholds
    per_w2 = max(
        rotor.disk_material(i).density * d.rim_radius**2 / rotor.disk_material(i).youngs_modulus
        for i, d in enumerate(rotor.disks)
    )
    rpm_at = lambda strain: (strain / per_w2) ** 0.5 * 60 / (2 * 3.141592653589793)  # noqa: E731
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tr.solve(rotor, rpm=[0.0, 0.95 * rpm_at(BURST_STRAIN)])  # below: silent
    with pytest.warns(SpinStrainWarning, match=r"disks\[0\] would strain by .* = 0\.0[3-9]"):
        tr.solve(rotor, rpm=[rpm_at(2 * BURST_STRAIN)])
    with pytest.raises(ValueError, match=r"disks\[0\] would strain by .* outside the small-strain model"):
        tr.solve(rotor, rpm=[rpm_at(1.5)])


def test_support_scales_are_the_shafts_closed_forms(paper):
    """48 EI / L^3 of the whole shaft (EI averaged along it) and sqrt(that x the rotor's mass),
    against the same numbers computed here from the paper's dimensions."""
    import math

    E, rho, L = 19.0e10, 7700.0, 23.599
    # (length, outer, inner) of the six sections; disks (rim, hub, thickness)
    sections = [
        (0.230, 0.769, 0.0),
        (9.896, 0.380, 0.075),
        (0.980, 0.769, 0.0),
        (3.738, 0.380, 0.115),
        (5.182, 0.824, 0.115),
        (3.573, 0.380, 0.0),
    ]
    ei = sum(E * math.pi / 4 * (ro**4 - ri**4) * le for le, ro, ri in sections) / L
    mass = sum(rho * math.pi * (ro**2 - ri**2) * le for le, ro, ri in sections)
    mass += sum(rho * math.pi * (b**2 - 0.380**2) * 0.2 for b in (1.75, 1.55, 1.55, 1.75))
    k, c = support_scales(paper)
    assert k == pytest.approx(48 * ei / L**3, rel=1e-12)
    assert c == pytest.approx(math.sqrt(48 * ei / L**3 * mass), rel=1e-12)


@pytest.mark.parametrize(
    "path, value, says",
    [
        ("bearings[0].k", 2.5, r"bearings\[0\]\.k = 2\.5 N/m: 3e-08 of the shaft's bending stiffness scale.*GN/m\?"),
        ("bearings[0].k", 2500.0, r"bearings\[0\]\.k = 2500 N/m: 3e-05 .*MN/m\?"),
        ("bearings[2].c", 0.65, r"bearings\[2\]\.c = 0\.65 N s/m: 2e-07 of the shaft's damping scale"),
        ("disks[1].thickness", 1.5, r"disks\[1\]\.thickness = 1\.5 m: 1\.3 x its radial width.*thin-plate"),
    ],
)
def test_supports_and_thick_disks_are_refused_by_name(paper, tmp_path, path, value, says):
    wrong = paper.with_value(path, value)
    (finding,) = findings(wrong)
    assert finding.field == path and finding.value == value
    file = tmp_path / "rotor.toml"
    wrong.to_toml(file)
    with pytest.raises(UnusualValueError, match=says):
        tr.Rotor.from_toml(file)
    with pytest.warns(UnitsWarning, match=says):
        tr.Rotor.from_toml(file, accept_unusual=True)


def test_real_supports_pass(paper):
    """Free (k = 0, c = 0) and soft supports well above 1e-4 of the shaft's scale are no finding,
    nor is a thick disk of a rigid-disk model (its thickness sets only mass and inertia)."""
    k, c = support_scales(paper)
    assert findings(paper.with_values({"bearings[*].k": 0.0, "bearings[*].c": 0.0})) == []
    assert findings(paper.with_values({"bearings[*].k": 2e-4 * k, "bearings[*].c": 2e-4 * c})) == []
    assert findings(paper.with_value("disks[0].thickness", 1.0).rigid_disks()) == []


@pytest.mark.parametrize(
    "change, field, says",
    [
        (
            "pedestal_k",
            "bearings[0].pedestal.k",
            r"bearings\[0\]\.pedestal\.k = 4 N/m: .* of the shaft's bending stiffness",
        ),
        ("pedestal_mass", "bearings[0].pedestal.mass", r"bearings\[0\]\.pedestal\.mass = 0\.6 kg: .*tonnes\?"),
        ("mass", "masses[0].mass", r"masses\[0\]\.mass = 1\.5 kg: 7e-06 of the rotor's mass .*tonnes\?"),
        ("inertia", "masses[0].polar_inertia", r"masses\[0\]\.polar_inertia = 2\.5e\+08 kg m\^2: .*kg mm\^2\?"),
    ],
)
def test_masses_and_pedestals_in_the_wrong_units_are_named(paper, change, field, says):
    """Issue 26: a pedestal's k in N/mm-like magnitude, a pedestal or point mass in tonnes, an
    inertia in kg mm^2 are refused by name with the likely unit, as the bearings' are."""
    import dataclasses

    from torchrotor.model import Pedestal, PointMass

    pedestal = Pedestal(k=4.0 if change == "pedestal_k" else 4e9, mass=0.6 if change == "pedestal_mass" else 6000.0)
    coupling = PointMass(
        23.0, 1.5 if change == "mass" else 2500.0, polar_inertia=2.5e8 if change == "inertia" else 250.0
    )
    rotor = paper.replace(
        masses=(coupling,), bearings=(dataclasses.replace(paper.bearings[0], pedestal=pedestal), *paper.bearings[1:])
    )
    (finding,) = findings(rotor)
    assert finding.field == field
    with pytest.raises(UnusualValueError, match=says):
        check_plausible(rotor, False, "rotor.toml")
