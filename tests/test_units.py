"""Speed and frequency units (torchrotor/units.py): the conversions against hand values, the
kind of number kept, and written once (no other module of the package converts inline)."""

import io
import math
import re
import tokenize
from pathlib import Path

import numpy as np
import pytest
import torch

from torchrotor import units

ROOT = Path(__file__).resolve().parents[1]


def test_conversions_against_hand_values():
    # 3000 rpm = 50 rev/s = 100 pi rad/s
    assert units.rpm_to_rad_s(3000.0) == pytest.approx(100 * math.pi, rel=1e-15)
    assert units.rpm_to_hz(3000.0) == pytest.approx(50.0, rel=1e-15)
    assert units.rad_s_to_hz(100 * math.pi) == pytest.approx(50.0, rel=1e-15)
    assert units.hz_to_rad_s(50.0) == pytest.approx(100 * math.pi, rel=1e-15)
    assert units.rad_s_to_rpm(100 * math.pi) == pytest.approx(3000.0, rel=1e-15)
    assert units.hz_to_rpm(50.0) == pytest.approx(3000.0, rel=1e-15)


def test_each_kind_of_number_stays_itself():
    t = units.rpm_to_rad_s(torch.tensor([0.0, 3000.0], dtype=torch.float64))
    a = units.rpm_to_hz(np.array([0.0, 3000.0]))
    assert isinstance(t, torch.Tensor) and t.dtype == torch.float64 and float(t[1]) == pytest.approx(100 * math.pi)
    assert isinstance(a, np.ndarray) and a.tolist() == pytest.approx([0.0, 50.0])


#: an inline rpm <-> rad/s <-> Hz conversion: x / 60, x * 60, 60 / x, 2 pi written out
INLINE = re.compile(r"(?<![\w.])(?:(?<!\*)[/*]\s*60(?:\.0)?\b|60(?:\.0)?\s*[/*](?!\*)|2\s*\*\s*(?:math|np|torch)\.pi)")


def _code(path: Path) -> str:
    """The file's source with its strings and comments blanked (docstrings may say rpm / 60)."""
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(path.read_text()).readline):
        out.append(" " if tok.type in (tokenize.STRING, tokenize.COMMENT) else tok.string)
    return " ".join(out)


def test_the_conversions_are_written_once():
    found = [
        (str(p.relative_to(ROOT)), m.group(0))
        for folder in ("torchrotor", "surrogate")
        for p in sorted((ROOT / folder).rglob("*.py"))
        if p.name != "units.py"
        for m in INLINE.finditer(_code(p))
    ]
    assert found == [], found
