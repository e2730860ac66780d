"""The stationary real form's Campbell sweep against the complex form's (issue 28, item 1: at
most 1.5x), on the paper's rotor, where both forms apply.

    python benchmarks/stationary_sweep.py [--speeds 31] [--repeat 3] [--anisotropic]

`tr.campbell(rotor, rpm, form=...)` with its 1X critical speeds (refined), default basis
(reduced: the stationary form on the complex form's modal basis, solve/stationary_reduced.py),
interleaved in one process, min of the repeats; and the stationary form's full solve
(cutoff_hz=None), as before issue 28, once.  Printed: seconds per sweep, the ratios, and the
largest difference of the critical speeds between the forms.  On these isotropic supports the
stationary form splits exactly into the complex one and its conjugate (a 2r complex eig, not a 4r
real one).  --anisotropic: the stationary form on the same rotor with k_yy = 1.6 k, cross-coupled
stiffness and damping (nothing splits: the 4r real eig and the whirl read along the shaft),
against the complex form on the isotropic one.
"""

from __future__ import annotations

import argparse
import dataclasses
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
    parser.add_argument("--anisotropic", action="store_true")
    args = parser.parse_args()
    rotor = tr.Rotor.from_toml(ROOT / "data" / "turbine_generator.toml")
    stationary_rotor = rotor
    if args.anisotropic:
        bearings = tuple(
            dataclasses.replace(
                b, k_cross=0.05 * b.k, k_yy=1.6 * b.k, k_yx=-0.3 * b.k, c_yy=2.0 * b.c, c_cross=0.1 * b.c
            )
            for b in rotor.bearings
        )
        stationary_rotor = rotor.replace(bearings=bearings)
    rpm = np.linspace(0.0, 3600.0, args.speeds)
    times: dict[str, list[float]] = {"complex": [], "stationary": []}
    found = {}
    for _ in range(args.repeat + 1):  # the first round warms up
        for form in times:
            seconds, found[form] = sweep(stationary_rotor if form == "stationary" else rotor, rpm, form=form)
            times[form].append(seconds)
    best = {form: min(ts[1:]) for form, ts in times.items()}
    full, _ = sweep(stationary_rotor, rpm, form="stationary", cutoff_hz=None)
    for form, s in best.items():
        print(f"{form + ' form':28} {s:7.3f} s per sweep + critical speeds")
    print(f"{'stationary, full solve':28} {full:7.3f} s (once)")
    print(f"{'ratio stationary / complex':28} {best['stationary'] / best['complex']:7.2f}x  (target 1.5x)")
    print(f"{'ratio full / complex':28} {full / best['complex']:7.1f}x  (before the reduction)")
    if args.anisotropic:
        print(f"critical speeds: {len(found['complex'])} (isotropic), {len(found['stationary'])} (anisotropic)")
        return
    diff = np.max(np.abs(np.array(found["stationary"]) - np.array(found["complex"])) / np.array(found["complex"]))
    print(f"critical speeds: {len(found['complex'])}, largest relative difference between the forms {diff:.1e}")


if __name__ == "__main__":
    main()
