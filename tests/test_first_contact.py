"""What a new user meets first (issue 24, items 1-4 and 6), as a user meets it: the installed
console script in fresh subprocesses.

* `--help` of the top command and of every subcommand (walked from the parser, so a new command
  is covered when it is added) exits 0 with no traceback (the subcommands, and the bare-install
  commands below, run in one subprocess each, main() in turn: one start-up of torch);
* on a bare install (`pip install torchrotor`, no extras: tests/bare_install/sitecustomize.py
  makes the extras' modules fail to import) every solver command runs, and a command that needs an
  extra names it and exits 2;
* a bearing stiffness in N/m meant as GN/m is refused by name with the likely unit; accepted, modes
  the basis cannot resolve are no answers (exit 1) unless asked for;
* an unstable rotor says so in the header, its table and its JSON;
* Ctrl-C prints one line, not a traceback; tune prints each iteration in a log.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from console import run_in_one_process

from torchrotor.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
ROTOR = ROOT / "data" / "turbine_generator.toml"
SPACE = ROOT / "data" / "design_spaces" / "turbine_generator.toml"
COMPRESSOR = ROOT / "data" / "compressor.toml"
TORCHROTOR = Path(sys.executable).parent / "torchrotor"
BARE = Path(__file__).resolve().parent / "bare_install"
TIMEOUT_S = 600


def _env(bare: bool = False) -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{TORCHROTOR.parent}{os.pathsep}{env.get('PATH', '')}"
    env.pop("PYTHONPATH", None)
    if bare:
        env["PYTHONPATH"] = str(BARE)
    return env


def _run(argv, cwd: Path, bare: bool = False) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(TORCHROTOR), *map(str, argv)],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=_env(bare),
        timeout=TIMEOUT_S,
        stdin=subprocess.DEVNULL,
    )


def _say(proc) -> str:
    return f"exit {proc.returncode}\n--- stdout\n{proc.stdout[-3000:]}\n--- stderr\n{proc.stderr[-3000:]}"


def _commands() -> list[list[str]]:
    """Every command path of the parser: ['modes'], ..., ['dataset', 'info']."""
    import argparse

    def walk(parser, prefix):
        subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        if not subs:
            return [prefix]
        return [path for name, p in subs[0].choices.items() for path in walk(p, [*prefix, name])]

    return walk(build_parser(), [])


def _run_in_one_process(argvs: list[list], cwd: Path, bare: bool = False) -> list[subprocess.CompletedProcess]:
    return run_in_one_process(argvs, cwd, _env(bare), TIMEOUT_S)


def test_help_of_the_console_script(tmp_path):
    proc = _run(["--help"], tmp_path)
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, _say(proc)
    assert proc.stdout.startswith("usage: torchrotor") and "Start with: torchrotor modes" in proc.stdout


def test_help_of_every_command(tmp_path):
    """Every subcommand's --help (walked from the parser), on a bare install."""
    commands = _commands()
    assert len(commands) >= 13 and ["dataset", "info"] in commands
    for command, proc in zip(commands, _run_in_one_process([[*c, "--help"] for c in commands], tmp_path, bare=True)):
        assert proc.returncode == 0 and "Traceback" not in proc.stderr, (command, _say(proc))
        assert proc.stdout.startswith(f"usage: torchrotor {' '.join(command)}"), (command, _say(proc))


def _write(tmp: Path) -> dict[str, Path]:
    text = ROTOR.read_text()
    files = {
        "soft": tmp / "soft.toml",  # k = 2.5 N/m meant as 2.5e9
        "unstable": tmp / "unstable.toml",  # strong cross-coupling: every low mode grows at 3000 rpm
        "mm": tmp / "mm.toml",  # density in g/cm^3
        "onset": tmp / "onset.toml",  # cross-coupling growing with speed: stable at rest, unstable at 3000 rpm
    }
    assert text.count("k = 2.0e9") == 2 and text.count("k_cross = 0.0") == 4 and "density = 7700.0" in text
    files["soft"].write_text(text.replace("k = 2.0e9", "k = 2.5"))
    files["unstable"].write_text(text.replace("k_cross = 0.0", "k_cross = 1.5e9"))
    files["mm"].write_text(text.replace("density = 7700.0", "density = 7.7"))
    files["onset"].write_text(text.replace("k_cross = 0.0", "k_cross = [0.0, 1.5e9]\nrpm = [0.0, 3000.0]"))
    return files


def _cases(tmp: Path) -> dict[str, tuple[list, bool]]:
    r = ROTOR
    f = _write(tmp)
    return {
        # a bare install: every solver command, small
        "bare modes": (["modes", r, "--rpm", "3000", "-n", "3"], True),
        "bare tables": (["tables", r, "--json"], True),
        "bare campbell": (["campbell", r, "--rpm", "0:1000:3", "--out", tmp / "c", "--no-progress"], True),
        "bare shapes": (["shapes", r, "-n", "2", "--out", tmp / "s"], True),
        "bare compare": (["compare", r, "-n", "3"], True),
        "bare converge": (["converge", r, "--bending", "10", "--shear", "4", "--disk", "1", "-n", "3"], True),
        "bare response": (
            ["response", r, "--unbalance", "disk=1,me=0.01", "--rpm", "900:1100:5", "--out", tmp / "r"],
            True,
        ),
        "bare ucs": (["ucs", r, "--stiffness", "1e8:1e10:3", "-n", "2", "--out", tmp / "u"], True),
        "bare static": (["static", r, "--out", tmp / "st"], True),
        "bare sensitivities": (["sensitivities", r, "--paths", "disks[0].thickness", "-n", "2", "--rpm", "0"], True),
        "bare tune": (
            ["tune", r, "--vary", "disks[*].thickness=0.16:0.24", "--operating", "100:200", "--out", tmp / "t"],
            True,
        ),
        "bare stability": (["stability", COMPRESSOR, "--rpm", "9000", "--out", tmp / "lv"], True),
        "bare frf": (["frf", r, "--rpm", "3000", "--hz", "5:60:12", "--out", tmp / "f"], True),
        "bare runup": (
            ["runup", r, "--unbalance", "disk=1,me=0.01", "--speeds", "700:800", "--accel", "600", "--out", tmp / "ru"],
            True,
        ),
        "bare report": (["report", COMPRESSOR, "--operating", "6000:9000", "--out", tmp / "rp", "--no-progress"], True),
        "bare generate": (["generate", SPACE, "--samples", "1", "--out", tmp / "d"], True),
        "bare dataset info": (["dataset", "info", tmp], True),
        "bare whatif": (["whatif"], True),
        # unit mistakes, unresolved modes
        "soft bearing": (["modes", f["soft"], "--rpm", "3000"], False),
        "mm accepted": (["modes", f["mm"], "--rpm", "3000", "-n", "3", "--accept-unusual"], False),
        "mm accepted and allowed": (
            ["modes", f["mm"], "--rpm", "3000", "-n", "3", "--accept-unusual", "--allow-unresolved", "--json"],
            False,
        ),
        # stability
        "unstable": (["modes", f["unstable"], "--rpm", "3000", "-n", "5"], False),
        "unstable --json": (["modes", f["unstable"], "--rpm", "3000", "-n", "5", "--json"], False),
        "stable --json": (["modes", r, "--rpm", "3000", "-n", "5", "--json"], False),
        "onset": (["campbell", f["onset"], "--rpm", "0:3000:7", "--no-progress", "--out", tmp / "o"], False),
        "onset --json": (["campbell", f["onset"], "--rpm", "0:3000:7", "--no-progress", "--json"], False),
    }


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Each case's CompletedProcess: the bare-install commands in one process (the console script's
    main() in turn), the others each a console script of their own, two at a time."""
    tmp = tmp_path_factory.mktemp("first_contact")
    cases = _cases(tmp)
    bare = [name for name, (_, is_bare) in cases.items() if is_bare]
    with ThreadPoolExecutor(2) as pool:
        in_one = pool.submit(_run_in_one_process, [cases[n][0] for n in bare], tmp, True)
        alone = {n: pool.submit(_run, argv, tmp) for n, (argv, is_bare) in cases.items() if not is_bare}
        procs = {n: f.result() for n, f in alone.items()}
        procs.update(zip(bare, in_one.result()))
    return procs


@pytest.mark.parametrize(
    "name",
    [
        "modes",
        "tables",
        "campbell",
        "shapes",
        "compare",
        "converge",
        "response",
        "ucs",
        "static",
        "sensitivities",
        "tune",
        "stability",
        "frf",
        "runup",
        "report",
    ],
)
def test_every_solver_command_runs_on_a_bare_install(results, name):
    proc = results[f"bare {name}"]
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, _say(proc)


@pytest.mark.parametrize(
    "name, extra", [("generate", "datasets"), ("dataset info", "datasets"), ("whatif", "surrogate")]
)
def test_a_command_that_needs_an_extra_names_it(results, name, extra):
    proc = results[f"bare {name}"]
    assert proc.returncode == 2, _say(proc)
    (line,) = proc.stderr.strip().splitlines()
    assert line.startswith(f'torchrotor: {name} needs the [{extra}] extra: pip install "torchrotor[{extra}]"')


def test_a_bearing_stiffness_in_the_wrong_unit_is_refused_by_name(results):
    proc = results["soft bearing"]
    assert proc.returncode == 2 and not proc.stdout, _say(proc)
    (line,) = proc.stderr.strip().splitlines()
    assert "soft.toml: bearings[0].k = 2.5 N/m: 3e-08 of the shaft's bending stiffness scale" in line
    assert "GN/m?" in line and "--accept-unusual" in line


def test_modes_the_basis_does_not_resolve_are_no_answers(results):
    """g/cm^3 accepted: 1000x lighter, the bearings' damping makes every low root overdamped, with an
    infinite error estimate.  They are not printed as numbers and the exit status is 1; asked for,
    they are printed, marked, exit 0, and the JSON says resolved: false."""
    proc = results["mm accepted"]
    assert proc.returncode == 1, _say(proc)
    rows = [line for line in proc.stdout.splitlines() if line[:4].strip().isdigit()]
    assert len(rows) == 3 and all("not resolved by the basis (error estimate inf): no answer" in r for r in rows)
    assert "0.0000" not in proc.stdout
    assert "modes 1, 2, 3 are beyond what the basis resolves" in proc.stderr and "--allow-unresolved" in proc.stderr
    asked = results["mm accepted and allowed"]
    assert asked.returncode == 0, _say(asked)
    out = json.loads(asked.stdout)
    assert out["resolved"] is False and [m["resolved"] for m in out["modes"]] == [False] * 3


def test_an_unstable_rotor_says_so(results):
    proc = results["unstable"]
    assert proc.returncode == 0, _say(proc)
    header = proc.stdout.splitlines()[0]
    assert header == "turbine_generator: 3000 rpm: UNSTABLE (modes 1, 2, 3, 4, 5)", header
    rows = [line for line in proc.stdout.splitlines() if line[:4].strip().isdigit()]
    assert len(rows) == 5 and all(r.endswith("UNSTABLE") for r in rows)
    for r in rows:  # the marked modes are those with negative damping
        assert float(r.split()[6]) < 0
    out = json.loads(results["unstable --json"].stdout)
    assert out["stable"] is False and all(m["stable"] is False and m["damping_ratio"] < 0 for m in out["modes"])
    calm = json.loads(results["stable --json"].stdout)
    assert calm["stable"] is True and all(m["stable"] and m["damping_ratio"] > 0 for m in calm["modes"])


def test_tune_prints_each_iteration_in_a_log(results):
    proc = results["bare tune"]
    lines = [line for line in proc.stderr.splitlines() if line.startswith("tune: iteration ")]
    assert lines and lines[0].endswith("change 0.0000 % (normalised)"), _say(proc)


@pytest.mark.parametrize(
    "name, argv, says",
    [
        ("campbell", ["campbell", ROTOR, "--rpm", "0:3000:4001", "--no-progress"], "nothing was written"),
        (
            "generate",
            ["generate", SPACE, "--samples", "64", "--shard-size", "1", "--no-progress"],
            "run the same command",
        ),
    ],
)
def test_ctrl_c_prints_one_line(tmp_path, name, argv, says):
    if name == "generate":
        argv = [*argv, "--out", tmp_path / "d"]
    proc = subprocess.Popen(
        [str(TORCHROTOR), *map(str, argv)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
        env=_env(),
        stdin=subprocess.DEVNULL,
        # as from a terminal: a suite started in the background (`&`) ignores SIGINT, and its
        # children would inherit that and never see the Ctrl-C sent below
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    time.sleep(10)  # past the imports, inside the work
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=TIMEOUT_S)
    assert proc.returncode == 130, f"exit {proc.returncode}\n{err}"
    assert "Traceback" not in err, err
    (line,) = [x for x in err.strip().splitlines() if "interrupted" in x]
    assert line.startswith(f"torchrotor {name}: interrupted; ") and says in line


def test_campbell_prints_the_onset_of_instability(results, tmp_path):
    """Between the sweep's last stable and first unstable speed, refined: the least damped mode of
    a fresh solve there has zero damping (1e-8)."""
    import numpy as np

    import torchrotor as tr

    onset = json.loads(results["onset --json"].stdout)["instability_onset_rpm"]
    assert 0 < onset < 500, onset  # the sweep's first unstable point is 500 rpm
    assert f"UNSTABLE from {onset:g} rpm" in results["onset"].stdout.splitlines(), _say(results["onset"])
    rotor = tr.Rotor.from_toml(_write(tmp_path)["onset"])
    zeta = tr.solve(rotor, rpm=[onset - 1.0, onset, onset + 1.0]).damping_ratio[0].min(-1).values.numpy()
    assert abs(zeta[1]) < 1e-8 and zeta[0] > 1e-6 and zeta[2] < -1e-6, zeta
    assert np.isfinite(zeta).all()
