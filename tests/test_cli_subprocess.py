"""The `torchrotor` console script as a user runs it: real subprocesses of the installed script.

The other CLI tests call `main()` inside the pytest process, which shares that process' state
(torch's default dtype and thread settings, matplotlib, imported modules) with every other test.
Here each command is a fresh process of `.venv/bin/torchrotor` (the script next to
sys.executable; the refusals of bad input, which stop before any work, share one fresh process
that calls the script's main() for each: tests/console.py), started in tmp_path, on the shipped
rotor `data/turbine_generator.toml` and design space, with small parameters:

* every subcommand (modes, tables, campbell, shapes, converge, compare, generate, dataset info)
  exits 0, writes its files where `--out` says, and its `--json` output is strict JSON
  (`json.loads` that refuses NaN and Infinity, which are not JSON);
* for each subcommand a bad flag and a bad file exit with status 2 and a one-line message on
  stderr, no traceback.

The cases (`_cases`) are independent processes, so one fixture runs them a few at a time; each
test then checks one of them.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from console import run_in_one_process

ROOT = Path(__file__).resolve().parents[1]
ROTOR = ROOT / "data" / "turbine_generator.toml"
SPACE = ROOT / "data" / "design_spaces" / "turbine_generator.toml"
BIN = Path(sys.executable).parent  # the venv's bin (not resolved: the venv's python is a link)
TORCHROTOR = BIN / "torchrotor"
TIMEOUT_S = 600


def strict_json(text: str):
    """json.loads that refuses NaN, Infinity and -Infinity (Python's json accepts them by default)."""

    def refuse(constant):
        raise ValueError(f"{constant} is not JSON")

    return json.loads(text, parse_constant=refuse)


def _environment() -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    env.pop("PYTHONPATH", None)
    return env


def _bad_files(tmp: Path) -> dict[str, str]:
    """Paths of a rotor file with a misspelt key, a design space with low > high and a dataset
    folder whose manifest is cut short (written by _write_bad_files)."""
    return {
        k: str(tmp / v)
        for k, v in (
            ("rotor", "bad_rotor.toml"),
            ("space", "bad_space.toml"),
            ("garbled", "garbled_dataset"),
            ("gpa", "gpa_rotor.toml"),
            ("other", "other_rotor.toml"),
            ("anisotropic", "anisotropic_rotor.toml"),
        )
    }


def _write_bad_files(tmp: Path) -> None:
    bad = {k: Path(v) for k, v in _bad_files(tmp).items()}
    text = ROTOR.read_text()
    assert "outer_radius = " in text
    bad["rotor"].write_text(text.replace("outer_radius = ", "outer_raduis = ", 1))
    space_text = SPACE.read_text().replace('base = "../turbine_generator.toml"', f"base = {json.dumps(str(ROTOR))}")
    assert "high = 1.925" in space_text and str(ROTOR) in space_text
    bad["space"].write_text(space_text.replace("high = 1.925", "high = 1.0", 1))
    bad["garbled"].mkdir()
    (bad["garbled"] / "_manifest.json").write_text('{"format": ')
    # Young's modulus in GPa: a valid rotor that warns (issue 12, item 5)
    assert "youngs_modulus = 19.0e10" in text
    bad["gpa"].write_text(text.replace("youngs_modulus = 19.0e10", "youngs_modulus = 190.0", 1))
    # a valid rotor that is not the paper's (softer bearings): `tables` has no paper numbers for it
    assert "k = 2.0e9" in text
    bad["other"].write_text(text.replace("k = 2.0e9", "k = 1.0e9"))
    # a valid rotor on anisotropic bearings (k_yy = 1.5 k_xx): swept in the stationary real form
    bad["anisotropic"].write_text(text.replace("k = 2.0e9", "k = 2.0e9\nk_yy = 3.0e9"))


def _cases(tmp: Path) -> dict[str, dict]:
    """name -> argv (after `torchrotor`), the expected exit status and what stderr must say."""
    r = str(ROTOR)
    bad = _bad_files(tmp)
    ok = lambda *argv: {"argv": list(argv), "rc": 0}  # noqa: E731
    fail = lambda says, *argv: {"argv": list(argv), "rc": 2, "says": says}  # noqa: E731
    return {
        # what works
        "modes --json": ok("modes", r, "--rpm", "3000", "-n", "5", "--whirl", "both", "--json"),
        "tables --json": ok("tables", r, "--json"),
        "campbell --json": ok(
            "campbell",
            r,
            "--rpm",
            "0:1000:2",
            "--operating",
            "2850:3150",
            "--format",
            "svg",
            "--out",
            str(tmp / "campbell"),
            "--no-progress",
            "--json",
        ),
        "campbell anisotropic --json": ok("campbell", bad["anisotropic"], "--rpm", "0:1000:11", "--json"),
        "shapes --json": ok("shapes", r, "-n", "3", "--out", str(tmp / "shapes"), "--json"),
        "converge --json": ok("converge", r, "--bending", "10,12", "--shear", "4", "--disk", "1", "-n", "5", "--json"),
        "compare --json": ok("compare", r, "-n", "5", "--json"),
        "response --json": ok(
            "response",
            r,
            "--unbalance",
            "disk=1,me=0.01",
            "--unbalance",
            "x=15,me=0.02,phase=90",
            "--rpm",
            "800:1200:41",
            "--stations",
            "4.399,12.151",
            "--operating",
            "2850:3150",
            "--out",
            str(tmp / "response"),
            "--json",
        ),
        "ucs --json": ok("ucs", r, "--stiffness", "1e8:1e11:7", "-n", "3", "--out", str(tmp / "ucs"), "--json"),
        "response unbalance off the shaft": fail(
            "unbalance position = 30.0 m: off the shaft", "response", r, "--unbalance", "x=30,me=0.01"
        ),
        "response bad --unbalance": fail(
            "--unbalance 'disc=1,me=0.01'", "response", r, "--unbalance", "disc=1,me=0.01"
        ),
        "response without --unbalance": fail("--unbalance", "response", r),
        "ucs bad --stiffness": fail("--stiffness '1e9:1e8:5'", "ucs", r, "--stiffness", "1e9:1e8:5"),
        "ucs bad --bearings": fail("bearings = [7]: this rotor has bearings 0..3", "ucs", r, "--bearings", "7"),
        "generate --json": ok(
            "generate",
            str(SPACE),
            "--samples",
            "2",
            "--shard-size",
            "1",
            "--out",
            str(tmp / "dataset"),
            "--no-progress",
            "--json",
        ),
        "--version": ok("--version"),
        "campbell follows --operating": ok("campbell", r, "--operating", "400:800", "--no-progress", "--json"),
        "shapes --json alone": ok("shapes", r, "-n", "3", "--json"),
        "modes refuses GPa": fail(
            "gpa_rotor.toml: material.youngs_modulus = 190 Pa: softer than any structural material; it looks like GPa",
            "modes",
            bad["gpa"],
            "--rpm",
            "0",
            "-n",
            "2",
        ),
        "modes warns on GPa": ok(
            "modes", bad["gpa"], "--rpm", "0", "-n", "2", "--accept-unusual", "--allow-unresolved"
        ),
        "modes --cutoff-hz full": ok("modes", r, "--modes", "3", "--cutoff-hz", "full", "--json"),
        "tables on another rotor --json": ok("tables", bad["other"], "--no-progress", "--json"),
        # the shipped surrogate (issue 15)
        "whatif --json": ok(
            "whatif",
            "--set",
            "disk_thickness=0.22",
            "--set",
            "bearing_k=2.4e9",
            "--rpm",
            "0:3600:13",
            "--out",
            str(tmp / "whatif"),
            "--json",
        ),
        "whatif table": ok("whatif", "--set", "bearing_c=4e5", "--rpm", "0,1500,3000"),
        "whatif --outside": ok("whatif", "--set", "disk_thickness=0.3", "--outside", "--rpm", "0", "--json"),
        "whatif --verify": ok("whatif", "--rpm", "100,2900", "--verify", "1e-9", "--json"),
        "whatif bad flag": fail("--set 'disk_thickness': expected NAME=VALUE", "whatif", "--set", "disk_thickness"),
        "whatif unknown number": fail(
            "--set disk_thicknes: not a design number of this surrogate; known: rim_radius_outer",
            "whatif",
            "--set",
            "disk_thicknes=0.2",
        ),
        "whatif outside the domain": fail(
            "disk_thickness = 0.3 is outside the training range [0.16, 0.24]; --outside answers anyway",
            "whatif",
            "--set",
            "disk_thickness=0.3",
        ),
        "whatif bad file": fail("not a torchrotor surrogate file", "whatif", "--model", bad["rotor"]),
        # progress goes to stderr as plain lines when it is not a terminal (a log file, this pipe)
        "campbell progress in a log": ok("campbell", r, "--rpm", "0:1000:3", "--json"),
        "converge progress in a log": ok("converge", r, "--bending", "10", "--shear", "4", "--disk", "1", "-n", "3"),
        # a bad flag or value: argparse's message, one line
        "modes bad flag": fail("'-5': expected a spin speed in rpm", "modes", r, "--rpm", "-5"),
        "tables bad flag": fail("unrecognized arguments: -n 3", "tables", r, "-n", "3"),
        "campbell bad flag": fail(
            "--rpm '0:3000:1': expected one speed, a comma list or START:STOP:COUNT (COUNT >= 2)",
            "campbell",
            r,
            "--rpm",
            "0:3000:1",
            "--out",
            str(tmp / "never"),
        ),
        "shapes bad flag": fail("invalid choice: 'jpg'", "shapes", r, "--format", "jpg", "--out", str(tmp / "never")),
        "converge bad flag": fail("'10,x': expected a comma list of integers", "converge", r, "--bending", "10,x"),
        "compare bad flag": fail("'0': expected a positive integer", "compare", r, "-n", "0"),
        "generate bad flag": fail(
            "the following arguments are required: --samples", "generate", str(SPACE), "--out", str(tmp / "never")
        ),
        "dataset info bad flag": fail("unrecognized arguments: --fast", "dataset", "info", str(tmp), "--fast"),
        # a bad file: the validation message naming the file and the field
        "modes bad file": fail("sections[0].outer_raduis: unknown key", "modes", bad["rotor"]),
        "tables bad file": fail("sections[0].outer_raduis: unknown key", "tables", bad["rotor"]),
        "campbell bad file": fail(
            "sections[0].outer_raduis: unknown key", "campbell", bad["rotor"], "--out", str(tmp / "never")
        ),
        "shapes bad file": fail(
            "sections[0].outer_raduis: unknown key", "shapes", bad["rotor"], "--out", str(tmp / "never")
        ),
        "converge bad file": fail("sections[0].outer_raduis: unknown key", "converge", bad["rotor"]),
        "compare bad file": fail("sections[0].outer_raduis: unknown key", "compare", bad["rotor"]),
        "generate bad file": fail(
            "parameters[0].high = 1.0: must be > low (1.575)",
            "generate",
            bad["space"],
            "--samples",
            "2",
            "--out",
            str(tmp / "never"),
        ),
        "dataset info bad file": fail("_manifest.json: not a readable manifest", "dataset", "info", bad["garbled"]),
        "modes on a design-space file": fail("this is a design-space file", "modes", str(SPACE)),
        # refused before any solve, naming the flag
        "shapes unwritable --out": fail(
            f"--out {str(Path(bad['rotor']) / 'x')!r}: cannot make this folder",
            "shapes",
            r,
            "--out",
            str(Path(bad["rotor"]) / "x"),
        ),
    }


def _run(argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(
            [str(TORCHROTOR), *argv], cwd=cwd, env=_environment(), capture_output=True, text=True, timeout=TIMEOUT_S
        )
    except subprocess.TimeoutExpired as err:  # one case's failure, not the fixture's
        out = err.stdout.decode() if isinstance(err.stdout, bytes) else (err.stdout or "")
        return subprocess.CompletedProcess(err.cmd, -9, out, f"(the test killed it after {TIMEOUT_S} s)")


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("cli")


@pytest.fixture(scope="module")
def results(work) -> dict[str, tuple[dict, subprocess.CompletedProcess]]:
    """Every case of `_cases`, two processes at a time (the refusals all in one); `dataset info`
    after `generate`."""
    assert TORCHROTOR.exists(), f"{TORCHROTOR}: the console script is not installed next to {sys.executable}"
    _write_bad_files(work)
    cases = _cases(work)
    data = str(work / "dataset")
    after_generate = {"dataset info --json": {"argv": ["dataset", "info", data, "--verify", "--json"], "rc": 0}}
    # the refusals stop before any work: one process runs them all (tests/console.py)
    refused = [name for name, case in cases.items() if case["rc"] == 2]
    with ThreadPoolExecutor(max_workers=2) as pool:
        together = pool.submit(run_in_one_process, [cases[n]["argv"] for n in refused], work, _environment(), TIMEOUT_S)
        futures = {name: pool.submit(_run, case["argv"], work) for name, case in cases.items() if name not in refused}
        futures["generate --json"].result()
        futures.update({name: pool.submit(_run, case["argv"], work) for name, case in after_generate.items()})
        cases.update(after_generate)
        procs = {name: f.result() for name, f in futures.items()}
        procs.update(zip(refused, together.result()))
        return {name: (cases[name], procs[name]) for name in cases}


CASE_NAMES = [*_cases(Path("tmp")), "dataset info --json"]


def _report(name: str, proc: subprocess.CompletedProcess) -> str:
    return (
        f"torchrotor {name}: exit {proc.returncode}\n--- stdout ---\n{proc.stdout[-3000:]}"
        f"\n--- stderr ---\n{proc.stderr[-3000:]}"
    )


@pytest.mark.parametrize("name", CASE_NAMES)
def test_exit_status_and_stderr(results, name):
    case, proc = results[name]
    assert proc.returncode == case["rc"], _report(name, proc)
    assert "Traceback" not in proc.stderr, _report(name, proc)
    if case["rc"] == 2:
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1, _report(name, proc)
        assert lines[0].startswith("torchrotor"), _report(name, proc)
        assert case["says"] in lines[0], _report(name, proc)
        assert proc.stdout == "", _report(name, proc)


def test_the_default_speed_range_follows_the_operating_range(results, work):
    _, proc = results["campbell follows --operating"]
    out = strict_json(proc.stdout)
    assert len(out["rpm"]) == 31 and out["rpm"][0] == 0.0 and out["rpm"][-1] == 1000.0, _report("campbell", proc)
    # --json without --out writes nothing (the process runs in `work`)
    assert out["files"] == [] and not (work / "out" / "campbell").exists()


def test_shapes_json_without_out_writes_nothing(results, work):
    _, proc = results["shapes --json alone"]
    out = strict_json(proc.stdout)
    assert out["file"] is None and not (work / "out" / "shapes").exists(), _report("shapes", proc)
    assert [len(m["forward_hz"]) for m in out["models"]] == [3, 3]


def test_version(results):
    from torchrotor import __version__

    _, proc = results["--version"]
    assert proc.stdout.strip() == f"torchrotor {__version__}", _report("--version", proc)


def test_a_rotor_in_the_wrong_units_warns_on_one_line(results):
    """Refused by name unless accepted (modes refuses GPa); accepted, it solves (exit 0 with
    --allow-unresolved) and each warning is one line naming the file and the field."""
    _, proc = results["modes warns on GPa"]
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("torchrotor: warning: "), _report("GPa", proc)
    assert "gpa_rotor.toml: material.youngs_modulus = 190 Pa" in lines[0] and "GPa" in lines[0]


@pytest.mark.parametrize("name", [n for n in CASE_NAMES if n.endswith("--json")])
def test_json_output_is_strict_json(results, name):
    _, proc = results[name]
    assert proc.returncode == 0, _report(name, proc)
    strict_json(proc.stdout)


def test_modes_json(results):
    data = strict_json(results["modes --json"][1].stdout)
    assert data["rpm"] == 3000 and len(data["modes"]) == 5
    assert {m["whirl"] for m in data["modes"]} <= {"forward", "backward"}
    f = [abs(m["shaft_view_hz"]) for m in data["modes"]]
    assert f == sorted(f) and f[0] > 1.0


def test_tables_json(results):
    data = strict_json(results["tables --json"][1].stdout)
    for t in (1, 2, 3):
        rows = data[f"table_{t}"]
        assert rows and all(len(r["ours_hz"]) == len(r["paper_hz"]) == 15 for r in rows)


def test_tables_on_another_rotor_leave_the_paper_out(results):
    """The paper's numbers are for the paper's rotor: on another one they are null, and a note says why."""
    case, proc = results["tables on another rotor --json"]
    data = strict_json(proc.stdout)
    assert data["paper_rotor"] is False and strict_json(results["tables --json"][1].stdout)["paper_rotor"] is True
    assert all(r["paper_hz"] is None and len(r["ours_hz"]) == 15 for t in (1, 2, 3) for r in data[f"table_{t}"])
    assert "is not the paper's rotor" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_cutoff_full_solves_the_whole_basis(results):
    data = strict_json(results["modes --cutoff-hz full"][1].stdout)
    assert len(data["modes"]) == 3 and data["basis"]["reduced_to"] is None


@pytest.mark.parametrize(
    "name, line",
    [
        ("campbell progress in a log", "campbell: 3/3 speeds, "),
        ("converge progress in a log", "converge: 3/3 solves, "),
    ],
)
def test_progress_in_a_log_is_plain_lines(results, name, line):
    _, proc = results[name]
    lines = proc.stderr.strip().splitlines()
    assert lines and lines[-1].startswith(line) and lines[-1].endswith("s left"), _report(name, proc)
    assert not any("\r" in ln or "it/s" in ln for ln in lines), _report(name, proc)


def test_campbell_writes_its_files(results, work):
    data = strict_json(results["campbell --json"][1].stdout)
    out = work / "campbell"
    names = ["campbell.csv", "campbell_shaft.svg", "campbell_disk.svg", "critical_speeds.csv"]
    assert [Path(f).name for f in data["files"]] == names
    for name in names:
        assert (out / name).stat().st_size > 0, name
    for row in data["critical_speeds"]:
        assert {"margin_percent", "required_percent", "ok"} <= set(row)
    assert (out / "critical_speeds.csv").read_text().startswith("rpm,order,branch,whirl")


def test_campbell_of_anisotropic_supports_is_the_python_sweep(results, work):
    import numpy as np

    import torchrotor as tr

    _, proc = results["campbell anisotropic --json"]
    out = strict_json(proc.stdout)
    rotor = tr.Rotor.from_toml(_bad_files(work)["anisotropic"])
    assert rotor.bearings[0].anisotropic
    want = tr.campbell(rotor, np.linspace(0, 1000, 11)).critical_speeds()
    assert len(want) >= 2 and [r["branch"] for r in out["critical_speeds"]] == [c.branch for c in want]
    for row, c in zip(out["critical_speeds"], want):
        assert abs(row["rpm"] - c.rpm) < 1e-9 * c.rpm and row["whirl"] == c.whirl


def test_shapes_writes_its_figure(results, work):
    data = strict_json(results["shapes --json"][1].stdout)
    path = work / "shapes" / "shapes.png"
    assert Path(data["file"]) == path and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_converge_json(results):
    data = strict_json(results["converge --json"][1].stdout)
    assert [len(rows) for rows in data.values()] == [2, 1, 1]
    assert all(len(r["frequencies_hz"]) == 5 for rows in data.values() for r in rows)


def test_compare_json(results):
    rows = strict_json(results["compare --json"][1].stdout)["modes"]
    assert len(rows) == 5 and all(r["elastic_hz"] > 0 for r in rows)


def test_generate_writes_the_dataset(results, work):
    data = strict_json(results["generate --json"][1].stdout)
    speeds = len(data["speeds_rpm"])
    assert (data["samples"], data["shards"], data["rows"], data["failed_rows"]) == (2, 2, 2 * speeds, 0)
    out = work / "dataset"
    assert sorted(p.name for p in out.iterdir()) == ["_manifest.json", "shard-0-00000.parquet", "shard-0-00001.parquet"]


def test_whatif_answers_the_shipped_model_with_its_band(results, work):
    data = strict_json(results["whatif --json"][1].stdout)
    f = data["frequencies_hz"]
    assert len(data["rpm"]) == 13 and len(f) == 13 and data["branches"][:2] == ["F1", "F2"]
    assert all(v > 0 for v in f[0][:5]) and all(v < 0 for v in f[0][5:])
    assert all(data["in_domain"]) and not any(data["verified"]) and data["design"]["disk_thickness"] == 0.22
    assert all(0 < b < 0.05 for row in data["band_relative_95"] for b in row)
    assert data["files"] == [str(work / "whatif" / "campbell.png"), str(work / "whatif" / "whatif.csv")]
    assert (work / "whatif" / "campbell.png").stat().st_size > 10_000
    table = results["whatif table"][1].stdout
    assert "bearing_c = 400000" in table and "F1" in table and "B5" in table
    # without --out: into out/whatif, one row per speed in the CSV
    assert "wrote out/whatif/campbell.png, out/whatif/whatif.csv" in table
    assert len((work / "out" / "whatif" / "whatif.csv").read_text().splitlines()) == 1 + 3
    outside = strict_json(results["whatif --outside"][1].stdout)
    assert outside["in_domain"] == [False]
    verified = strict_json(results["whatif --verify"][1].stdout)
    assert verified["verified"] == [True, True] and verified["band_relative_95"][0][0] == 0


def test_dataset_info(results):
    report = strict_json(results["dataset info --json"][1].stdout)
    assert report["complete"] and report["samples"] == 2 and report["corrupt_shards"] == []


def test_response_and_ucs_json_agree_with_the_python_api(results, work):
    import numpy as np

    import torchrotor as tr

    _, proc = results["response --json"]
    out = strict_json(proc.stdout)
    rotor = tr.Rotor.from_toml(ROTOR)
    unb = [tr.Unbalance(0.01, disk=1), tr.Unbalance(0.02, 90.0, position=15.0)]
    resp = tr.unbalance_response(rotor, unb, np.linspace(800, 1200, 41), [4.399, 12.151])
    peaks = resp.peaks()
    assert [p["station"] for p in out["peaks"]] == [p.station for p in peaks], _report("response", proc)
    for row, pk in zip(out["peaks"], peaks):
        assert abs(row["rpm"] - pk.rpm) < 1e-6 * pk.rpm and row["ok"] is True  # far below 2850 rpm
    assert len(out["response"]) == 41 * 2 and {Path(f).name for f in out["files"]} == {
        "response.csv",
        "peaks.csv",
        "bode.png",
        "polar.png",
    }
    _, proc = results["ucs --json"]
    out = strict_json(proc.stdout)
    ucs = tr.critical_speed_map(rotor, np.logspace(8, 11, 7), 3)
    got = np.array([[row[f"mode_{m}_rpm"] for m in (1, 2, 3)] for row in out["map"]])
    np.testing.assert_allclose(got, ucs.critical_rpm, rtol=1e-9)
    assert len(out["at_bearing_stiffness"]) == 6  # 2e9 and 3e9 N/m, three modes each
