"""Dataset generation throughput against the bare solver, on the shipped design space.

    python benchmarks/dataset_throughput.py [--samples 48] [--shard-size 24] [--repeats 2]

Both sides solve the same geometries at the same 13 speeds in the same batches (one `solve`
per shard): "bare" is `torchrotor.solve` on rotors built beforehand; "generate" is the whole
`torchrotor.dataset.generate` (rotors from the samples, mode selection and types, Parquet,
checksums, manifest; its one-time up-front check of the space is timed on its own).  The runs
alternate and the fastest of each is kept (the machine may be shared); the time generate
spends outside `solve` within its own run is the overhead least disturbed by other load.  The
plate modes of each new disk are cached by hub/rim ratio, so the cache is emptied before every
run.

numpy's BLAS serves only small per-disk problems (the Gauss-Legendre rule of the plate modes);
threaded OpenBLAS spins badly on a busy small machine, so it runs on one thread here unless
OPENBLAS_NUM_THREADS is set (the solver's own linear algebra is torch's and keeps every core).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy is imported

import argparse
import tempfile
import time
from pathlib import Path
from unittest import mock

import torch

from torchrotor import PAPER_BASIS, dataset, solve
from torchrotor.analyses.modal import solve_form
from torchrotor.basis import disk as disk_basis
from torchrotor.basis import plate_roots

SPACE = Path(__file__).resolve().parents[1] / "data" / "design_spaces" / "turbine_generator.toml"


class Clock:
    """Wall-clock seconds of a block."""

    def __enter__(self):
        self.wall = -time.perf_counter()
        return self

    def __exit__(self, *exc):
        self.wall += time.perf_counter()


def clear_plate_caches() -> None:
    """Every new disk computes its plate modes afresh, as in a first run."""
    plate_roots._unit_modes.cache_clear()
    plate_roots._LARGEST.clear()
    disk_basis._BLOCKS.clear()


def bare(space: dataset.DesignSpace, rotors, shard_size: int) -> Clock:
    clear_plate_caches()
    rpm = torch.as_tensor(space.speed.rpm)
    with Clock() as clock:
        for i in range(0, len(rotors), shard_size):
            solve(rotors[i : i + shard_size], rpm=rpm, cutoff_hz=space.cutoff_hz)
    return clock


def generation(space: dataset.DesignSpace, n: int, shard_size: int) -> tuple[Clock, float]:
    """The whole run, and the wall time spent inside solve() during it."""
    clear_plate_caches()
    inside = [0.0]

    def timed_solve(*args, **kwargs):
        start = time.perf_counter()
        try:
            return solve_form(*args, **kwargs)
        finally:
            inside[0] += time.perf_counter() - start

    with (
        tempfile.TemporaryDirectory() as out,
        mock.patch.object(dataset.DesignSpace, "check"),
        mock.patch.object(dataset.shard, "solve_form", timed_solve),
        Clock() as clock,
    ):
        dataset.generate(space, n, out, shard_size=shard_size, progress=False)
    return clock, inside[0]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--samples", type=int, default=48, help="geometries per run (default 48)")
    p.add_argument("--shard-size", type=int, default=24, help="geometries per shard and per solve (default 24)")
    p.add_argument("--repeats", type=int, default=2, help="runs of each kind (default 2)")
    p.add_argument("--space", default=str(SPACE), help="design-space file (default: the shipped one)")
    args = p.parse_args()

    space = dataset.DesignSpace.from_toml(args.space)
    start = time.perf_counter()
    space.check()
    check_time = time.perf_counter() - start
    rotors = [space.rotor_at(v) for v in space.sample(args.samples)]
    rows = args.samples * space.speed.count
    b = space.solved_rotor.basis
    print(
        f"{Path(args.space).name}: {len(space.parameters)} parameters, {args.samples} geometries x "
        f"{space.speed.count} speeds = {rows} rows, shards of {args.shard_size}, basis {b.family}, elements per span"
        f" {b.elements_per_span}, ND = {b.n_disk_modes}, {space.outputs.modes} modes;"
        f" torch threads {torch.get_num_threads()}, "
        f"OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}"
    )
    bare(space, rotors[:2], args.shard_size)  # warm-up: first-call costs of torch and the thread pool
    runs = []
    for _ in range(args.repeats):
        plain = bare(space, rotors, args.shard_size)
        whole, inside = generation(space, args.samples, args.shard_size)
        runs.append((plain, whole, inside))
        print(f"  run: bare {plain.wall:.2f} s, generate {whole.wall:.2f} s (in solve {inside:.2f} s)", flush=True)
    t_bare = min(plain.wall for plain, _, _ in runs)
    t_gen, t_inside = min((whole.wall, inside) for _, whole, inside in runs)
    for name, t in (("bare solve", t_bare), ("generate", t_gen)):
        print(f"{name:10}  {t:7.2f} s  {rows / t:8.1f} rows/s  {args.samples / t:7.2f} geometries/s")
    print(
        f"generation overhead (goal <= 10 %): {100 * (t_gen / t_inside - 1):+.1f} % outside solve() in the run, "
        f"{100 * (t_gen / t_bare - 1):+.1f} % against the bare run"
    )
    # converged by default (issue 11): the same samples on the paper's 26/10/2, generated side by side
    paper = dataset.DesignSpace.from_dict({**space.table, "basis": dict(PAPER_BASIS)}, base=space.base)
    pairs = []
    for _ in range(args.repeats):
        default_run, _ = generation(space, args.samples, args.shard_size)
        paper_run, _ = generation(paper, args.samples, args.shard_size)
        pairs.append((default_run.wall, paper_run.wall))
        print(f"  run: converged default {default_run.wall:.2f} s, paper 26/10/2 {paper_run.wall:.2f} s", flush=True)
    t_default, t_paper = min(d for d, _ in pairs), min(p for _, p in pairs)
    print(
        f"converged default {rows / t_default:8.1f} rows/s, paper 26/10/2 {rows / t_paper:8.1f} rows/s: "
        f"time ratio {t_default / t_paper:.2f}x (goal <= 1.0x, limit 1.25x)"
    )
    print(f"up-front check of the space: {check_time:.2f} s (once per run)")
    minutes = (1e5 / (rows / t_gen) + check_time) / 60
    print(f"100 000 rows ({1e5 / space.speed.count:.0f} geometries): {minutes:.1f} min at this rate")


if __name__ == "__main__":
    main()
