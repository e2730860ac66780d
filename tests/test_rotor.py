import copy
import dataclasses
import math
import pickle
from pathlib import Path

import pytest

from torchrotor.model import Basis, Bearing, Disk, Material, Rotor, Section
from torchrotor.validation import RotorValidationError

TURBINE = Path(__file__).resolve().parents[1] / "data" / "turbine_generator.toml"

# A small valid rotor: three sections (middle one hollow and thicker), one disk, two bearings.
BASE = {
    "material": {"density": 7800.0, "youngs_modulus": 2.1e11, "poisson_ratio": 0.3},
    "sections": [
        {"start": 0.0, "end": 1.0, "outer_radius": 0.05},
        {"start": 1.0, "end": 2.0, "outer_radius": 0.1, "inner_radius": 0.02},
        {"start": 2.0, "end": 3.0, "outer_radius": 0.05},
    ],
    "disks": [{"position": 1.5, "hub_radius": 0.1, "rim_radius": 0.4, "thickness": 0.05}],
    "bearings": [{"position": 0.2, "k": 1e8, "c": 1e3}, {"position": 2.8, "k": 1e8}],
}


def base(**top):
    data = copy.deepcopy(BASE)
    data.update(top)
    return data


@pytest.fixture(scope="module")
def turbine():
    return Rotor.from_toml(TURBINE)


# --- the shipped turbine-generator file ---


def test_turbine_counts_and_length(turbine):
    assert len(turbine.sections) == 6
    assert len(turbine.disks) == 4
    assert len(turbine.bearings) == 4
    assert turbine.length == 23.599
    assert turbine.basis == Basis()  # no [basis] table: the converged default
    assert turbine.material == Material(7700.0, 19.0e10, 0.3)
    assert [b.k for b in turbine.bearings] == [2.0e9, 2.0e9, 3.0e9, 3.0e9]
    assert all(b.c == 6.5e5 and b.k_cross == 0.0 and b.c_cross == 0.0 for b in turbine.bearings)


def test_turbine_disk_mass_and_inertia(turbine):
    rho, h, a = 7700.0, 0.2, 0.38
    for i, b in enumerate([1.75, 1.55, 1.55, 1.75]):
        assert turbine.disk_mass(i) == pytest.approx(rho * h * math.pi * (b**2 - a**2), rel=1e-12)
        j_x = rho * h * math.pi * (b**4 - a**4) / 2
        assert turbine.disk_polar_inertia(i) == pytest.approx(j_x, rel=1e-12)
        assert turbine.disk_diametral_inertia(i) == turbine.disk_polar_inertia(i) / 2


def test_turbine_shear_coefficients(turbine):
    nu = 0.3
    k = turbine.shear_coefficients()
    assert len(k) == 6
    assert k[0] == pytest.approx(6 * (1 + nu) / (7 + 6 * nu), rel=1e-14, abs=0)
    m2 = (0.115 / 0.824) ** 2
    hollow = 6 * (1 + nu) * (1 + m2) ** 2 / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)
    assert k[4] == pytest.approx(hollow, rel=1e-14, abs=0)
    assert k[4] < k[0]


def test_section_lookup_at_boundaries(turbine):
    assert turbine.section_index_at(0.0) == 0
    assert turbine.section_index_at(0.23) == 0  # boundary: the left section
    assert turbine.section_index_at(0.24) == 1
    assert turbine.section_index_at(23.599) == 5
    assert turbine.outer_radius_at(0.23) == 0.769  # boundary: the larger radius
    assert turbine.outer_radius_at(20.026) == 0.824
    assert turbine.outer_radius_at(10.126) == 0.769  # the larger one is on the right here
    assert turbine.outer_radius_at(14.844) == 0.824
    assert turbine.outer_radius_at(5.0) == 0.38
    with pytest.raises(ValueError):
        turbine.section_index_at(23.7)


def test_section_properties():
    s = Section(0.0, 2.0, 0.1, 0.05)
    assert s.length == 2.0
    assert s.area == pytest.approx(math.pi * (0.1**2 - 0.05**2), rel=1e-14)
    assert s.second_moment == pytest.approx(math.pi * (0.1**4 - 0.05**4) / 4, rel=1e-14)
    assert Material(7800.0, 2.6e11, 0.3).shear_modulus == pytest.approx(1e11, rel=1e-14)


def test_own_materials_and_explicit_shear_coefficient():
    steel = {"density": 7800.0, "youngs_modulus": 2.1e11, "poisson_ratio": 0.3}
    rubber = {"density": 1000.0, "youngs_modulus": 1e7, "poisson_ratio": 0.45}
    data = base()
    data["sections"][1]["material"] = rubber
    data["sections"][2]["shear_coefficient"] = 0.9
    data["disks"][0]["material"] = rubber
    rotor = Rotor.from_dict(data)
    assert rotor.section_material(0) == Material(**steel)
    assert rotor.section_material(1) == Material(**rubber)
    assert rotor.disk_material(0) == Material(**rubber)
    assert rotor.disk_mass(0) == pytest.approx(1000.0 * 0.05 * math.pi * (0.4**2 - 0.1**2), rel=1e-14)
    k = rotor.shear_coefficients()
    assert k[2] == 0.9
    assert k[1] == Section(1.0, 2.0, 0.1, 0.02).cowper_shear_coefficient(0.45)


def test_integers_become_floats():
    data = base()
    data["material"]["density"] = 7800
    data["sections"][0]["end"] = 1
    rotor = Rotor.from_dict(data)
    assert type(rotor.material.density) is float
    assert type(rotor.sections[0].end) is float
    assert rotor == Rotor.from_dict(base())


def test_disks_and_bearings_keep_their_order():
    data = base()
    data["disks"].insert(0, {"position": 2.5, "hub_radius": 0.05, "rim_radius": 0.2, "thickness": 0.05})
    data["bearings"].reverse()
    rotor = Rotor.from_dict(data)
    assert [d.position for d in rotor.disks] == [2.5, 1.5]
    assert [b.position for b in rotor.bearings] == [2.8, 0.2]


def test_frozen_and_hashable(turbine):
    with pytest.raises(dataclasses.FrozenInstanceError):
        turbine.name = "other"
    assert hash(turbine) == hash(Rotor.from_toml(TURBINE))
    assert {turbine.layout(): 1}[Rotor.from_toml(TURBINE).layout()] == 1


def test_layout_tracks_batching_structure(turbine):
    assert turbine.layout() == turbine.with_value("sections[2].outer_radius", 0.7).layout()
    assert turbine.layout() != turbine.with_value("sections[2].shear_coefficient", 0.9).layout()
    assert turbine.layout() != turbine.rigid_disks().layout()
    assert turbine.layout() != turbine.replace(paper_shear_scaling=True).layout()
    own = turbine.with_value("disks[0].material", {"density": 1.0, "youngs_modulus": 1.0, "poisson_ratio": 0.0})
    assert own.layout().disk_has_material == (True, False, False, False)
    assert turbine.layout().n_sections == 6


def test_basis_helpers(turbine):
    assert turbine.rigid_disks().basis.disk == 0
    assert turbine.basis.disk is None and turbine.basis.n_disk_modes == 5  # chosen for 1e-4
    local = turbine.with_basis(family="local", elements_per_span=8)
    assert (local.basis.family, local.basis.elements_per_span, local.basis.bending) == ("local", 8, 26)
    with pytest.raises(RotorValidationError, match=r"basis\.shear = -1"):
        turbine.with_basis(shear=-1)
    with pytest.raises(RotorValidationError, match="shaft has no sections"):
        turbine.replace(sections=())


# --- TOML round trip ---


def test_toml_string_round_trip(turbine):
    text = turbine.to_toml_string()
    assert "[[sections]]" in text
    assert Rotor.from_toml_string(text) == turbine


def test_toml_file_round_trip_with_optional_fields(tmp_path):
    data = base(name="test rotor", description='with "quotes"', paper_shear_scaling=True)
    data["sections"][1]["material"] = {"density": 1000.0, "youngs_modulus": 1e7, "poisson_ratio": 0.45}
    data["sections"][2]["shear_coefficient"] = 0.1 + 0.2  # needs full repr precision
    data["basis"] = {"bending": 7, "shear": 0, "disk": 0, "family": "local", "elements_per_span": 3}
    rotor = Rotor.from_dict(data)
    path = tmp_path / "rotor.toml"
    rotor.to_toml(path)
    again = Rotor.from_toml(path)
    assert again == rotor
    assert again.sections[2].shear_coefficient == 0.1 + 0.2
    assert again.to_dict() == rotor.to_dict()


def test_round_trip_without_disks_or_bearings():
    data = base()
    del data["disks"], data["bearings"]
    rotor = Rotor.from_dict(data)
    assert rotor.disks == () and rotor.bearings == ()
    assert Rotor.from_toml_string(rotor.to_toml_string()) == rotor


# --- paths ---


def test_get(turbine):
    assert turbine.get("material.density") == 7700.0
    assert turbine.get("sections[2].outer_radius") == 0.769
    assert turbine.get("disks[0].rim_radius") == 1.75
    assert turbine.get("bearings[1].k") == 2.0e9
    assert turbine.get("basis.bending") == 26
    assert turbine.get("bearings[*].k") == (2.0e9, 2.0e9, 3.0e9, 3.0e9)
    assert turbine.get("sections[0].shear_coefficient") is None


def test_with_value_returns_new_validated_rotor(turbine):
    stiffer = turbine.with_value("bearings[1].k", 5e9)
    assert stiffer.bearings[1].k == 5e9
    assert turbine.bearings[1].k == 2.0e9
    assert stiffer.bearings[0] == turbine.bearings[0]
    assert turbine.with_value("basis.bending", 12).basis.bending == 12
    assert turbine.with_value("material.density", 7800).material.density == 7800.0
    with pytest.raises(RotorValidationError, match=r"^sections\[1\]\.inner_radius = 0\.4: must be smaller"):
        turbine.with_value("sections[1].inner_radius", 0.4)


def test_with_value_wildcard(turbine):
    rotor = turbine.with_value("bearings[*].k", 1e9)
    assert rotor.get("bearings[*].k") == (1e9,) * 4
    assert [b.c for b in rotor.bearings] == [6.5e5] * 4


def test_with_value_none_unsets_optional_field(turbine):
    explicit = turbine.with_value("sections[0].shear_coefficient", 0.8)
    assert explicit.shear_coefficients()[0] == 0.8
    assert explicit.with_value("sections[0].shear_coefficient", None) == turbine


def test_with_values_applies_tied_changes_together():
    rotor = Rotor.from_dict(base())
    with pytest.raises(RotorValidationError, match=r"sections\[1\]\.start"):
        rotor.with_value("sections[0].end", 1.2)  # alone it opens an overlap
    moved = rotor.with_values({"sections[0].end": 1.2, "sections[1].start": 1.2})
    assert (moved.sections[0].end, moved.sections[1].start) == (1.2, 1.2)
    # a bore larger than the old outer radius is fine once the outer radius grows too
    wider = rotor.with_values({"sections[0].inner_radius": 0.06, "sections[0].outer_radius": 0.08})
    assert wider.sections[0].inner_radius == 0.06


@pytest.mark.parametrize(
    "path, field",
    [
        ("material.densty", "material.densty"),
        ("sections[0].outer_raduis", "sections[0].outer_raduis"),
        ("bearings[9].k", "bearings[9]"),
        ("rotor.length", "rotor"),
        ("bearings.k", "bearings"),
        ("sections[0].material.density", "sections[0].material"),
        ("basis[0].bending", "basis[0]"),
        ("sections[0]..end", "sections[0]..end"),
    ],
)
def test_bad_path(turbine, path, field):
    for call in (lambda: turbine.get(path), lambda: turbine.with_value(path, 1.0)):
        with pytest.raises(RotorValidationError) as info:
            call()
        assert info.value.field == field
        assert str(info.value).startswith(field)


# --- bad input: one case per rule ---


def _set(key, index, field, value):
    def mutate(d):
        d[key][index][field] = value

    return mutate


def _set_material(field, value):
    def mutate(d):
        d["material"][field] = value

    return mutate


def _delete(key, index, field):
    def mutate(d):
        del d[key][index][field]

    return mutate


def _basis(**kw):
    def mutate(d):
        d["basis"] = kw

    return mutate


def _add_disk(**disk):
    def mutate(d):
        d["disks"].append(disk)

    return mutate


def _sections_out_of_order(d):
    s = d["sections"]
    s[1], s[2] = s[2], s[1]


def _no_sections(d):
    d["sections"] = []


def _missing_sections(d):
    del d["sections"]


BAD = [
    # (id, mutation, field path, text that must follow the path in the message)
    ("missing_section_key", _delete("sections", 1, "outer_radius"), "sections[1].outer_radius", ": missing"),
    ("missing_disk_key", _delete("disks", 0, "thickness"), "disks[0].thickness", ": missing"),
    ("missing_bearing_key", _delete("bearings", 1, "k"), "bearings[1].k", ": missing"),
    ("unknown_key", _set("sections", 0, "outer_raduis", 0.05), "sections[0].outer_raduis", ": unknown key"),
    ("string_radius", _set("sections", 0, "outer_radius", "0.05"), "sections[0].outer_radius", " = '0.05'"),
    ("float_bending", _basis(bending=26.0), "basis.bending", " = 26.0"),
    ("bool_number", _set_material("density", True), "material.density", " = True"),
    ("nan", _set("sections", 1, "outer_radius", math.nan), "sections[1].outer_radius", " = nan: must be finite"),
    ("inf", _set("bearings", 0, "k", math.inf), "bearings[0].k", " = inf: must be finite"),
    ("minus_inf", _set("bearings", 0, "k_cross", -math.inf), "bearings[0].k_cross", " = -inf"),
    ("zero_length_section", _set("sections", 0, "end", 0.0), "sections[0].end", " = 0.0"),
    ("negative_radius", _set("sections", 2, "outer_radius", -0.05), "sections[2].outer_radius", " = -0.05"),
    ("negative_bore", _set("sections", 1, "inner_radius", -0.01), "sections[1].inner_radius", " = -0.01"),
    ("zero_thickness", _set("disks", 0, "thickness", 0.0), "disks[0].thickness", " = 0.0"),
    ("zero_density", _set_material("density", 0.0), "material.density", " = 0.0"),
    ("zero_modulus", _set_material("youngs_modulus", 0.0), "material.youngs_modulus", " = 0.0"),
    ("negative_modulus", _set_material("youngs_modulus", -2e11), "material.youngs_modulus", " = -2"),
    ("poisson_half", _set_material("poisson_ratio", 0.5), "material.poisson_ratio", " = 0.5"),
    ("poisson_minus_one", _set_material("poisson_ratio", -1.0), "material.poisson_ratio", " = -1.0"),
    ("bore_equals_outer", _set("sections", 1, "inner_radius", 0.1), "sections[1].inner_radius", " = 0.1"),
    ("bore_above_outer", _set("sections", 1, "inner_radius", 0.2), "sections[1].inner_radius", " = 0.2"),
    ("bad_shear_coefficient", _set("sections", 0, "shear_coefficient", 1.6), "sections[0].shear_coefficient", " = 1.6"),
    ("sections_overlap", _set("sections", 1, "start", 0.9), "sections[1].start", " = 0.9: overlaps"),
    ("sections_gap", _set("sections", 1, "start", 1.1), "sections[1].start", " = 1.1: leaves a gap"),
    ("sections_out_of_order", _sections_out_of_order, "sections[2].start", " = 1.0"),
    ("first_not_at_zero", _set("sections", 0, "start", 0.1), "sections[0].start", " = 0.1"),
    ("disk_beyond_end", _set("disks", 0, "position", 3.5), "disks[0].position", " = 3.5"),
    ("disk_before_start", _set("disks", 0, "position", -0.1), "disks[0].position", " = -0.1"),
    ("bearing_outside", _set("bearings", 1, "position", 3.01), "bearings[1].position", " = 3.01"),
    (
        "disks_overlap",
        _add_disk(position=1.52, hub_radius=0.1, rim_radius=0.3, thickness=0.05),
        "disks[1].position",
        " = 1.52: overlaps disks[0]",
    ),
    ("hub_below_shaft", _set("disks", 0, "hub_radius", 0.05), "disks[0].hub_radius", " = 0.05"),
    # at a section boundary the larger of the two radii counts
    (
        "hub_below_shaft_at_step",
        _add_disk(position=1.0, hub_radius=0.05, rim_radius=0.3, thickness=0.05),
        "disks[1].hub_radius",
        " = 0.05",
    ),
    ("rim_not_above_hub", _set("disks", 0, "rim_radius", 0.1), "disks[0].rim_radius", " = 0.1"),
    ("negative_k", _set("bearings", 0, "k", -1e8), "bearings[0].k", " = -1"),
    ("negative_c", _set("bearings", 1, "c", -5.0), "bearings[1].c", " = -5.0"),
    ("bending_zero", _basis(bending=0), "basis.bending", " = 0"),
    ("bending_bool", _basis(bending=True), "basis.bending", " = True"),
    ("negative_shear", _basis(shear=-1), "basis.shear", " = -1"),
    ("unknown_family", _basis(family="global"), "basis.family", " = 'global'"),
    ("zero_elements_per_span", _basis(elements_per_span=0), "basis.elements_per_span", " = 0"),
    ("unknown_basis_key", _basis(bendng=3), "basis.bendng", ": unknown key"),
    ("empty_shaft", _no_sections, "sections", ": shaft has no sections"),
    ("no_sections_key", _missing_sections, "sections", ": missing"),
]


@pytest.mark.parametrize("mutate, field, text", [case[1:] for case in BAD], ids=[case[0] for case in BAD])
def test_bad_input(mutate, field, text):
    data = base()
    mutate(data)
    with pytest.raises(RotorValidationError) as info:
        Rotor.from_dict(data)
    err = info.value
    assert err.field == field
    assert str(err).startswith(field + text), str(err)


def test_error_names_the_file(tmp_path):
    rotor = Rotor.from_dict(base())
    path = tmp_path / "bad.toml"
    path.write_text(rotor.to_toml_string().replace("outer_radius = 0.1", "outer_radius = 0.01"))
    with pytest.raises(RotorValidationError) as info:
        Rotor.from_toml(path)
    assert str(info.value) == f"{path}: sections[1].inner_radius = 0.02: must be smaller than outer_radius (0.01)"
    assert (info.value.field, info.value.value) == ("sections[1].inner_radius", 0.02)
    assert info.value.source == str(path)


def test_not_toml_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[material\ndensity = 7700.0\n")
    with pytest.raises(RotorValidationError) as info:
        Rotor.from_toml(path)
    message = str(info.value)
    assert message.startswith(f"{path}: not valid TOML (")
    assert "line 1" in message  # the parser's own message


def test_direct_construction_is_validated():
    with pytest.raises(RotorValidationError, match=r"^inner_radius = 0\.2: must be smaller than outer_radius \(0\.1\)"):
        Section(0.0, 1.0, 0.1, 0.2)
    with pytest.raises(RotorValidationError, match=r"^sections\[0\] = 'oops'"):
        Rotor(Material(7800.0, 2e11, 0.3), ("oops",))
    with pytest.raises(RotorValidationError, match="rim_radius"):
        Disk(0.5, 0.2, 0.2, 0.01)
    with pytest.raises(RotorValidationError, match=r"^k = -1\.0"):
        Bearing(0.5, -1.0)
    rotor = Rotor(Material(7800.0, 2e11, 0.3), [Section(0, 1, 0.1)])
    assert rotor.sections == (Section(0.0, 1.0, 0.1),)  # lists become tuples


def test_error_pickles():
    err = RotorValidationError("sections[1].end", 0.5, "must be greater than start (1.0)", source="a.toml")
    again = pickle.loads(pickle.dumps(err))
    assert str(again) == str(err) == "a.toml: sections[1].end = 0.5: must be greater than start (1.0)"
    assert isinstance(again, ValueError)
