"""Numbers that look like the wrong units warn, and so do speeds past what real rotors survive
(issue 12, item 5); nothing here is refused that solved before."""

import warnings

import pytest
from conftest import PAPER_ROTOR

import torchrotor as tr
from torchrotor.plausibility import BURST_STRAIN, SpinStrainWarning, UnitsWarning, unit_findings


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
    # loading such a file warns, with the file's name; it still loads and solves (nothing refused)
    path = tmp_path / "gpa.toml"
    paper.with_value("material.youngs_modulus", 190.0).to_toml(path)
    with pytest.warns(UnitsWarning, match=r"gpa\.toml: material\.youngs_modulus = 190 Pa.*GPa"):
        rotor = tr.Rotor.from_toml(path)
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
