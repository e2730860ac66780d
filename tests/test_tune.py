"""Inverse design (issue 14, item 3): the tuner clears the operating band by the margin with the
smallest change, says when the bounds do not allow it, and refuses bad input by name."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import PAPER_ROTOR

import torchrotor as tr
from torchrotor.analyses.critical_speeds import required_separation_percent
from torchrotor.analyses.tune import required_margins, tune

BAND = (1050.0, 1110.0)  # the paper rotor's B2 (1122 rpm) is 1.1 % above it


def test_a_tune_clears_the_band_by_exactly_the_margin_with_the_smallest_change():
    """bearings[2].k moves B2 (1X) up until it is 2 % above the band, not further: verified by a
    fresh sweep, the active critical sits on its margin (1e-4) and every other one clears it."""
    rotor = tr.Rotor.from_toml(PAPER_ROTOR)
    result = tune(rotor, {"bearings[2].k": (2e9, 6e9)}, BAND, margin=0.02)
    assert result.success, result.message
    margins = [m.margin_percent for m in result.margins_after]
    assert all(m >= 2.0 - 1e-6 for m in margins) and not any(m.inside_range for m in result.margins_after)
    assert min(margins) == pytest.approx(2.0, abs=1e-4)  # the smallest change: on the margin
    (change,) = result.changes()
    assert change["before"] == 3e9 and 3e9 < change["after"] < 6e9
    assert result.rotor.get("bearings[2].k") == pytest.approx(change["after"])


def test_a_tune_that_the_bounds_do_not_allow_says_which_critical_blocks_it():
    rotor = tr.Rotor.from_toml(PAPER_ROTOR)
    result = tune(rotor, {"bearings[2].k": (2.9e9, 3.1e9)}, BAND, margin=0.02)
    assert not result.success
    assert "no design within the bounds" in result.message and "B2" in result.message
    assert result.values[0] == pytest.approx(3.1e9)  # it went as far as the bounds allow


def test_api684_margins_are_the_standards():
    """API 684: no margin below AF 2.5; else 17 (1 - 1/(AF - 1.5)) % below and 10 % more above."""
    assert required_separation_percent(2.0) == (0.0, 0.0)
    below, above = required_separation_percent(10.0)
    assert below == pytest.approx(17 * (1 - 1 / 8.5)) and above == pytest.approx(10 + below)
    c = tr.campbell(tr.Rotor.from_toml(PAPER_ROTOR), np.linspace(0, 1500, 16)).critical_speeds()[0]
    assert required_margins(c, "API684") == pytest.approx(
        tuple(v / 100 for v in required_separation_percent(c.amplification_factor))
    )


@pytest.mark.parametrize(
    "vary, band, margin, says",
    [
        ({"bearings[2].k": (6e9, 2e9)}, BAND, 0.02, "need LOW < HIGH"),
        ({"bearings[2].k": (2e9, 2e9)}, BAND, 0.02, "need LOW < HIGH"),
        ({"bearings[9].k": (2e9, 6e9)}, BAND, 0.02, r"bearings\[9\]"),
        ({"bearings[2].k": (-1.0, 6e9)}, BAND, 0.02, r"bearings\[2\].k"),
        ({"bearings[2].k": (2e9, 6e9)}, (1110.0, 1050.0), 0.02, "operating_rpm"),
        ({"bearings[2].k": (2e9, 6e9)}, BAND, 1.5, "margin"),
        ({"bearings[2].k": (2e9, 6e9)}, BAND, "API", "margin"),
    ],
)
def test_bad_input_is_refused_by_name_before_any_work(vary, band, margin, says):
    with pytest.raises(ValueError, match=says):
        tune(tr.Rotor.from_toml(PAPER_ROTOR), vary, band, margin=margin)


def test_cli_tune_writes_the_tuned_rotor_and_its_figure(tmp_path):
    """`torchrotor tune` as a console script: the tuned rotor file reads back with the new
    value, the before/after figure is written, --json is strict JSON; exit 1 when the bounds
    do not allow the margin, 2 for a bad --vary."""
    exe = Path(sys.executable).parent / "torchrotor"
    out = tmp_path / "tuned"  # --out is a folder: tuned.toml and its figure go in it
    argv = [exe, "tune", PAPER_ROTOR, "--vary", "bearings[2].k=2e9:6e9", "--operating", "1050:1110", "--margin", "2%"]
    ok = subprocess.run([*argv, "--out", out, "--json"], capture_output=True, text=True, timeout=300)
    assert ok.returncode == 0, ok.stderr
    report = json.loads(ok.stdout, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    assert report["files"] == [str(out / "tuned.toml"), str(out / "tuned_campbell.png")]
    assert report["success"] and (out / "tuned_campbell.png").stat().st_size > 10_000
    assert tr.Rotor.from_toml(out / "tuned.toml").get("bearings[2].k") == pytest.approx(report["changes"][0]["after"])
    old = subprocess.run([*argv, "--out", tmp_path / "tuned.toml"], capture_output=True, text=True, timeout=300)
    assert old.returncode == 2 and "--out" in old.stderr and "a folder" in old.stderr
    tight = [exe, "tune", PAPER_ROTOR, "--vary", "bearings[2].k=2.9e9:3.1e9", "--operating", "1050:1110"]
    blocked = subprocess.run([*tight, "--margin", "2%", "--out", out], capture_output=True, text=True, timeout=300)
    assert blocked.returncode == 1 and "no design within the bounds" in blocked.stdout
    bad = subprocess.run(
        [exe, "tune", PAPER_ROTOR, "--vary", "bearings[2].k", "--operating", "1050:1110"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert bad.returncode == 2 and "--vary" in bad.stderr and "Traceback" not in bad.stderr


# --- the surrogate's first pass (issue 14, item 3: --surrogate) ---------------------------------


def _space_design():
    """The shipped surrogate and its base design (all four bearings at one k), with a band 3 %
    around that design's lowest 1X critical speed."""
    from surrogate import Surrogate

    s = Surrogate.load()
    rotor = s.space.rotor_at(np.array([s.defaults[q.name] for q in s.space.parameters]), as_solved=False)
    first = tr.campbell(rotor, np.linspace(0, 3600, 25)).critical_speeds((1.0,))[0].rpm
    return s, rotor, (0.97 * first, 1.03 * first)


def test_the_surrogate_first_pass_starts_the_exact_search_at_a_design_that_clears_the_band():
    from surrogate.tune import first_pass

    s, rotor, band = _space_design()
    vary = {"bearings[each].k": (1.0e9, 5.0e9)}  # each bearing on its own
    fp = first_pass(s, rotor, vary, band, margin=0.05, candidates=512)
    assert fp.feasible > 0 and fp.slack >= 0 and len(fp.values) == 4 and len(set(fp.values.values())) == 1
    result = tune(rotor, vary, band, margin=0.05, initial=fp.values)
    assert result.success, result.message  # verified by the exact solver's fresh sweep
    assert all(m.margin_percent >= 5.0 - 1e-6 for m in result.margins_after)
    # the exact search starts at the surrogate's (tied) design and ends at a smaller change: it
    # moves the four bearings apart, which the surrogate's space cannot
    change = lambda values: sum(((v - p) / p) ** 2 for v, p in zip(values, result.start_values))  # noqa: E731
    assert change(result.values) <= change([fp.values[p] for p in result.paths]) + 1e-9


def test_the_surrogate_first_pass_refuses_what_the_surrogate_cannot_answer():
    from surrogate.tune import first_pass

    s, rotor, band = _space_design()
    with pytest.raises(ValueError, match=r"ties bearings\[2\]\.k to bearing_k"):
        first_pass(s, rotor, {"bearings[2].k": (1e9, 5e9)}, band, margin=0.05)
    with pytest.raises(ValueError, match=r"sections\[0\]\.outer_radius is not a design number"):
        first_pass(s, rotor, {"sections[0].outer_radius": (0.3, 0.4)}, band, margin=0.05)
    paper = tr.Rotor.from_toml(PAPER_ROTOR)  # bearings 2e9, 2e9, 3e9, 3e9: not one tied k
    with pytest.raises(ValueError, match="differ: the surrogate ties them"):
        first_pass(s, paper, {"bearings[*].k": (1e9, 5e9)}, band, margin=0.05)
    other = rotor.with_values({"sections[0].outer_radius": 0.99 * rotor.get("sections[0].outer_radius")})
    with pytest.raises(ValueError, match="not a design of the surrogate's space"):
        first_pass(s, other, {"bearings[*].k": (1e9, 5e9)}, band, margin=0.05)
    with pytest.raises(ValueError, match="miss the surrogate's range"):
        first_pass(s, rotor, {"bearings[*].k": (6e9, 8e9)}, band, margin=0.05)
    with pytest.raises(ValueError, match=r"initial\['bearings\[0\]\.c'\]: not one of the varied numbers"):
        tune(rotor, {"bearings[*].k": (1e9, 5e9)}, band, margin=0.05, initial={"bearings[0].c": 1.0})
    with pytest.raises(tr.RotorValidationError, match=r"bearings\[\*\]\.k = .*these differ.*bearings\[each\]\.k"):
        tune(paper, {"bearings[*].k": (1e9, 5e9)}, band, margin=0.05)  # one tied k, but the bearings differ


def test_cli_tune_with_the_shipped_surrogate_reports_its_first_pass(tmp_path):
    _, rotor, band = _space_design()
    rotor.to_toml(tmp_path / "design.toml")
    exe = Path(sys.executable).parent / "torchrotor"
    argv = [exe, "tune", tmp_path / "design.toml", "--vary", "bearings[*].k=1e9:5e9", "--margin", "5%"]
    argv += ["--operating", f"{band[0]:.1f}:{band[1]:.1f}", "--out", tmp_path / "tuned", "--surrogate"]
    shown = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    assert shown.returncode == 0, shown.stderr  # 0: the verified margins hold
    first = re.search(r"surrogate first pass: (\d+) of (\d+) candidate designs clear the band", shown.stdout)
    assert first and int(first[1]) > 0, shown.stdout
    assert "every critical speed clears" in shown.stdout
    # bearings[*].k is one tied number: one change, and the four bearings stay equal
    (change,) = [line.split() for line in shown.stdout.splitlines() if line.startswith("bearings")]
    assert change[0] == "bearings[*].k"
    tuned = tr.Rotor.from_toml(tmp_path / "tuned" / "tuned.toml").get("bearings[*].k")
    assert len(set(tuned)) == 1 and tuned[0] == pytest.approx(float(change[2]), rel=1e-5)  # printed to 6 digits
    refused = subprocess.run([*argv[:4], "bearings[2].k=1e9:5e9", *argv[5:]], capture_output=True, text=True)
    assert refused.returncode == 2 and "ties bearings[2].k to bearing_k" in refused.stderr
