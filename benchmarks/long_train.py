"""A cost that grows like the rotor (issue 28, item 5): k copies of the paper's rotor end to end
(`torchrotor.testing.chained`: 4k elastic disks, 4k bearings), the default solve at one speed and
a 31-speed Campbell diagram with its 1X critical speeds, each in a fresh process.

    python benchmarks/long_train.py [--ks 1,2,4,8,16] [--campbell 1,4,16] [--repeat 1] [--dense]

Printed per k: the coordinates N, the reduced basis r, the solve's seconds (the first call in the
process, imports excluded; the min over --repeat fresh processes) and the process's peak memory
(ru_maxrss, the largest), and the ratio to k = 1
(goal at k = 16: at most 32x the time, at most 1 GB).  --dense: the same solves on the dense path
(ModalReduction(sparse=False) on a densified system), for the before/after table.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _worker(k: int, what: str) -> None:
    """Run in a fresh process: one measurement, printed as JSON."""
    import numpy as np

    import torchrotor as tr
    from torchrotor.solve import ModalReduction
    from torchrotor.testing import chained

    rotor = chained(tr.Rotor.from_toml(ROOT / "data" / "turbine_generator.toml"), k)
    t = time.perf_counter()
    if what == "solve":
        modes = tr.solve(rotor, rpm=[3000.0])
        forward = modes.shaft_view_hz[0, 0][modes.whirl[0, 0] > 0][:20]
        extra = dict(N=modes.system.layout.n, r=int(modes.reduction.sizes[0]), f1=float(forward[0]))
    elif what == "dense":  # the dense path: every matrix dense, eigh of all N modes
        system = tr.discretise(rotor)
        for f in ("mass", "stiffness", "damping", "gyroscopic", "stiffness_1", "stiffness_2"):
            system.dense(f)
        reduction = ModalReduction(system, sparse=False)
        reduction.solve(torch_speeds(3000.0), [None], vectors=True)
        extra = dict(N=system.layout.n, r=int(reduction.sizes[0]))
    else:
        c = tr.campbell(rotor, rpm=np.linspace(0.0, 3600.0, 31))
        extra = dict(N=c.modes.system.layout.n, criticals=len(c.critical_speeds()))
    seconds = time.perf_counter() - t
    peak_gb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6  # kB on Linux
    print(json.dumps(dict(k=k, what=what, seconds=seconds, peak_gb=peak_gb, **extra)))


def torch_speeds(rpm: float):
    import torch

    return torch.tensor([[rpm * torch.pi / 30.0]], dtype=torch.float64)


def measure(k: int, what: str) -> dict:
    out = subprocess.run(
        [sys.executable, __file__, "--worker", str(k), what], capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def table(ks: list[int], what: str, repeat: int = 1) -> None:
    rows = []
    for k in ks:
        runs = [measure(k, what) for _ in range(repeat)]
        best = min(runs, key=lambda row: row["seconds"])
        rows.append(dict(best, peak_gb=max(row["peak_gb"] for row in runs)))
    base = rows[0]
    print(f"\n{what} (fresh process each)")
    print(f"{'k':>3} {'N':>6} {'r/criticals':>12} {'time s':>8} {'x k=1':>7} {'peak GB':>8}")
    for row in rows:
        size = row.get("r", row.get("criticals"))
        ratio = row["seconds"] / base["seconds"]
        print(f"{row['k']:>3} {row['N']:>6} {size:>12} {row['seconds']:>8.2f} {ratio:>7.1f} {row['peak_gb']:>8.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ks", default="1,2,4,8,16")
    parser.add_argument("--campbell", default="1,4,16")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--dense", action="store_true")
    parser.add_argument("--worker", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        _worker(int(args.worker[0]), args.worker[1])
        return
    ks = [int(k) for k in args.ks.split(",")]
    table(ks, "solve", args.repeat)
    if args.dense:
        table(ks, "dense", args.repeat)
    if args.campbell:
        table([int(k) for k in args.campbell.split(",")], "campbell")


if __name__ == "__main__":
    main()
