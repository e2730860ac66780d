"""How long `torchrotor whatif` takes from a fresh process, beside importing torch alone.

    python benchmarks/whatif_latency.py [--repeats 5]

Each repeat starts new processes, alternating: `python -c "import torch"`, then the README's
whatif command (13 speeds, the shipped model).  Prints the min and median wall time of each and
what the whatif spends beyond torch's import.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

BIN = Path(sys.executable).parent
WHATIF = [str(BIN / "torchrotor"), "whatif", "--set", "disk_thickness=0.22", "--set", "bearing_k=2.4e9"]
WHATIF += ["--rpm", "0:3600:13", "--json"]
TORCH = [str(BIN / "python"), "-c", "import torch"]


def wall(argv: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(argv, check=True, capture_output=True)
    return time.perf_counter() - t0


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args(argv)
    times: dict[str, list[float]] = {"import torch": [], "torchrotor whatif": []}
    for _ in range(args.repeats):
        times["import torch"].append(wall(TORCH))
        times["torchrotor whatif"].append(wall(WHATIF))
    for name, t in times.items():
        print(f"{name:>18}: min {min(t):.2f} s, median {statistics.median(t):.2f} s ({args.repeats} fresh processes)")
    extra = min(times["torchrotor whatif"]) - min(times["import torch"])
    print(f"whatif beyond importing torch: {extra:.2f} s (min against min)")


if __name__ == "__main__":
    main()
