"""What is printed is true: `dataset info` names the basis and the speeds the rows were solved with,
`converge` labels each row by the basis it solved, `ucs --help` states the default sweep."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

import torchrotor as tr

ROOT = Path(__file__).resolve().parents[1]
PAPER_ROTOR = ROOT / "data" / "turbine_generator.toml"
CLI = Path(sys.executable).parent / "torchrotor"

SPACE = f"""
name = "small"
base = "{PAPER_ROTOR.as_posix()}"

[basis]
{{basis}}

[[parameters]]
name = "bearing_k"
paths = ["bearings[*].k"]
low = 1.0e9
high = 5.0e9
distribution = "log-uniform"

[speed]
rpm_low = 0.0
rpm_high = 3600.0
count = 3
spacing = "{{spacing}}"

[outputs]
modes = 4
views = ["shaft"]
"""


def run(*argv: str) -> str:
    done = subprocess.run([str(CLI), *argv], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    return done.stdout


@pytest.mark.parametrize(
    "basis, spacing, label, solved",
    [
        # the converged default (chosen for 1e-3 here: ND = ceil(2 + 3 (1e-4/1e-3)^0.25) = 4), reduced
        (
            "tolerance = 1e-3\nmodes = 4",
            "stratified",
            "local basis, {mesh} elements per span, chosen for 0.001, ND = 4",
            "rows solved on its reduction at each rotor's frequency ceiling",
        ),
        (
            'family = "paper"\nbending = 8\nshear = 3\ndisk = 1',
            "grid",
            "paper basis NS1/NS2 = 8/3, ND = 1",
            "rows solved on the full basis",
        ),
    ],
    ids=["local-stratified", "paper-grid"],
)
def test_dataset_info_prints_the_basis_and_the_speeds_the_rows_were_solved_with(
    tmp_path, basis, spacing, label, solved
):
    ds = pytest.importorskip("torchrotor.dataset")
    space = tmp_path / "space.toml"
    space.write_text(SPACE.format(basis=basis, spacing=spacing))
    ds.generate(space, 2, tmp_path / "out", shard_size=1, progress=False)  # two shards
    manifest = json.loads((tmp_path / "out" / "_manifest.json").read_text())
    rpm = ds.read_dataset(tmp_path / "out")["rpm"].to_numpy()
    text = run("dataset", "info", str(tmp_path / "out"))
    counts = manifest["basis"]["elements_per_span"]
    mesh = "" if counts is None else f"{min(counts)}-{max(counts)}" if min(counts) != max(counts) else f"{counts[0]}"
    assert f"basis     {label.format(mesh=mesh)}; {solved}; 4 modes per row\n" in text
    per_shard = len(manifest["speeds_rpm"])
    each = (
        f"one drawn in each of {per_shard} equal cells per shard (stratified)"
        if spacing == "stratified"
        else f"a grid of {per_shard} in every shard"
    )
    distinct = len(np.unique(rpm))
    assert distinct == (6 if spacing == "stratified" else 3)  # each shard draws its own (stratified)
    assert (
        f"speed     0 .. 3600 rpm, {per_shard} speeds per geometry, {each}; {distinct} distinct speeds in the rows\n"
        in text
    )
    assert "26/10/None" not in text


def test_converge_labels_each_row_by_the_basis_it_solved():
    text = run("converge", str(PAPER_ROTOR), "--bending", "10,12", "--shear", "4", "--disk", "1,2", "-n", "3")
    tables = {block.splitlines()[0]: block.splitlines()[2:] for block in text.strip().split("\n\n")}
    assert "others as in the file" not in text  # the file has no [basis] table
    rotor = tr.Rotor.from_toml(PAPER_ROTOR)
    expected = {
        "Convergence in bending functions NS1 (paper basis)": [
            rotor.with_basis(family="paper", bending=b) for b in (10, 12)
        ],
        "Convergence in shear functions NS2 (paper basis)": [rotor.with_basis(family="paper", shear=4)],
        "Convergence in disk functions ND (the rotor's basis)": [rotor.with_basis(disk=d) for d in (1, 2)],
    }
    titles = list(tables)
    for (title, rotors), printed in zip(expected.items(), titles, strict=True):
        solved = [tr.solve(r, rpm=[0.0], cutoff_hz=None) for r in rotors]  # each row: the full problem on its basis
        layouts = [m.system.layout for m in solved]
        same = [  # the other sizes, where every row solved the same
            f"{name} = {getattr(layouts[0], field)}"
            for name, field in (("NS1", "n_bending"), ("NS2", "n_shear"), ("ND", "n_disk_modes"))
            if name not in title.split() and len({getattr(L, field) for L in layouts}) == 1
        ]
        assert printed == (f"{title}; every row: {', '.join(same)}" if same else title)
        for line, modes in zip(tables[printed], solved, strict=True):
            L = modes.system.layout
            mesh = getattr(modes.system.shaft_basis, "elements_per_span", None)
            span = "" if mesh is None else f"{min(mesh)}" + (f"-{max(mesh)}" if min(mesh) != max(mesh) else "")
            name = "paper" if mesh is None else f"local {span}"
            f = modes.lowest(3, "forward").shaft_view_hz[0, 0].tolist()
            cells = line.replace("*", " ").split()
            assert cells[:4] == [str(2 * L.n), str(L.n_bending), str(L.n_shear), str(L.n_disk_modes)], (title, line)
            assert " ".join(cells[4:-3]) == name and [float(c) for c in cells[-3:]] == [round(v, 3) for v in f]


def test_ucs_default_sweep_is_as_documented():
    from torchrotor.cli import build_parser

    rotor = tr.Rotor.from_toml(PAPER_ROTOR).with_basis(family="paper", bending=6, shear=2, disk=0)  # cheap
    ucs = tr.critical_speed_map(rotor, n_modes=1)
    ks = [b.k for b in rotor.bearings]  # 2e9 and 3e9 N/m
    assert len(ucs.stiffness) == 41
    assert np.allclose(ucs.stiffness[[0, -1]], [min(ks) / 100, max(ks) * 100], rtol=1e-12, atol=0)
    assert np.allclose(np.diff(np.log(ucs.stiffness)), np.log(1e4 * max(ks) / min(ks)) / 40, rtol=1e-9, atol=0)
    (sub,) = [a for a in build_parser()._actions if a.dest == "command"]
    help_text = " ".join(sub.choices["ucs"].format_help().split())
    assert "default 41 values from 1/100 of the swept bearings' smallest k to 100 x their largest" in help_text
    assert torch.get_default_dtype() == torch.float32  # nothing here changed the process's default
