"""`generate`: sample a design space, solve the shards not already done (here or on Dask) and
keep the manifest current after each, with progress.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..progress import Progress
from ..validation import integer
from .files import remove_temporaries, shard_plan
from .manifest import finished_shards, manifest_head, write_manifest
from .shard import write_shard
from .space import DesignSpace

#: shard sizes this large leave the progress bar and resumption coarse but cost nothing else
DEFAULT_SHARD_SIZE = 64


def generate(
    space: DesignSpace | str | os.PathLike,
    n_samples: int,
    out_dir: str | os.PathLike,
    shard_size: int = DEFAULT_SHARD_SIZE,
    scheduler: Any = None,
    progress: bool = True,
    seed: int | None = None,
    workers: int = 1,
) -> dict[str, Any]:
    """Sample `n_samples` geometries of `space`, solve each at every speed and write the dataset.

    Sample i goes to shard i // shard_size, file `shard-{seed}-{index:05d}.parquet` in out_dir,
    listed with its checksum in `_manifest.json`.  Shards already there (same dataset, checksum
    matching) are kept, so rerunning a killed run finishes it.  scheduler: a Dask distributed
    address ('tcp://host:8786') or Client to run the shards on (workers write the files, so
    out_dir must be reachable from them); None runs them in this process.  seed overrides the
    file's [sampling] seed.  workers > 1 (without a scheduler) solves that many shards at once in
    local processes of one thread each: one batched eig gains nothing from a second thread, two
    one-thread processes run about twice as fast (docs/performance.md).
    Returns the manifest.
    """
    if not isinstance(space, DesignSpace):
        space = DesignSpace.from_toml(space)
    if seed is not None:
        space = space.with_seed(seed)
    n_samples, shard_size = integer(n_samples, "samples", 1), integer(shard_size, "shard_size", 1)
    workers = integer(workers, "workers", 1)
    space.check()
    out = Path(out_dir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    values = space.sample(n_samples)
    head = manifest_head(space, n_samples, shard_size)
    shards = shard_plan(n_samples, shard_size, space.sampling.seed)
    done = finished_shards(out, head, shards, space, values)
    remove_temporaries(out)
    write_manifest(out, head, done, complete=False)

    pending = [s for s in shards if s.index not in done]
    common = {**space.to_dict(), "out_dir": os.fspath(out)}
    jobs = [
        {**common, "index": s.index, "file": s.file, "samples": [s.start, s.stop], "values": values[s.start : s.stop]}
        for s in pending
    ]
    initial = n_samples - sum(s.stop - s.start for s in pending)
    # in a log: a line per shard, with rows/s and the time left
    bar = Progress(
        n_samples,
        space.name or "generate",
        "sample",
        enabled=progress,
        initial=initial,
        every_s=0.0,
        per_unit=("row", space.speed.count),
    )

    def finished(entry: dict) -> None:
        done[entry["index"]] = entry
        write_manifest(out, head, done, complete=False)
        bar.update(entry["samples"][1] - entry["samples"][0])

    with bar:
        if scheduler is None and workers == 1:
            for job in jobs:
                finished(write_shard(job))
        elif scheduler is None:
            _run_in_processes(workers, jobs, finished)
        else:
            _run_on_dask(scheduler, jobs, finished)
    return write_manifest(out, head, done, complete=True)


def _run_on_dask(scheduler: Any, jobs: list[dict], finished: Callable[[dict], None]) -> None:
    from distributed import Client, as_completed

    client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
    futures = client.map(write_shard, jobs, pure=False)
    try:
        for future in as_completed(futures):
            finished(future.result())
    finally:
        client.cancel(futures)
        if client is not scheduler:
            client.close()


def _one_thread() -> None:
    import signal

    import torch

    torch.set_num_threads(1)  # one thread per process: `workers` processes share the cores
    # Ctrl-C is the parent's to handle (it keeps the shards written and says how to resume): a
    # worker finishes its shard instead of printing a traceback
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_in_processes(workers: int, jobs: list[dict], finished: Callable[[dict], None]) -> None:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    context = multiprocessing.get_context("spawn")  # no forked torch state
    with ProcessPoolExecutor(workers, mp_context=context, initializer=_one_thread) as pool:
        futures = [pool.submit(write_shard, job) for job in jobs]
        try:
            for future in as_completed(futures):
                finished(future.result())
        finally:
            for future in futures:
                future.cancel()
