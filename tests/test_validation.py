"""Bad input, one test per case, through real rotor files (issue 7, item 5).

tests/test_rotor.py already holds one case per rule; this file adds what the issue lists and
that one does not: wrong types in every table, NaN and infinities in every numeric field,
zero/negative values in every size family, missing and unknown keys in every table, basis
sizes, NaN speeds, files that are not TOML, and values whose derived properties overflow.
Each message must start with the file, the field, its value and then the rule.
"""

import copy
import datetime
import importlib
import math

import numpy as np
import pytest
import tomli_w
import torch

import torchrotor as tr
from torchrotor.model import Rotor
from torchrotor.validation import NO_VALUE, RotorValidationError

STEEL = {"density": 7800.0, "youngs_modulus": 2.1e11, "poisson_ratio": 0.3}
ALLOY = {"density": 4400.0, "youngs_modulus": 1.1e11, "poisson_ratio": 0.34}

# Three sections (the middle one hollow, with its own material and shear coefficient), a disk
# with its own material, two bearings with every coefficient set, and a basis table.
BASE = {
    "name": "validation rotor",
    "material": dict(STEEL),
    "basis": {"bending": 8, "shear": 2, "disk": 1, "family": "paper"},
    "sections": [
        {"start": 0.0, "end": 1.0, "outer_radius": 0.05},
        {
            "start": 1.0,
            "end": 2.0,
            "outer_radius": 0.1,
            "inner_radius": 0.02,
            "shear_coefficient": 0.8,
            "material": dict(ALLOY),
        },
        {"start": 2.0, "end": 3.0, "outer_radius": 0.05},
    ],
    "disks": [{"position": 1.5, "hub_radius": 0.1, "rim_radius": 0.4, "thickness": 0.05, "material": dict(ALLOY)}],
    "bearings": [
        {"position": 0.2, "k": 1e8, "k_cross": 1e6, "c": 1e3, "c_cross": 10.0},
        {"position": 2.8, "k": 1e8, "k_cross": 0.0, "c": 1e3, "c_cross": 0.0},
    ],
}

# every numeric field, as a path into BASE
NUMERIC_FIELDS = [
    "material.density",
    "material.youngs_modulus",
    "material.poisson_ratio",
    "sections[1].start",
    "sections[1].end",
    "sections[1].outer_radius",
    "sections[1].inner_radius",
    "sections[1].shear_coefficient",
    "sections[1].material.density",
    "sections[1].material.youngs_modulus",
    "sections[1].material.poisson_ratio",
    "disks[0].position",
    "disks[0].hub_radius",
    "disks[0].rim_radius",
    "disks[0].thickness",
    "disks[0].material.density",
    "disks[0].material.youngs_modulus",
    "disks[0].material.poisson_ratio",
    "bearings[0].position",
    "bearings[0].k",
    "bearings[0].k_cross",
    "bearings[0].c",
    "bearings[0].c_cross",
]


def _parts(path):
    out = []
    for part in path.split("."):
        if part.endswith("]"):
            name, index = part[:-1].split("[")
            out += [name, int(index)]
        else:
            out.append(part)
    return out


def mutated(path, value=NO_VALUE):
    """A copy of BASE with the value at `path` replaced (deleted for NO_VALUE)."""
    data = copy.deepcopy(BASE)
    *head, last = _parts(path)
    node = data
    for key in head:
        node = node[key]
    if value is NO_VALUE:
        del node[last]
    else:
        node[last] = value
    return data


def load_error(tmp_path, data=None, text=None, raw=None):
    """The RotorValidationError that loading this content as a file gives."""
    path = tmp_path / "rotor.toml"
    if raw is not None:
        path.write_bytes(raw)
    else:
        path.write_text(tomli_w.dumps(data) if text is None else text, encoding="utf-8")
    with pytest.raises(RotorValidationError) as info:
        Rotor.from_toml(path)
    err = info.value
    assert err.source == str(path)
    return err, str(err)[len(str(path)) + 2 :]


def check(err, message, field, value, rule):
    """The field, then its value, then the rule (a substring of it)."""
    assert err.field == field, message
    lead = f"{field} = {value!r}: " if value is not NO_VALUE else f"{field}: "
    assert message.startswith(lead), message
    assert rule in message[len(lead) :], message


def test_base_is_valid(tmp_path):
    path = tmp_path / "rotor.toml"
    path.write_text(tomli_w.dumps(BASE))
    rotor = Rotor.from_toml(path)
    assert rotor.sections[1].material is not None and rotor.disks[0].material is not None


# --- NaN and infinities, every numeric field, through the TOML literals nan / inf / -inf ------------


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("field", NUMERIC_FIELDS)
def test_non_finite_number(tmp_path, field, value):
    err, message = load_error(tmp_path, mutated(field, value))
    assert err.field == field
    # repr(nan) is 'nan': the message reads 'field = nan: must be finite'
    assert message == f"{field} = {value!r}: must be finite", message


def test_integer_too_large_for_a_float(tmp_path):
    text = tomli_w.dumps(mutated("bearings[0].k", 0.0)).replace("k = 0.0", "k = 1" + "0" * 400, 1)
    err, message = load_error(tmp_path, text=text)
    assert err.field == "bearings[0].k" and err.value == 10**400
    # the 401 digits are cut in the middle
    assert (
        message == f"bearings[0].k = {'1' + '0' * 49}...{'0' * 25} (401 characters): "
        "must be finite (too large for a float64)"
    ), message


# --- wrong types in every table ---------------------------------------------------------------------

WRONG_TYPES = [
    # top level
    ("name", 5, "must be a string"),
    ("description", ["a"], "must be a string"),
    ("paper_shear_scaling", "yes", "must be true or false"),
    ("paper_shear_scaling", 1, "must be true or false"),
    ("material", "steel", "must be a table"),
    ("material", [1.0], "must be a table"),
    ("basis", 26, "must be a table"),
    ("sections", {"start": 0.0}, "must be an array of tables ([[sections]])"),
    ("sections[0]", "shaft", "must be a table"),
    ("disks", 1.5, "must be an array of tables ([[disks]])"),
    ("disks[0]", [1.5, 0.1], "must be a table"),
    ("bearings", "two", "must be an array of tables ([[bearings]])"),
    ("bearings[1]", 2.8, "must be a table"),
    # [material]
    ("material.density", "7800", "must be a number"),
    ("material.youngs_modulus", True, "must be a number"),
    ("material.poisson_ratio", [0.3], "must be a number"),
    # [[sections]] and its material
    ("sections[0].start", "0", "must be a number"),
    ("sections[0].end", datetime.date(2024, 1, 1), "must be a number"),
    ("sections[1].outer_radius", {"value": 0.1}, "must be a number"),
    ("sections[1].inner_radius", False, "must be a number"),
    ("sections[1].shear_coefficient", "0.8", "must be a number"),
    ("sections[1].material", 7800.0, "must be a table"),
    ("sections[1].material.density", "heavy", "must be a number"),
    # [[disks]] and its material
    ("disks[0].position", datetime.time(12, 0), "must be a number"),
    ("disks[0].hub_radius", "0.1", "must be a number"),
    ("disks[0].rim_radius", [0.4], "must be a number"),
    ("disks[0].thickness", "thin", "must be a number"),
    ("disks[0].material", "alloy", "must be a table"),
    ("disks[0].material.poisson_ratio", "0.34", "must be a number"),
    # [[bearings]]
    ("bearings[0].position", {}, "must be a number"),
    ("bearings[0].k", [1e8, 2e8], "a table of values needs its speeds"),  # a list is a table against speed
    ("bearings[0].k_cross", "0", "must be a number"),
    ("bearings[0].c", True, "must be a number"),
    ("bearings[0].c_cross", datetime.datetime(2024, 1, 1, 12, 0), "must be a number"),
    # [basis]
    ("basis.bending", "26", "must be an integer"),
    ("basis.shear", 2.0, "must be an integer"),
    ("basis.disk", True, "must be an integer"),
    ("basis.family", 3, "must be one of: paper, local"),
    ("basis.family", ["paper"], "must be one of: paper, local"),
    ("basis.elements_per_span", 1.5, "must be an integer"),
]


@pytest.mark.parametrize("field, value, rule", WRONG_TYPES, ids=[f"{f}={v!r}" for f, v, _ in WRONG_TYPES])
def test_wrong_type(tmp_path, field, value, rule):
    err, message = load_error(tmp_path, mutated(field, value))
    check(err, message, field, value, rule)


# --- zero or negative sizes and moduli, Poisson's ratio, in every family ------------------------------

BAD_VALUES = [
    # lengths
    ("sections[1].end", 0.5, "must be greater than start (1.0)"),
    ("sections[1].end", 1.0, "must be greater than start (1.0)"),
    # radii
    ("sections[0].outer_radius", 0.0, "must be positive"),
    ("sections[1].inner_radius", 0.15, "must be smaller than outer_radius (0.1)"),
    ("disks[0].hub_radius", 0.0, "must be positive"),
    ("disks[0].hub_radius", -0.1, "must be positive"),
    ("disks[0].rim_radius", 0.0, "must be positive"),
    ("disks[0].rim_radius", -0.4, "must be positive"),
    ("disks[0].rim_radius", 0.09, "must be larger than hub_radius (0.1)"),
    # thickness
    ("disks[0].thickness", -0.05, "must be positive"),
    # densities and moduli, in the rotor's, a section's and a disk's material
    ("material.density", -7800.0, "must be positive"),
    ("sections[1].material.density", 0.0, "must be positive"),
    ("sections[1].material.youngs_modulus", -1.0, "must be positive"),
    ("disks[0].material.density", -1.0, "must be positive"),
    ("disks[0].material.youngs_modulus", 0.0, "must be positive"),
    # Poisson's ratio outside (-1, 0.5)
    ("material.poisson_ratio", 0.7, "must lie in the open interval (-1, 0.5)"),
    ("material.poisson_ratio", -1.5, "must lie in the open interval (-1, 0.5)"),
    ("sections[1].material.poisson_ratio", 0.5, "must lie in the open interval (-1, 0.5)"),
    ("disks[0].material.poisson_ratio", -1.0, "must lie in the open interval (-1, 0.5)"),
    # shear coefficient
    ("sections[1].shear_coefficient", 0.0, "must lie in (0, 1.5]"),
    ("sections[1].shear_coefficient", -0.8, "must lie in (0, 1.5]"),
    # bearings
    ("bearings[0].k", -1.0, "must not be negative"),
    ("bearings[0].c", -1e3, "must not be negative"),
    ("bearings[0].k", 1e15, "must be at most 1e+14 N/m in magnitude (a rigid support is about 1e12 N/m)"),
    ("bearings[0].k_cross", -2e14, "must be at most 1e+14 N/m in magnitude (a rigid support is about 1e12 N/m)"),
    ("bearings[0].c", 1e13, "must be at most 1e+12 N s/m in magnitude"),
    ("bearings[0].c_cross", -2e12, "must be at most 1e+12 N s/m in magnitude"),
    ("bearings[1].position", -0.2, "must lie on the shaft [0, 3.0]"),
    # basis sizes: positive integers (shear and disk may be 0)
    ("basis.bending", -3, "must be at least 1"),
    ("basis.shear", -2, "must be at least 0"),
    ("basis.disk", -1, "must be at least 0"),
    ("basis.disk", 1.5, "must be an integer"),
]


@pytest.mark.parametrize("field, value, rule", BAD_VALUES, ids=[f"{f}={v!r}" for f, v, _ in BAD_VALUES])
def test_bad_value(tmp_path, field, value, rule):
    err, message = load_error(tmp_path, mutated(field, value))
    check(err, message, field, value, rule)


def test_a_shorter_shaft_leaves_a_disk_off_it(tmp_path):
    data = mutated("sections[2].end", 2.5)
    data["disks"][0]["position"] = 2.7
    err, message = load_error(tmp_path, data)
    check(err, message, "disks[0].position", 2.7, "must lie on the shaft [0, 2.5]")


def test_section_shorter_than_the_axial_tolerance(tmp_path):
    data = mutated("sections[2].end", 3.0)
    data["sections"].insert(2, {"start": 2.0, "end": 2.0 + 1e-12, "outer_radius": 0.05})
    data["sections"][3]["start"] = 2.0 + 1e-12
    err, message = load_error(tmp_path, data)
    check(err, message, "sections[2].end", 2.0 + 1e-12, "not longer than the axial tolerance")


# --- odd but legal values are accepted ---------------------------------------------------------------


@pytest.mark.parametrize(
    "field, value",
    [
        ("bearings[0].k", 0.0),  # a bearing that only damps
        ("bearings[0].c", 0.0),
        ("bearings[0].k_cross", -5e7),  # cross-coupling has either sign
        ("bearings[0].c_cross", -100.0),
        ("bearings[0].position", 0.0),  # at the shaft ends
        ("bearings[1].position", 3.0),
        ("disks[0].position", 1.0),  # at a section step (the larger radius, 0.1, counts for the hub)
        ("sections[1].inner_radius", 0.0999),
        ("material.poisson_ratio", -0.99),
        ("sections[1].shear_coefficient", 1.5),
        ("basis.shear", 0),
        ("basis.disk", 0),
    ],
)
def test_legal_edge_values_load(tmp_path, field, value):
    path = tmp_path / "rotor.toml"
    path.write_text(tomli_w.dumps(mutated(field, value)))
    assert Rotor.from_toml(path).get(field) == value


def test_touching_disks_are_legal_overlapping_ones_are_not(tmp_path):
    touching = {"position": 1.55, "hub_radius": 0.1, "rim_radius": 0.3, "thickness": 0.05}
    data = copy.deepcopy(BASE)
    data["disks"].append(touching)  # |1.55 - 1.5| = (0.05 + 0.05) / 2
    assert len(Rotor.from_dict(data).disks) == 2
    data["disks"][1]["position"] = 1.549
    err, message = load_error(tmp_path, data)
    check(err, message, "disks[1].position", 1.549, "overlaps disks[0]")


# --- missing keys in every table ---------------------------------------------------------------------

MISSING = [
    "material",
    "material.density",
    "material.youngs_modulus",
    "material.poisson_ratio",
    "sections[0].start",
    "sections[0].end",
    "sections[1].material.poisson_ratio",
    "disks[0].position",
    "disks[0].hub_radius",
    "disks[0].rim_radius",
    "disks[0].material.density",
    "bearings[0].position",
]


@pytest.mark.parametrize("field", MISSING)
def test_missing_key(tmp_path, field):
    err, message = load_error(tmp_path, mutated(field))
    check(err, message, field, NO_VALUE, "missing required key")


def test_optional_keys_may_be_left_out(tmp_path):
    data = copy.deepcopy(BASE)
    for key in ("name", "basis"):
        del data[key]
    for key in ("inner_radius", "shear_coefficient", "material"):
        del data["sections"][1][key]
    del data["disks"][0]["material"]
    for key in ("k_cross", "c", "c_cross"):
        del data["bearings"][0][key]
    path = tmp_path / "rotor.toml"
    path.write_text(tomli_w.dumps(data))
    rotor = Rotor.from_toml(path)
    assert rotor.bearings[0].c == 0.0 and rotor.sections[1].inner_radius == 0.0 and rotor.basis == tr.Basis()


# --- unknown keys (typos) in every table, with a suggestion ------------------------------------------

UNKNOWN = [
    ("nmae", "name"),
    ("material.densty", "density"),
    ("sections[1].material.youngs_modulos", "youngs_modulus"),
    ("sections[2].inner_raduis", "inner_radius"),
    ("disks[0].rim_raduis", "rim_radius"),
    ("disks[0].material.poisson", "poisson_ratio"),
    ("bearings[1].kcross", "k_cross"),
    ("basis.bendings", "bending"),
]


@pytest.mark.parametrize("field, suggestion", UNKNOWN)
def test_unknown_key(tmp_path, field, suggestion):
    err, message = load_error(tmp_path, mutated(field, 1.0))
    check(err, message, field, NO_VALUE, f"unknown key (did you mean '{suggestion}'? expected one of: ")


def test_unknown_key_without_a_close_match_lists_the_keys(tmp_path):
    err, message = load_error(tmp_path, mutated("bearings[0].colour", "red"))
    check(
        err,
        message,
        "bearings[0].colour",
        NO_VALUE,
        "unknown key (expected one of: position, k, k_cross, c, c_cross, rpm, outside, k_yy, k_yx, c_yy, c_yx,"
        " pedestal, journal)",
    )


# --- files that are not (valid, UTF-8) TOML, and empty shafts ---------------------------------------


@pytest.mark.parametrize(
    "content",
    [
        b"[material\ndensity = 7800.0\n",  # syntax
        b"name = 'a'\nname = 'b'\n",  # duplicate key
        b'{"material": {"density": 7800.0}}',  # JSON
        b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR",  # binary, not UTF-8
        "name = 'caf\u00e9'".encode("latin-1"),  # not UTF-8
    ],
    ids=["syntax", "duplicate_key", "json", "binary", "latin1"],
)
def test_not_toml(tmp_path, content):
    err, message = load_error(tmp_path, raw=content)
    assert err.field == "" and message.startswith("not valid TOML ("), message


def test_byte_order_mark_is_tolerated(tmp_path):
    path = tmp_path / "rotor.toml"
    path.write_bytes(b"\xef\xbb\xbf" + tomli_w.dumps(BASE).encode())
    assert Rotor.from_toml(path) == Rotor.from_dict(BASE)


def test_empty_file_names_the_first_missing_key(tmp_path):
    err, message = load_error(tmp_path, text="")
    check(err, message, "material", NO_VALUE, "missing required key")


def test_shaft_of_one_empty_section(tmp_path):
    err, message = load_error(tmp_path, text=tomli_w.dumps({"material": STEEL}) + "\n[[sections]]\n")
    check(err, message, "sections[0].start", NO_VALUE, "missing required key")


def test_shaft_without_sections(tmp_path):
    err, message = load_error(tmp_path, {"material": STEEL, "sections": []})
    check(err, message, "sections", NO_VALUE, "shaft has no sections")


# --- names and descriptions must be writable -----------------------------------------------------------


def test_name_that_cannot_be_written_as_utf8():
    with pytest.raises(RotorValidationError) as info:
        Rotor.from_dict(mutated("name", "rotor \ud800"))
    check(info.value, str(info.value), "name", "rotor \ud800", "must be valid Unicode text")


def test_control_characters_in_a_name_round_trip(tmp_path):
    rotor = Rotor.from_dict(mutated("description", 'tab\there, "quotes", nul\x00, bell\x07, \u00e9\u4e2d'))
    path = tmp_path / "rotor.toml"
    rotor.to_toml(path)
    assert Rotor.from_toml(path) == rotor


# --- derived properties that overflow or underflow float64 ---------------------------------------------

OUT_OF_RANGE = [
    ("sections[0].outer_radius", 1e200, "the area pi (ro^2 - ri^2) of sections[0] = inf"),
    ("sections[0].outer_radius", 1e100, "the second moment pi (ro^4 - ri^4)/4 of sections[0] = inf"),
    ("sections[0].outer_radius", 1e-100, "the second moment pi (ro^4 - ri^4)/4 of sections[0] = 0.0"),
    ("material.youngs_modulus", 1e-320, "the bending stiffness E I of sections[0] = 0.0"),
    ("sections[1].material.density", 1e-320, "the rotary inertia rho I l of sections[1] = 0.0"),
    ("disks[0].thickness", 1e-120, "h^3 of disks[0] = 0.0"),
    ("disks[0].thickness", 1e103, "h^3 of disks[0] = inf"),
    ("disks[0].rim_radius", 1e100, "h pi (b^4 - a^4) of disks[0] = inf"),
    ("disks[0].material.youngs_modulus", 1e-320, "the flexural rigidity E h^3 / 12 (1 - nu^2) of disks[0] = 0.0"),
]


@pytest.mark.parametrize("field, value, rule", OUT_OF_RANGE, ids=[f"{f}={v!r}" for f, v, _ in OUT_OF_RANGE])
def test_derived_property_out_of_float64_range(tmp_path, field, value, rule):
    err, message = load_error(tmp_path, mutated(field, value))
    check(err, message, field, value, "out of range: " + rule)


# --- speeds --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def small_rotor():
    return Rotor.from_dict(BASE)


@pytest.mark.parametrize(
    "kw",
    [
        {"rpm": [0.0, math.nan]},
        {"rpm": [math.inf]},
        {"omega": [-math.inf, 10.0]},
        {"omega": torch.tensor([[0.0, math.nan]])},  # (B, S)
    ],
    ids=["rpm_nan", "rpm_inf", "omega_-inf", "omega_BS_nan"],
)
def test_non_finite_speeds_are_refused(small_rotor, kw):
    refused = r"^(rpm|omega) = .*(nan|inf).*: (NaN \(not a number\) at index|speeds must be finite)"
    with pytest.raises(ValueError, match=refused):
        tr.solve(small_rotor, **kw)


def test_cli_refuses_a_nan_speed(tmp_path, capsys):
    from torchrotor.cli import main

    path = tmp_path / "rotor.toml"
    path.write_text(tomli_w.dumps(BASE))
    with pytest.raises(SystemExit) as e:  # refused by argparse, before the file is read
        main(["modes", str(path), "--rpm", "nan"])
    assert e.value.code == 2 and "'nan': expected a spin speed in rpm, finite and >= 0" in capsys.readouterr().err


def test_speeds_are_checked_before_any_work(small_rotor, monkeypatch):
    front_door = importlib.import_module("torchrotor.analyses.modal")  # where solve() discretises

    def no_assembly(*args, **kwargs):
        raise AssertionError("assembled before the speeds were checked")

    monkeypatch.setattr(front_door, "discretise", no_assembly)
    with pytest.raises(ValueError, match=r"rpm = \[nan\]: NaN \(not a number\) at index 0"):
        tr.solve(small_rotor, rpm=[math.nan])
    with pytest.raises(ValueError, match=r"rpm = \[0\.0, -3000\.0\]: speeds must not be negative, got -3000 rpm"):
        tr.solve(small_rotor, rpm=[0.0, -3000.0])
    with pytest.raises(
        ValueError,
        match=r"speed 1e\+30 rpm: .* would strain by rho \(Omega r\)\^2 / E = .* outside the small-strain model",
    ):
        tr.solve(small_rotor, rpm=[0.0, 1e30])


@pytest.mark.parametrize("field, value", [("bending", 401), ("shear", 401), ("disk", 41), ("elements_per_span", 65)])
def test_basis_sizes_have_an_upper_bound(field, value):
    from torchrotor import Basis, RotorValidationError

    with pytest.raises(RotorValidationError, match=rf"{field} = {value}: must be at most"):
        Basis(**{field: value})


def test_bounded_is_the_one_rule_for_numbers_with_a_floor():
    """validation.bounded (API arguments and CLI flags alike): finite, above a floor, named."""
    from torchrotor.validation import bounded

    assert bounded(np.float32(2.5), "x", 0.0) == 2.5
    assert bounded(3, "x") == 3.0
    with pytest.raises(ValueError, match=r"x = 0\.0: must be finite and > 0"):
        bounded(0.0, "x", 0.0, strict=True)
    with pytest.raises(ValueError, match=r"x = -1: must be finite and >= 0"):
        bounded(-1, "x", 0.0)
    with pytest.raises(ValueError, match=r"x = inf: must be finite"):
        bounded(float("inf"), "x")
    with pytest.raises(ValueError, match="must be a number"):
        bounded(True, "x")
