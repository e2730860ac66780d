"""Python edges of the public API: speeds refused by name at every entry that takes them, and the
surrogate's queries (no speeds, NaN, designs against speeds: paired or an outer product)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import torch

import torchrotor as tr

ROTOR = tr.Rotor.from_toml(Path(__file__).resolve().parents[1] / "data" / "turbine_generator.toml")

#: every public entry that takes speeds (tr.critical_speed_map takes stiffnesses, not speeds)
ENTRIES = {
    "solve": lambda rpm: tr.solve(ROTOR, rpm=rpm),
    "campbell": lambda rpm: tr.campbell(ROTOR, rpm=rpm),
    "stationary_modes": lambda rpm: tr.stationary_modes(ROTOR, rpm=rpm),
    "unbalance_response": lambda rpm: tr.unbalance_response(ROTOR, tr.Unbalance(disk=0, magnitude=1.0), rpm=rpm),
    "sensitivities": lambda rpm: tr.sensitivities(ROTOR, ["bearings[0].k"], rpm=rpm),
}
BAD = {
    "empty list": ([], r"^rpm = \[\]: no speeds given$"),
    "empty array": (np.array([]), r"^rpm = \[\]: no speeds given$"),
    "string": ("3000", r"^rpm = '3000': must be a number or numbers, not a string$"),
    "bool": (True, r"^rpm = True: must be a number or numbers, not a bool$"),
    "bool in a list": ([0, True], r"^rpm = \[0, True\]: must be a number or numbers, not a bool$"),
    "nan": ([0.0, math.nan], r"^rpm = \[0\.0, nan\]: NaN \(not a number\) at index 1$"),
    "inf": (math.inf, r"^rpm = inf: speeds must be finite \(rpm\)$"),
    # as typed, in rpm (not the rad/s it is solved in)
    "negative": ([0.0, -3000.0], r"^rpm = \[0\.0, -3000\.0\]: speeds must not be negative, got -3000 rpm \("),
    "negative tensor": (torch.tensor([-1500.0]), r"^rpm = \[-1500\.0\]: speeds must not be negative, got -1500 rpm"),
}


@pytest.mark.parametrize("bad", BAD)
@pytest.mark.parametrize("entry", ENTRIES)
def test_every_entry_refuses_bad_speeds_by_name(entry, bad):
    value, message = BAD[bad]
    with pytest.raises(ValueError, match=message):
        ENTRIES[entry](value)


def test_omega_is_refused_in_its_own_unit():
    with pytest.raises(ValueError, match=r"^omega = \[-1\.0\]: speeds must not be negative, got -1 rad/s"):
        tr.solve(ROTOR, rpm=None, omega=[-1.0])


def test_good_speeds_of_every_kind_still_solve():
    ref = tr.solve(ROTOR, rpm=[1500.0], vectors=False).shaft_view_hz
    for rpm in (1500, np.float32(1500.0), torch.tensor([1500.0]), np.array([1500], dtype=np.int64), range(1500, 1501)):
        got = tr.solve(ROTOR, rpm=rpm, vectors=False).shaft_view_hz
        assert got.shape == ref.shape and torch.allclose(got, ref, rtol=1e-12, atol=0), rpm


# --- the surrogate --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def s():
    from surrogate import Surrogate

    return Surrogate.load()


def test_surrogate_refuses_no_speeds_and_names_nan(s):
    with pytest.raises(ValueError, match=r"^rpm = \[\]: no speeds given$"):
        s.predict({"bearing_k": 2e9}, rpm=[])
    with pytest.raises(ValueError, match=r"^rpm = \[100\.0, nan\]: NaN \(not a number\) at index 1$"):
        s.predict({"bearing_k": 2e9}, rpm=[100.0, math.nan])
    with pytest.raises(ValueError, match=r"^bearing_k = \[2000000000\.0, nan\]: NaN \(not a number\) at index 1$"):
        s.predict({"bearing_k": [2e9, math.nan]}, rpm=100.0, outside="flag")  # never an answer, flagged or not
    table = torch.as_tensor(s.space.with_seed(1).sample(3))
    table[2, s.features.index("bearing_c")] = math.nan
    with pytest.raises(ValueError, match=r"^bearing_c = nan: NaN \(not a number\), in query \(2,\)$"):
        s.predict(table, rpm=100.0)


def test_designs_against_speeds_pair_or_make_an_outer_product_as_asked(s):
    k, rpm = torch.linspace(1.5e9, 4.5e9, 5), torch.linspace(100.0, 3500.0, 5)
    # both readings exist: refused, naming both
    with pytest.raises(
        ValueError, match=r"pass pairing='paired' \(design i at speed i, shape \(5,\)\) or pairing='outer'"
    ):
        s.predict({"bearing_k": k}, rpm=rpm)
    paired = s.predict({"bearing_k": k}, rpm=rpm, pairing="paired")
    outer = s.predict({"bearing_k": k}, rpm=rpm, pairing="outer")
    assert paired.pairing == "paired" and paired.frequencies_hz.shape == (5, 10)
    assert outer.pairing == "outer" and outer.frequencies_hz.shape == (5, 5, 10)
    # design i at speed i is the outer product's diagonal, and one design at one speed (to the
    # network's float32 rounding, which a batch's shape moves by ~1e-8)
    assert torch.allclose(paired.frequencies_hz, outer.frequencies_hz[range(5), range(5)], rtol=1e-6, atol=0)
    one = s.predict({"bearing_k": float(k[3])}, rpm=float(rpm[3])).frequencies_hz
    assert torch.allclose(paired.frequencies_hz[3], one, rtol=1e-6, atol=0)
    # one reading only: the outer product, said so
    grid = s.predict({"bearing_k": k}, rpm=rpm[:3])
    assert grid.pairing == "outer" and grid.frequencies_hz.shape == (5, 3, 10)
    with pytest.raises(ValueError, match=r"^pairing='paired': designs of shape \(5,\) and speeds of shape \(3,\)"):
        s.predict({"bearing_k": k}, rpm=rpm[:3], pairing="paired")
    # the same rules for a tensor of design numbers
    designs = torch.as_tensor(s.space.with_seed(1).sample(5))
    assert s.predict(designs, rpm=rpm, pairing="paired").frequencies_hz.shape == (5, 10)
    with pytest.raises(ValueError, match="pairing='paired'"):
        s.predict(designs, rpm=rpm)
    with pytest.raises(ValueError, match=r"^pairing = 'inner': must be 'outer', 'paired' or None"):
        s.predict(designs, rpm=rpm, pairing="inner")


def test_a_large_implicit_outer_product_is_refused(s, monkeypatch):
    import surrogate.query

    monkeypatch.setattr(surrogate.query, "OUTER_LIMIT", 12)  # 1e6 in use; small here to stay cheap
    k, rpm = torch.linspace(1.5e9, 4.5e9, 4), torch.linspace(100.0, 3500.0, 5)
    with pytest.raises(
        ValueError, match=r"^4 designs x 5 speeds make 20 queries \(more than 12\): pass pairing='outer'"
    ):
        s.predict({"bearing_k": k}, rpm=rpm)
    assert s.predict({"bearing_k": k}, rpm=rpm, pairing="outer").frequencies_hz.shape == (4, 5, 10)
