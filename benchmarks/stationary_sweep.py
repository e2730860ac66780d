"""The stationary real form's Campbell sweep against the complex form's (issue 28, item 1: at
most 1.5x), on the paper's rotor, where both forms apply.

    python benchmarks/stationary_sweep.py [--speeds 31] [--repeat 3]

`tr.campbell(rotor, rpm, form=...)` with its 1X critical speeds (refined), default basis
(reduced: the stationary form on the complex form's modal basis, solve/stationary_reduced.py),
interleaved in one process, min of the repeats; and the stationary form's full solve
(cutoff_hz=None), as before issue 28, once.  Printed: seconds per sweep, the ratios, and the
largest difference of the critical speeds between the forms.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import torchrotor as tr  # noqa: E402


def sweep(rotor: tr.Rotor, rpm: np.ndarray, **options) -> tuple[float, list[float]]:
    t = time.perf_counter()
    c = tr.campbell(rotor, rpm=rpm, **options)
    speeds = [cs.rpm for cs in c.critical_speeds()]
    return time.perf_counter() - t, speeds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=int, default=31)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    rotor = tr.Rotor.from_toml(ROOT / "data" / "turbine_generator.toml")
    rpm = np.linspace(0.0, 3600.0, args.speeds)
    times: dict[str, list[float]] = {"complex": [], "stationary": []}
    found = {}
    for _ in range(args.repeat + 1):  # the first round warms up
        for form in times:
            seconds, found[form] = sweep(rotor, rpm, form=form)
            times[form].append(seconds)
    best = {form: min(ts[1:]) for form, ts in times.items()}
    full, _ = sweep(rotor, rpm, form="stationary", cutoff_hz=None)
    for form, s in best.items():
        print(f"{form + ' form':28} {s:7.3f} s per sweep + critical speeds")
    print(f"{'stationary, full solve':28} {full:7.3f} s (once)")
    print(f"{'ratio stationary / complex':28} {best['stationary'] / best['complex']:7.2f}x  (target 1.5x)")
    print(f"{'ratio full / complex':28} {full / best['complex']:7.1f}x  (before the reduction)")
    diff = np.max(np.abs(np.array(found["stationary"]) - np.array(found["complex"])) / np.array(found["complex"]))
    print(f"critical speeds: {len(found['complex'])}, largest relative difference between the forms {diff:.1e}")


if __name__ == "__main__":
    main()
