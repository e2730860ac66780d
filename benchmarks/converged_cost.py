"""The converged default against the paper's basis 26/10/2 on the paper's rotor, side by side.

    python benchmarks/converged_cost.py [--repeats 3]

Issue 11 asks the converged default to cost no more than the paper basis (goal <= 1.0x, limit
1.25x) for a single `torchrotor modes` call and for a 31-speed Campbell sweep (branch tracking
and critical speeds included); generating dataset rows is benchmarks/dataset_throughput.py.
Both sides run interleaved in one process, and the fastest of each is kept (the machine may be
shared).  "modes" is what the command does after loading the file: solve at one speed, the
table of the 15 lowest forward modes with their error estimates; the plate modes are cached
per disk, so the cache is emptied before every run.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import torchrotor as tr
from torchrotor.analyses.campbell import campbell
from torchrotor.basis import disk as disk_basis

ROTOR = Path(__file__).resolve().parents[1] / "data" / "turbine_generator.toml"


def _fresh() -> None:
    disk_basis._unit_modes.cache_clear()
    disk_basis._LARGEST.clear()
    disk_basis._BLOCKS.clear()


def modes_call(rotor: tr.Rotor) -> float:
    _fresh()
    start = time.perf_counter()
    tr.solve(rotor, rpm=[3000.0]).table(0, 0, n_modes=15)
    return time.perf_counter() - start


def campbell_sweep(rotor: tr.Rotor) -> float:
    _fresh()
    start = time.perf_counter()
    c = campbell(rotor, np.linspace(0.0, 3000.0, 31))
    c.critical_speeds(orders=(1.0,), window_hz=300.0)
    return time.perf_counter() - start


def cli_call(rotor_file: Path) -> float:
    """`torchrotor modes ROTOR` in a fresh process, wall clock (import of torch included)."""
    start = time.perf_counter()
    subprocess.run(
        [
            sys.executable,
            "-c",
            "from torchrotor.cli import main; raise SystemExit(main())",
            "modes",
            str(rotor_file),
            "--rpm",
            "3000",
        ],
        check=True,
        capture_output=True,
    )
    return time.perf_counter() - start


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeats", type=int, default=3, help="runs of each kind (default 3)")
    args = p.parse_args()
    default = tr.Rotor.from_toml(ROTOR)
    paper = default.with_basis(**tr.PAPER_BASIS)
    print(
        f"{ROTOR.name}: converged default ({tr.solve(default, rpm=[0.0]).basis_summary()}) "
        f"against the paper basis 26/10/2"
    )
    modes_call(default), modes_call(paper)  # warm-up: first-call costs of torch and the thread pool
    for name, fn in (("modes, one speed", modes_call), ("campbell, 31 speeds", campbell_sweep)):
        runs = []
        for _ in range(args.repeats):
            runs.append((fn(default), fn(paper)))
        t_default, t_paper = min(d for d, _ in runs), min(q for _, q in runs)
        print(
            f"{name:20}  converged {t_default:7.3f} s  paper {t_paper:7.3f} s  ratio {t_default / t_paper:5.2f}x"
            f"  (goal <= 1.0x, limit 1.25x)"
        )
    with tempfile.TemporaryDirectory() as tmp:
        paper_file = Path(tmp) / "paper_basis.toml"
        paper.to_toml(paper_file)
        runs = [(cli_call(ROTOR), cli_call(paper_file)) for _ in range(args.repeats)]
    t_default, t_paper = min(d for d, _ in runs), min(q for _, q in runs)
    print(
        f"{'torchrotor modes CLI':20}  converged {t_default:7.3f} s  paper {t_paper:7.3f} s  ratio "
        f"{t_default / t_paper:5.2f}x  (a fresh process each)"
    )


if __name__ == "__main__":
    main()
