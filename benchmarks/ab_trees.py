"""Before/after timings of two checkouts, interleaved in fresh processes (a refactor must not slow
the solve: issue 25).  `python benchmarks/ab_trees.py OLD_TREE NEW_TREE [--rounds 3]`, e.g. with
`git worktree add /tmp/before HEAD~1`; each line is one tree in one process, best of 5 calls:
a 31-speed Campbell sweep with its critical speeds (default basis), 8 rotors x 3 speeds with
their error estimates, and the paper basis's full solve at 31 speeds."""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PROBE = r"""
import sys, time
sys.path.insert(0, sys.argv[1])
import numpy as np
import torchrotor as tr
r = tr.Rotor.from_toml(sys.argv[2])
def best(f, n=5):
    f(); ts = []
    for _ in range(n):
        t = time.perf_counter(); f(); ts.append(time.perf_counter() - t)
    return min(ts)
rotors = [r.with_value("disks[0].rim_radius", 1.70 + 0.005 * i) for i in range(8)]
a = best(lambda: tr.campbell(r, rpm=np.linspace(0, 3600, 31)).critical_speeds())
b = best(lambda: tr.solve(rotors, rpm=[0, 1500, 3000]).error_estimate())
c = best(lambda: tr.solve(r.with_basis(**tr.PAPER_BASIS), rpm=np.linspace(0, 3000, 31)))
print(f"{sys.argv[1]:20s} campbell + criticals {a*1e3:7.1f} ms   8 x 3 + error estimate {b*1e3:7.1f} ms"
      f"   paper basis, 31 speeds {c*1e3:6.1f} ms")
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trees", nargs=2, help="two checkouts (folders holding torchrotor/)")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    rotor = str(ROOT / "data" / "turbine_generator.toml")
    for _ in range(args.rounds):
        for tree in args.trees:
            subprocess.run([sys.executable, "-c", PROBE, tree, rotor], check=True)


if __name__ == "__main__":
    main()
