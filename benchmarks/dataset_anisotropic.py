"""Dataset generation on anisotropic, tabulated bearings against an isotropic space of the same
size (issue 28, item 2).

    python benchmarks/dataset_anisotropic.py [--samples 32] [--shard-size 16] [--repeats 2]

The two shipped spaces: data/design_spaces/turbine_generator_anisotropic.toml (7 parameters,
rows in the stationary real form, reduced) and data/design_spaces/turbine_generator.toml (9
parameters, the complex form, reduced), the same number of geometries, 13 speeds and 20 modes
each; whole `generate` runs (up-front check excluded), alternating, the fastest of each kept.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from unittest import mock

from torchrotor import dataset

SPACES = Path(__file__).resolve().parents[1] / "data" / "design_spaces"


def run(space: dataset.DesignSpace, n: int, shard_size: int) -> float:
    with tempfile.TemporaryDirectory() as out, mock.patch.object(dataset.DesignSpace, "check"):
        start = time.perf_counter()
        dataset.generate(space, n, out, shard_size=shard_size, progress=False)
        return time.perf_counter() - start


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--samples", type=int, default=32, help="geometries per run (default 32)")
    p.add_argument("--shard-size", type=int, default=16, help="geometries per shard (default 16)")
    p.add_argument("--repeats", type=int, default=2, help="runs of each (default 2)")
    args = p.parse_args()
    spaces = {
        name: dataset.DesignSpace.from_toml(SPACES / f"{name}.toml")
        for name in ("turbine_generator_anisotropic", "turbine_generator")
    }
    for space in spaces.values():
        space.check()
    times: dict[str, list[float]] = {name: [] for name in spaces}
    for _ in range(args.repeats):
        for name, space in spaces.items():
            times[name].append(run(space, args.samples, args.shard_size))
            print(f"  run: {name} {times[name][-1]:.2f} s", flush=True)
    rows = {name: args.samples * space.speed.count for name, space in spaces.items()}
    for name, space in spaces.items():
        t = min(times[name])
        print(f"{name:32} form {space.outputs.form:10} {rows[name]} rows in {t:6.2f} s: {rows[name] / t:6.1f} rows/s")
    a, i = (min(times[n]) for n in spaces)
    print(f"anisotropic / isotropic time per row: {a / i:.2f}x")


if __name__ == "__main__":
    main()
