"""What all the sensitivities of one geometry cost against its solve (issue 14, item 5).

    python benchmarks/sensitivities_cost.py [--repeats 5]

The paper's rotor (default basis, reduced solve), 31 speeds 0-3000 rpm, the 10 lowest modes and
10 parameters (four disk thicknesses, four bearing stiffnesses, a section radius, Young's
modulus): `tr.sensitivities` against `tr.solve` of the same speeds, a fresh geometry for every
call (assembly included), interleaved repeats, min and median.  Goal: <= 3x.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import torchrotor as tr  # noqa: E402

PATHS = ["disks[each].thickness", "bearings[each].k", "sections[3].outer_radius", "material.youngs_modulus"]


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args(argv)
    base = tr.Rotor.from_toml(ROOT / "data" / "turbine_generator.toml")
    rpm = np.linspace(0, 3000, 31)
    fresh = iter([base.with_value("disks[0].rim_radius", 1.75 + 1e-9 * i) for i in range(2 * args.repeats + 2)])
    calls = {
        "tr.solve": lambda: tr.solve(next(fresh), rpm=rpm),
        "tr.sensitivities": lambda: tr.sensitivities(next(fresh), PATHS, rpm, n_modes=10),
    }
    times: dict[str, list[float]] = {name: [] for name in calls}
    for fn in calls.values():
        fn()  # warm-up
    for _ in range(args.repeats):
        for name, fn in calls.items():
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    print(f"[sensitivities] paper rotor, 31 speeds, 10 modes, 10 parameters, {args.repeats} interleaved repeats:")
    for name, ts in times.items():
        print(f"   {name:18s} {min(ts):7.3f} / {statistics.median(ts):7.3f} s (min / median)")
    ratio = min(times["tr.sensitivities"]) / min(times["tr.solve"])
    print(f"   ratio sensitivities / solve = {ratio:.2f} (goal <= 3)")


if __name__ == "__main__":
    main()
