"""One convention on every command and in the API (issue 24, items 5 and 8): entries count from
0, '[*]' is one tied number and '[each]' each entry on its own, --rpm takes the same three forms
wherever several speeds make sense, --out is a folder (default out/<command>), whatif lists its
design numbers and refuses a design number set twice."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import pytest

import torchrotor as tr
from torchrotor.cli.common import speed, speed_list
from torchrotor.cli.parser import build_parser

ROOT = Path(__file__).resolve().parents[1]
ROTOR = ROOT / "data" / "turbine_generator.toml"
TORCHROTOR = Path(sys.executable).parent / "torchrotor"
#: the commands that use several speeds; every other --rpm is one speed
SEVERAL_SPEEDS = {"campbell", "response", "sensitivities", "static", "whatif"}


def _run(*argv, cwd: Path, timeout: int = 300) -> subprocess.CompletedProcess:
    return subprocess.run([TORCHROTOR, *map(str, argv)], cwd=cwd, capture_output=True, text=True, timeout=timeout)


def _files(root: Path) -> set[str]:
    return {p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file()}


def test_entries_count_from_zero_in_the_strain_energy_parts(paper_rotor):
    modes = tr.solve(paper_rotor, rpm=[0.0]).lowest(2)
    assert modes.part_names == ["shaft_bending", "shaft_shear", "bearings", "disk_0", "disk_1", "disk_2", "disk_3"]


def test_star_is_one_value_on_every_entry_and_each_one_value_per_entry(paper_rotor):
    assert paper_rotor.get("bearings[*].k") == paper_rotor.get("bearings[each].k") == (2e9, 2e9, 3e9, 3e9)
    assert paper_rotor.with_values({"bearings[*].k": 2.5e9}).get("bearings[each].k") == (2.5e9,) * 4
    each = paper_rotor.with_values({"bearings[each].k": [1e9, 2e9, 3e9, 4e9]})
    assert each.get("bearings[*].k") == (1e9, 2e9, 3e9, 4e9)
    with pytest.raises(tr.RotorValidationError, match=r"bearings\[each\]\.k = 2500000000.0: \[each\] takes"):
        paper_rotor.with_values({"bearings[each].k": 2.5e9})
    with pytest.raises(tr.RotorValidationError, match=r"one value per entry \(4\)"):
        paper_rotor.with_values({"bearings[each].k": [1e9, 2e9]})


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    return next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices


def test_every_command_that_uses_several_speeds_takes_one_a_list_and_a_range():
    several = set()
    for name, p in _subcommands().items():
        rpm = next((a for a in p._actions if "--rpm" in a.option_strings), None)
        if rpm is not None and rpm.type is not speed:
            assert rpm.type is speed_list, name
            several.add(name)
    assert several == SEVERAL_SPEEDS
    needs = {"response": ["--unbalance", "disk=0,me=1e-3"], "sensitivities": ["--paths", "bearings[0].k"]}
    for name in sorted(SEVERAL_SPEEDS):
        head = [name] if name == "whatif" else [name, str(ROTOR)]
        for form, want in (("3000", [3000.0]), ("0,1500,3000", [0, 1500, 3000]), ("0:3000:4", [0, 1000, 2000, 3000])):
            args = build_parser().parse_args([*head, *needs.get(name, []), "--rpm", form])
            assert args.rpm == pytest.approx(want), (name, form)


def test_the_speed_forms_run_as_console_scripts_and_a_bad_one_is_named(tmp_path):
    one = _run(
        "sensitivities", ROTOR, "--paths", "disks[0].thickness", "--rpm", "3000", "-n", "2", "--json", cwd=tmp_path
    )
    assert one.returncode == 0, one.stderr
    ranged = _run("whatif", "--rpm", "0:3600:3", "--json", cwd=tmp_path)
    assert ranged.returncode == 0 and '"rpm": [\n  0.0,\n  1800.0,\n  3600.0\n ]' in ranged.stdout, ranged.stderr
    bad = _run("response", ROTOR, "--unbalance", "disk=0,me=1e-3", "--rpm", "0:3000:1", cwd=tmp_path)
    assert bad.returncode == 2 and "--rpm '0:3000:1'" in bad.stderr and "Traceback" not in bad.stderr
    assert _files(tmp_path) == set()  # --json and no --out: nothing written


def test_defaults_write_under_out_and_nowhere_else(tmp_path):
    """No command writes into the current folder itself by default: each into out/<command>."""
    ucs = _run("ucs", ROTOR, "--stiffness", "1e8:1e10:3", "-n", "2", cwd=tmp_path)
    assert ucs.returncode == 0, ucs.stderr
    what = _run("whatif", "--rpm", "0,3600", cwd=tmp_path)
    assert what.returncode == 0, what.stderr
    assert _files(tmp_path) == {
        "out/ucs/ucs.csv",
        "out/ucs/ucs.png",
        "out/whatif/campbell.png",
        "out/whatif/whatif.csv",
    }
    helped = _run("ucs", "--help", cwd=tmp_path)
    assert "default out/ucs" in helped.stdout


def test_a_design_number_or_a_varied_path_given_twice_is_refused(tmp_path):
    sets = ["--set", "bearing_k=2e9", "--set", "disk_thickness=0.2", "--set", "bearing_k=3e9"]
    twice = _run("whatif", *sets, cwd=tmp_path)
    assert twice.returncode == 2 and "Traceback" not in twice.stderr
    assert twice.stderr.strip() == (
        "torchrotor: --set bearing_k: given twice (2e+09 and 3e+09); set each design number once"
    )
    assert _files(tmp_path) == set()
    vary = ["--vary", "bearings[2].k=2e9:6e9", "--vary", "bearings[2].k=2e9:5e9", "--operating", "1050:1110"]
    tune = _run("tune", ROTOR, *vary, cwd=tmp_path)
    assert tune.returncode == 2
    assert tune.stderr.strip() == "torchrotor: --vary bearings[2].k: given twice; vary each path once"
    assert _files(tmp_path) == set()


def test_whatif_help_lists_the_design_numbers_with_their_ranges_without_the_extras(tmp_path):
    """The ranges come from the shipped surrogate's file, read with torch alone: blocked extras
    (pyarrow, lightning) do not stop --help."""
    from surrogate import Surrogate
    from surrogate.files import SHIPPED
    from torchrotor.cli import whatif_command

    assert Path(SHIPPED).parts[-2:] == whatif_command.SHIPPED
    space = Surrogate.load().space
    block = "import sys; sys.modules.update(pyarrow=None, lightning=None); from torchrotor.cli import main; main()"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    shown = subprocess.run(
        [sys.executable, "-c", block, "whatif", "--help"], cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert shown.returncode == 0, shown.stderr
    lines = {line.split()[0]: line.split()[1:] for line in shown.stdout.splitlines() if line.startswith("  ")}
    for q in space.parameters:
        low, _, high = lines[q.name][:3]
        assert (float(low), float(high)) == (q.low, q.high), q.name
        assert ", ".join(q.paths) in " ".join(lines[q.name])
