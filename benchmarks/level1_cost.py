"""What API 617's Level I sweep costs against a bare eigenvalue solve (issue 27, performance).

    python benchmarks/level1_cost.py [--repeats 3]

The paper's rotor at 3000 rpm, the cross-coupling at disk 1 (Q_A = 1e6 N/m given), 21 points
from 0 to 10 Q_A and Q_0's root-finding: `tr.level1_stability` against one solve of the same
assembled system at the same speed (`tr.solve(system, rpm)`, the reduced solve the sweep makes
at each point), interleaved repeats, min.  Goal: about the number of solves the sweep makes
times that one solve (the rotor assembled once, not once per point).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from unittest import mock

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import torchrotor as tr  # noqa: E402
from torchrotor.analyses import stability  # noqa: E402


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args(argv)
    rotor = tr.Rotor.from_toml(ROOT / "data" / "turbine_generator.toml")
    at = [float(rotor.disks[1].position)]
    system = stability.cross_coupled_systems(rotor, at, (1.0,))(1e6)
    solves = []
    real_solve = stability.solve_form

    def counted(*a, **k):
        solves.append(1)
        return real_solve(*a, **k)

    with mock.patch.object(stability, "solve_form", counted):
        tr.level1_stability(rotor, 3000, at=at, qa_n_per_m=1e6)
    n = len(solves)
    calls = {
        "level1_stability": lambda: tr.level1_stability(rotor, 3000, at=at, qa_n_per_m=1e6),
        "one solve": lambda: tr.solve(system, rpm=[3000]),
    }
    times: dict[str, list[float]] = {name: [] for name in calls}
    for fn in calls.values():
        fn()  # warm-up
    for _ in range(args.repeats):
        for name, fn in calls.items():
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    print(f"[level1] paper rotor at 3000 rpm, {n} solves (21 points, Q_0's root-finding), {args.repeats} repeats:")
    for name, ts in times.items():
        print(f"   {name:18s} {min(ts):7.3f} / {statistics.median(ts):7.3f} s (min / median)")
    ratio = min(times["level1_stability"]) / min(times["one solve"])
    print(f"   level1 / one solve = {ratio:.1f} for {n} solves ({ratio / n:.2f} per solve; goal about 1)")


if __name__ == "__main__":
    main()
