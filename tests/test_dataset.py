"""Dataset generation: determinism, resumption after SIGKILL, failures kept, validation, Dask, values."""

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from conftest import PAPER_ROTOR, ROOT

import torchrotor as tr
from torchrotor import dataset as ds
from torchrotor.cli import main as cli_main
from torchrotor.modes.types import mode_types
from torchrotor.validation import RotorValidationError

# A small basis and speed grid keep every run well under a second.  Disk radii do not vary here:
# each new hub/rim ratio costs a root scan of the plate's characteristic equation.
SPACE = f"""
name = "small"
base = "{PAPER_ROTOR.as_posix()}"

[basis]
bending = 8
shear = 3
disk = 1

[[parameters]]
name = "disk_thickness"
paths = ["disks[*].thickness"]
low = 0.18
high = 0.22

[[parameters]]
name = "bearing_k"
paths = ["bearings[*].k"]
low = 1.0e9
high = 5.0e9
distribution = "log-uniform"

[[parameters]]
name = "generator_radius"
paths = ["sections[4].outer_radius"]
low = 0.78
high = 0.86

[speed]
rpm_low = 0.0
rpm_high = 3600.0
count = 3

[outputs]
modes = 6
views = ["shaft", "rotating", "disk"]

[sampling]
seed = 3
"""
N_SAMPLES, SHARD_SIZE = 10, 4  # three shards, the last one short
N_ROWS = N_SAMPLES * 3


def files(directory) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(Path(directory).iterdir())}


def write_space(directory: Path, text: str = SPACE, name: str = "space.toml") -> Path:
    path = directory / name
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def space_file(tmp_path_factory) -> Path:
    return write_space(tmp_path_factory.mktemp("space"))


@pytest.fixture(scope="module")
def reference(space_file, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("reference")
    ds.generate(space_file, N_SAMPLES, out, shard_size=SHARD_SIZE, progress=False)
    return out


# --- format and values ---------------------------------------------------------------------------


def test_the_same_space_and_seed_give_the_same_bytes(space_file, reference, tmp_path):
    ds.generate(space_file, N_SAMPLES, tmp_path, shard_size=SHARD_SIZE, progress=False)
    assert files(tmp_path) == files(reference)
    assert sorted(files(reference)) == [
        ds.MANIFEST,
        "shard-3-00000.parquet",
        "shard-3-00001.parquet",
        "shard-3-00002.parquet",
    ]
    other = tmp_path / "other_seed"
    ds.generate(space_file, N_SAMPLES, other, shard_size=SHARD_SIZE, progress=False, seed=4)
    assert sorted(files(other))[1] == "shard-4-00000.parquet"
    assert not pd.read_parquet(other)["bearing_k"].equals(pd.read_parquet(reference)["bearing_k"])


def test_pandas_reads_the_directory_as_one_tidy_table(reference):
    df = pd.read_parquet(reference)
    manifest = ds.read_manifest(reference)
    assert len(df) == N_ROWS and list(df.columns) == manifest["columns"]
    assert list(df["sample"]) == [i for i in range(N_SAMPLES) for _ in range(3)]
    assert list(df["rpm"][:3]) == [0.0, 1800.0, 3600.0]
    assert (df["status"] == "ok").all()
    assert df["whirl1"].dtype == np.int8 and set(df["whirl1"]) <= {-1, 1}
    assert list(df["type1"].cat.categories) == list(ds.MODE_TYPES)
    # modes come by |shaft-view frequency|, both whirl directions
    f = df[[f"f{k}_hz" for k in range(1, 7)]].abs().to_numpy()
    assert (np.diff(f, axis=1) >= -1e-6).all()
    assert df["disk_thickness"].between(0.18, 0.22).all() and df["bearing_k"].between(1e9, 5e9).all()


def test_rows_equal_a_direct_solve_of_the_same_rotor(space_file, reference):
    space = ds.DesignSpace.from_toml(space_file)
    df = pd.read_parquet(reference)
    for i in np.random.default_rng(0).choice(len(df), 4, replace=False):
        row = df.iloc[i]
        rotor = space.rotor_at([row[name] for name in space.parameter_names])
        modes = tr.solve(rotor, rpm=[row["rpm"]], cutoff_hz=space.cutoff_hz).lowest(6)  # solved as the rows are
        expected = {
            "f{}_hz": modes.shaft_view_hz,
            "f{}_rot_hz": modes.rotating_hz,
            "zeta{}": modes.damping_ratio,
            "f{}_disk_plus_hz": modes.disk_view_hz[..., 0],
            "f{}_disk_minus_hz": modes.disk_view_hz[..., 1],
        }
        for pattern, value in expected.items():
            got = row[[pattern.format(j) for j in range(1, 7)]].to_numpy(float)
            # zeta = -Re(lambda) / |lambda|: its round-off is relative to |lambda| (a shard is solved as a
            # padded batch, this rotor alone), so 1e-12 absolute is the frequencies' 1e-12 of the eigenvalue
            rtol, atol = (0, 1e-12) if pattern == "zeta{}" else (1e-12, 0)
            np.testing.assert_allclose(got, value[0, 0].numpy(), rtol=rtol, atol=atol, err_msg=pattern)
        assert list(row[[f"whirl{j}" for j in range(1, 7)]]) == modes.whirl[0, 0].tolist()
        types = [ds.MODE_TYPES[int(c)] for c in mode_types(modes)[0, 0]]  # the Campbell rule
        assert list(row[[f"type{j}" for j in range(1, 7)]]) == types


def test_manifest_lists_every_shard_with_its_checksum(reference):
    manifest = ds.read_manifest(reference)
    assert manifest["complete"] and manifest["n_samples"] == N_SAMPLES and manifest["seed"] == 3
    assert manifest["basis"]["bending"] == 8 and manifest["speeds_rpm"] == [0.0, 1800.0, 3600.0]
    assert set(manifest["versions"]) >= {"torchrotor", "torch", "numpy", "scipy", "pyarrow"}
    assert [s["samples"] for s in manifest["shards"]] == [[0, 4], [4, 8], [8, 10]]
    for shard in manifest["shards"]:
        data = (reference / shard["file"]).read_bytes()
        assert shard["sha256"] == hashlib.sha256(data).hexdigest()
        assert shard["rows"] == pq.read_metadata(reference / shard["file"]).num_rows
    text = (reference / ds.MANIFEST).read_text()
    assert str(reference) not in text  # nothing machine-specific in the bytes compared


def test_sobol_samples_do_not_depend_on_the_count_and_stay_in_range(space_file):
    space = ds.DesignSpace.from_toml(space_file)
    many = space.sample(64)
    assert np.array_equal(space.sample(16), many[:16])
    assert (many >= [p.low for p in space.parameters]).all() and (many <= [p.high for p in space.parameters]).all()
    # log-uniform: the log is uniform, so about half the samples lie below the geometric mean
    assert abs(np.mean(many[:, 1] < np.sqrt(1e9 * 5e9)) - 0.5) < 0.1
    lhs = write_space(space_file.parent, SPACE.replace("seed = 3", 'method = "lhs"\nseed = 3'), "lhs.toml")
    points = ds.DesignSpace.from_toml(lhs).sample(8)
    unit = (points[:, 0] - 0.18) / 0.04  # one sample in each eighth of the range
    assert sorted(np.floor(unit * 8).astype(int)) == list(range(8))


# --- failures and validation ---------------------------------------------------------------------


def test_read_dataset_gives_every_row_checked(space_file, reference, tmp_path):
    """tr.read_dataset: the shards the manifest lists, in order, each against its sha256."""
    table = tr.read_dataset(reference)
    assert table.num_rows == N_ROWS and table.column_names == list(pd.read_parquet(reference).columns)
    assert table["sample"].to_pylist() == sorted(table["sample"].to_pylist())
    assert tr.read_dataset(reference, ok_only=True).num_rows == N_ROWS  # every row solved
    out = tmp_path / "copy"
    shutil.copytree(reference, out)
    first = sorted(out.glob("shard-*.parquet"))[0]
    first.write_bytes(first.read_bytes()[:-9] + b"corrupted")
    with pytest.raises(ValueError, match="does not match its checksum"):
        tr.read_dataset(out)


def assert_rows_close(got: pd.DataFrame, expected: pd.DataFrame) -> None:
    """Frequencies to 1e-12 relative; damping ratios to 1e-12 absolute: zeta = -Re(lambda) / |lambda|,
    whose round-off is relative to |lambda| (a batch and one geometry differ by that much)."""
    for column in expected.columns:
        zeta = column.startswith("zeta")
        np.testing.assert_allclose(
            got[column].to_numpy(float),
            expected[column].to_numpy(float),
            rtol=0 if zeta else 1e-12,
            atol=1e-12 if zeta else 0,
            err_msg=column,
        )


def test_a_failed_geometry_is_recorded_not_dropped(space_file, reference, tmp_path, monkeypatch):
    # the eigensolver "fails" on every batch that holds sample 5's rotor (the test's own solve)
    space = ds.DesignSpace.from_toml(space_file)
    bad_rotor = space.rotor_at(space.sample(N_SAMPLES)[5])
    real_solve = ds.shard.solve_form

    def failing_solve(rotors, *args, **kwargs):
        if bad_rotor in rotors:
            raise RuntimeError("injected failure of sample 5 (test)")
        return real_solve(rotors, *args, **kwargs)

    monkeypatch.setattr(ds.shard, "solve_form", failing_solve)  # where a shard calls it
    manifest = ds.generate(space_file, N_SAMPLES, tmp_path, shard_size=SHARD_SIZE, progress=False)
    df, ref = pd.read_parquet(tmp_path), pd.read_parquet(reference)
    assert len(df) == N_ROWS
    bad = df["sample"] == 5
    assert df.loc[bad, "status"].str.startswith("solve failed: RuntimeError: injected failure").all()
    assert df.loc[bad, ["f1_hz", "zeta1", "whirl1", "type1"]].isna().all().all()
    assert df.loc[bad, "bearing_k"].equals(ref.loc[bad, "bearing_k"])  # the inputs are kept
    # the rest of that shard was solved one geometry at a time: the same numbers
    assert (df.loc[~bad, "status"] == "ok").all()
    assert_rows_close(df.loc[~bad, "f1_hz":"zeta6"], ref.loc[~bad, "f1_hz":"zeta6"])
    assert [s["failed_rows"] for s in manifest["shards"]] == [0, 3, 0]
    report = ds.info(tmp_path)
    assert report["failed_rows"] == 3 and report["failures"][0]["samples"] == [5]


def _invalid(tmp_path, text):
    return write_space(tmp_path, text, "bad.toml")


INVALID = {
    "unknown top-level key": ("sampels = 3\n" + SPACE, r"bad\.toml: sampels: unknown key"),
    "unknown parameter key": (SPACE.replace("high = 0.22", "hihg = 0.22"), r"parameters\[0\]\.hihg: unknown key"),
    "path not in the rotor": (
        SPACE.replace('"disks[*].thickness"', '"disks[9].thickness"'),
        r"parameters\[0\]\.paths\[0\] = 'disks\[9\]\.thickness': not a path of the base rotor"
        r".*no such entry \(there are 4 disks\)",
    ),
    "misspelt field": (SPACE.replace('"disks[*].thickness"', '"disks[*].thicknes"'), r"paths\[0\].*unknown key"),
    "[each] in a design number": (
        SPACE.replace('"disks[*].thickness"', '"disks[each].thickness"'),
        r"parameters\[0\]\.paths\[0\] = 'disks\[each\]\.thickness': a design number is one value: \[\*\] sets",
    ),
    "one path as a bare string": (
        SPACE.replace('["disks[*].thickness"]', '"disks[*].thickness"'),
        r"parameters\[0\]\.paths = 'disks\[\*\]\.thickness': must be a non-empty list",
    ),
    "range upside down": (SPACE.replace("low = 0.18", "low = 0.25"), r"parameters\[0\]\.high = 0\.22: must be > low"),
    "log-uniform through zero": (
        SPACE.replace("low = 1.0e9", "low = 0.0"),
        r"parameters\[1\]\.low = 0\.0: must be > 0",
    ),
    "negative speed": (SPACE.replace("rpm_low = 0.0", "rpm_low = -1.0"), r"speed\.rpm_low = -1\.0: must be >= 0"),
    "no speeds": (SPACE.replace("count = 3", "count = 0"), r"speed\.count = 0: must be at least 1"),
    "a corner leaves the small-strain model": (
        SPACE.replace("rpm_high = 3600.0", "rpm_high = 36000.0"),
        r"speed\.rpm_high = 36000\.0: at the corner \(.*generator_radius = 0\.78\): speed 36000 rpm: disks\[0\] would"
        r" strain by rho \(Omega r\)\^2 / E = .* outside the small-strain model",
    ),
    "one path, two parameters": (
        SPACE.replace('"sections[4].outer_radius"', '"bearings[2].k"')
        .replace("low = 0.78", "low = 1e9")
        .replace("high = 0.86", "high = 2e9"),
        r"parameters\[2\]\.paths\[0\] = 'bearings\[2\]\.k': sets bearings\[2\]\.k, which parameters\[1\]",
    ),
    "basis sampled": (SPACE.replace('"sections[4].outer_radius"', '"basis.bending"'), r"basis is fixed"),
    "too many modes": (SPACE.replace("modes = 6", "modes = 1000"), r"outputs\.modes = 1000: the solve gives only \d+"),
    "disks collide at a corner": (
        SPACE.replace('"sections[4].outer_radius"', '"disks[1].position"')
        .replace("low = 0.78", "low = 2.7")
        .replace("high = 0.86", "high = 4.4"),
        r"the corner \(disk_thickness = 0\.18, bearing_k = 1000000000\.0, generator_radius = 2\.7\) is not a valid "
        r"rotor: disks\[1\]\.position = 2\.7: overlaps disks\[0\]",
    ),
    "hub smaller than the shaft": (
        SPACE.replace('"sections[4].outer_radius"', '"sections[1].outer_radius"')
        .replace("low = 0.78", "low = 0.34")
        .replace("high = 0.86", "high = 0.42"),
        r"generator_radius = 0\.42\) is not a valid rotor: disks\[0\]\.hub_radius = 0\.38: must not be smaller than",
    ),
}


@pytest.mark.parametrize("case", list(INVALID))
def test_an_invalid_design_space_is_refused_before_any_work(tmp_path, case):
    text, message = INVALID[case]
    with pytest.raises(RotorValidationError, match=message):
        ds.generate(_invalid(tmp_path, text), 4, tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()


def test_the_shipped_design_space_is_valid():
    space = ds.DesignSpace.from_toml(ROOT / "data" / "design_spaces" / "turbine_generator.toml")
    space.check()
    point = space.sample(1)[0]
    row, design = space.rotor_at(point), space.rotor_at(point, as_solved=False)
    assert row.basis == space.solved_rotor.basis and design.basis == space.rotor.basis  # a row's mesh; the default's
    assert {**row.to_dict(), "basis": None} == {**design.to_dict(), "basis": None}
    assert 8 <= len(space.parameters) <= 10 and space.speed.count == 13 and space.outputs.modes == 20
    assert space.rotor.basis == tr.Rotor.from_toml(PAPER_ROTOR).basis


def test_shipped_rows_agree_with_a_refined_solve_to_1e_3():
    """Issue 11: rows of the shipped space (converged default, reduced at each rotor's ceiling)
    against the same geometries on twice the elements per span and ND = 8, solved in full:
    the 20 lowest modes within 1e-3 (measured 3e-8 to 3e-5), and within each row's error estimate
    (1.2e-7 to 4.2e-5)."""
    space = ds.DesignSpace.from_toml(ROOT / "data" / "design_spaces" / "turbine_generator.toml")
    values = space.sample(2)
    table = ds.shard_table(space, [0, 1], values).to_pandas()
    speeds = space.speed.shard_rpm(space.sampling.seed, 0)[[0, -1]]  # stratified: the shard's lowest and highest
    rows = table[table["rpm"].isin(speeds)]
    counts = space.solved_rotor.basis.elements_per_span
    for g, point in enumerate(values):
        rotor = space.rotor_at(point).with_basis(elements_per_span=[2 * n for n in counts], disk=8)
        fine = tr.solve(rotor, rpm=speeds, cutoff_hz=None).lowest(20).shaft_view_hz[0].numpy()
        mine = rows[rows["sample"] == g]
        got = mine[[f"f{k}_hz" for k in range(1, 21)]].to_numpy(float)
        rel = np.abs(got - fine) / np.abs(fine)
        assert rel.max() < 1e-3
        assert (rel.max(axis=1) <= mine["error_estimate"].to_numpy(float)).all()


# --- resumption ----------------------------------------------------------------------------------

# generate with every shard after the first slowed down, so the test can kill it in between
SLOW_RUN = """
import sys, time
import torchrotor.dataset as ds
write = ds.write_shard
ds.write_shard = lambda job: (time.sleep(1.0 if job["index"] else 0.0), write(job))[1]
ds.generate(sys.argv[1], int(sys.argv[2]), sys.argv[3], shard_size=int(sys.argv[4]), progress=False)
"""


def _recording(monkeypatch) -> list[int]:
    written = []
    write = ds.write_shard

    def record(job):
        written.append(job["index"])
        return write(job)

    monkeypatch.setattr(ds.run, "write_shard", record)  # where generate looks it up
    return written


def test_a_run_killed_with_sigkill_resumes_to_the_same_bytes(space_file, reference, tmp_path, monkeypatch):
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [sys.executable, "-c", SLOW_RUN, str(space_file), str(N_SAMPLES), str(out), str(SHARD_SIZE)], cwd=ROOT
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            manifest = out / ds.MANIFEST
            if manifest.is_file() and json.loads(manifest.read_text())["shards"]:
                break
            time.sleep(0.02)
        assert proc.poll() is None, "the run ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == -signal.SIGKILL
    assert not ds.read_manifest(out)["complete"] and "shard-3-00002.parquet" not in files(out)

    written = _recording(monkeypatch)
    ds.generate(space_file, N_SAMPLES, out, shard_size=SHARD_SIZE, progress=False)
    assert 0 not in written  # what was done is kept
    assert files(out) == files(reference)


def test_resume_keeps_a_shard_written_before_the_manifest_listed_it_and_redoes_a_corrupt_one(
    space_file, reference, tmp_path, monkeypatch
):
    out = tmp_path / "partial"
    shutil.copytree(reference, out)
    manifest = ds.read_manifest(out)
    manifest["complete"], manifest["shards"] = False, manifest["shards"][:1]  # killed after writing shard 1
    (out / ds.MANIFEST).write_text(json.dumps(manifest))
    (out / "shard-3-00002.parquet").write_bytes(b"PAR1 torn")  # not one of ours
    (out / ".shard-3-00002.parquet.0123.tmp").write_bytes(b"half")  # a temporary left by a kill
    written = _recording(monkeypatch)
    ds.generate(space_file, N_SAMPLES, out, shard_size=SHARD_SIZE, progress=False)
    assert written == [2]
    assert files(out) == files(reference)


def test_resume_refuses_a_directory_holding_another_dataset(space_file, reference, tmp_path):
    out = tmp_path / "mixed"
    shutil.copytree(reference, out)
    with pytest.raises(ValueError, match=r"holds another dataset \(it differs in: n_samples, n_shards\)"):
        ds.generate(space_file, N_SAMPLES + 3, out, shard_size=SHARD_SIZE, progress=False)


def test_info_reports_rows_ranges_and_missing_shards(reference, tmp_path):
    out = tmp_path / "holey"
    shutil.copytree(reference, out)
    (out / "shard-3-00001.parquet").unlink()
    report = ds.info(out)
    assert report["missing_shards"] == [1] and not report["complete"]
    assert report["rows"] == N_ROWS - 12 and report["expected_rows"] == N_ROWS
    assert report["shards"] == 2 and report["expected_shards"] == 3 and report["failed_rows"] == 0
    (k,) = [p for p in report["parameters"] if p["name"] == "bearing_k"]
    assert k["low"] == 1e9 and k["high"] == 5e9 and 1e9 <= k["observed"][0] <= k["observed"][1] <= 5e9
    assert report["speed"]["observed"] == [0.0, 3600.0]
    (out / "shard-3-00000.parquet").write_bytes(b"x")
    assert ds.info(out, verify=True)["corrupt_shards"] == [0]


# --- command line --------------------------------------------------------------------------------


def test_cli_generate_and_info(space_file, reference, tmp_path, capsys):
    out = tmp_path / "cli"
    assert (
        cli_main(
            [
                "generate",
                str(space_file),
                "--samples",
                str(N_SAMPLES),
                "--out",
                str(out),
                "--shard-size",
                str(SHARD_SIZE),
                "--no-progress",
            ]
        )
        == 0
    )
    assert f"{N_ROWS} rows" in capsys.readouterr().out
    assert files(out) == files(reference)
    assert cli_main(["dataset", "info", str(out)]) == 0
    text = capsys.readouterr().out
    assert "complete" in text and f"rows      {N_ROWS} of {N_ROWS}" in text and "bearing_k" in text
    assert cli_main(["dataset", "info", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["rows"] == N_ROWS
    bad = write_space(tmp_path, "sampels = 3\n" + SPACE, "bad.toml")
    assert cli_main(["generate", str(bad), "--samples", "2", "--out", str(tmp_path / "x")]) == 2
    assert "sampels: unknown key" in capsys.readouterr().err
    assert cli_main(["dataset", "info", str(tmp_path)]) == 2


def test_two_local_worker_processes_write_the_same_dataset(space_file, reference, tmp_path):
    ds.generate(space_file, N_SAMPLES, tmp_path, shard_size=SHARD_SIZE, progress=False, workers=2)
    assert files(tmp_path) == files(reference)
    with pytest.raises(ValueError, match="workers"):
        ds.generate(space_file, N_SAMPLES, tmp_path / "w", workers=0)


def test_stratified_speeds_put_one_speed_in_each_cell_afresh_per_shard():
    grid = ds.SpeedGrid(0.0, 3600.0, 12, "stratified")
    a, b = grid.shard_rpm(0, 0), grid.shard_rpm(0, 1)
    cell = np.floor(a / 300.0)
    assert cell.tolist() == list(range(12)) and np.floor(b / 300.0).tolist() == list(range(12))
    assert not np.allclose(a, b) and np.array_equal(a, grid.shard_rpm(0, 0))  # fresh per shard, reproducible
    assert not np.allclose(a, grid.shard_rpm(1, 0))  # and per seed
    assert np.allclose(grid.rpm, 150.0 + 300.0 * np.arange(12))  # the manifest's speeds_rpm: the cells' centres
    plain = ds.SpeedGrid(0.0, 3600.0, 13)
    assert np.array_equal(plain.shard_rpm(0, 5), np.linspace(0, 3600, 13))
    with pytest.raises(RotorValidationError, match="speed.spacing"):
        ds.SpeedGrid.from_dict({"rpm_low": 0.0, "rpm_high": 1.0, "count": 2, "spacing": "random"})
    with pytest.raises(RotorValidationError, match="speed.rpm_high"):
        ds.SpeedGrid.from_dict({"rpm_low": 5.0, "rpm_high": 5.0, "count": 1, "spacing": "stratified"})


def test_a_stratified_dataset_keeps_each_rows_speed(space_file, tmp_path):
    text = space_file.read_text().replace("[speed]", '[speed]\nspacing = "stratified"')
    out = tmp_path / "out"
    ds.generate(write_space(tmp_path, text), 4, out, shard_size=2, progress=False)
    table = pd.read_parquet(out)
    manifest = json.loads((out / "_manifest.json").read_text())
    assert manifest["speed_spacing"] == "stratified"
    per_shard = [set(group) for _, group in table.groupby(table["sample"] // 2)["rpm"]]
    assert len(per_shard) == 2 and per_shard[0] != per_shard[1]


# --- Dask ----------------------------------------------------------------------------------------


def test_two_dask_workers_write_the_same_dataset(space_file, reference, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        ds.generate(
            space_file, N_SAMPLES, tmp_path, shard_size=SHARD_SIZE, progress=False, scheduler=cluster.scheduler_address
        )
    assert files(tmp_path) == files(reference)


def test_a_rotor_that_fails_numerically_gets_the_solvers_reason(tmp_path):
    # A shaft 1e15 times lighter than its steel disks is a legal rotor whose mass matrix is not
    # positive definite in float64; solve reports it and still solves the rest of the batch.
    base = tr.Rotor.from_toml(PAPER_ROTOR).with_value(
        "disks[*].material", {"density": 7700.0, "youngs_modulus": 1.9e11, "poisson_ratio": 0.3}
    )
    base.to_toml(tmp_path / "rotor.toml")
    text = (
        SPACE.replace(PAPER_ROTOR.as_posix(), "rotor.toml")
        .replace("bending = 8", "bending = 10")
        .replace('"sections[4].outer_radius"', '"material.density"')
        .replace("low = 0.78", "low = 1e-12")
        .replace("high = 0.86", "high = 7700.0")
    )
    space = ds.DesignSpace.from_toml(write_space(tmp_path, text))
    table = ds.shard_table(space, [0, 1, 2], np.array([[0.2, 2e9, 7700.0], [0.2, 2e9, 1e-12], [0.2, 3e9, 7700.0]]))
    status = table["status"].to_pylist()
    assert status[:3] == status[6:] == ["ok"] * 3
    assert status[3:6] == ["solve failed: mass matrix not positive definite"] * 3
    assert table["f1_hz"].null_count == 3 and table["type1"].null_count == 3


def test_a_reduced_solve_row_does_not_depend_on_its_shard_mates(tmp_path):
    """With cutoff_hz each rotor is reduced on its own basis: shards of 4 and of 1 agree."""
    text = SPACE.replace("bending = 8\nshear = 3\ndisk = 1", "bending = 26\nshear = 10\ndisk = 2")
    text = text.replace("modes = 6\n", "modes = 6\ncutoff_hz = 30.0\n")
    space = write_space(tmp_path, text)
    ds.generate(space, 8, tmp_path / "by4", shard_size=4, progress=False)
    ds.generate(space, 8, tmp_path / "by1", shard_size=1, progress=False)
    cols = [f"f{k}_hz" for k in range(1, 7)] + [f"zeta{k}" for k in range(1, 7)]
    a, b = (pd.read_parquet(tmp_path / d)[cols].to_numpy() for d in ("by4", "by1"))
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-14)


def test_progress_goes_to_a_log_file_as_plain_lines(space_file, tmp_path, capsys):
    """stderr not a terminal (a log file, CI): no bar, a plain line per shard with the count, the
    rate in samples and rows and the time left."""
    ds.generate(space_file, 2, tmp_path / "d", shard_size=1, progress=True)
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(lines) == 2 and lines[-1].endswith("s left") and ": 2/2 samples (6 rows), " in lines[-1], lines
    assert " rows/s, " in lines[0] and ": 1/2 samples (3 rows), " in lines[0], lines
    assert not any("\r" in ln or "it/s" in ln for ln in lines)
