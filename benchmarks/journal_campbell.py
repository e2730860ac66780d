"""What journal bearings from their geometry cost in a Campbell sweep (issue 26's budget: the
per-point cost within 1.5x that of the same rotor with constant coefficients).

    python benchmarks/journal_campbell.py [--speeds 31] [--repeat 3]

`data/turbine_generator_journal.toml` (the paper's rotor, a coupling mass, four pedestals and
four plain journal bearings tabulated at seven speeds) against the same rotor with each bearing's
eight coefficients held at their 3000 rpm values (constants, anisotropic: the same stationary
form), interleaved in one process, min of the repeats.  The sweep is `tr.campbell` over 300-3600
rpm without critical speeds.  Printed: seconds per point of each, their ratio, and the one-time
cost of the journal bearings' joint static equilibrium (once per geometry: `resolved` caches it).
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
from torchrotor.analyses.journals import resolved  # noqa: E402
from torchrotor.model.speed_tables import RAW  # noqa: E402


def constants_at(rotor: tr.Rotor, rpm: float) -> tr.Rotor:
    """The rotor with each tabulated bearing's eight coefficients held at `rpm` (constants)."""
    tables = resolved(rotor)
    bearings = []
    for b in tables.bearings:
        values = b.table().raw(np.array([rpm]))[:, 0]
        bearings.append(tr.Bearing(position=b.position, pedestal=b.pedestal, **dict(zip(RAW, map(float, values)))))
    return tables.replace(bearings=tuple(bearings))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=int, default=31)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    journal = tr.Rotor.from_toml(ROOT / "data" / "turbine_generator_journal.toml")
    t0 = time.perf_counter()
    resolved(journal)
    equilibrium_s = time.perf_counter() - t0
    constant = constants_at(journal, 3000.0)
    rpm = np.linspace(300.0, 3600.0, args.speeds)
    times: dict[str, list[float]] = {"journal bearings (tables)": [], "constant coefficients": []}
    for _ in range(args.repeat + 1):  # the first round warms up
        for name, rotor in zip(times, (journal, constant)):
            t = time.perf_counter()
            c = tr.campbell(rotor, rpm=rpm)
            times[name].append(time.perf_counter() - t)
            assert c.form == "stationary"
    per_point = {name: min(ts[1:]) / args.speeds for name, ts in times.items()}
    for name, s in per_point.items():
        print(f"{name:28} {1e3 * s:8.1f} ms per point")
    ratio = per_point["journal bearings (tables)"] / per_point["constant coefficients"]
    print(f"{'ratio':28} {ratio:8.2f}x  (budget 1.5x)")
    print(f"{'joint static equilibrium':28} {equilibrium_s:8.2f} s once per geometry (7 speeds, 4 bearings)")


if __name__ == "__main__":
    main()
