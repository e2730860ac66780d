"""The files of a dataset: shard names and plan, Parquet bytes with fixed writer options (the same
dataset is the same bytes), atomic writes (temporary file, fsync, rename) and the manifest's entries.
"""

from __future__ import annotations

import hashlib
import json
import os
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

FORMAT = "torchrotor-dataset/1"


# Leading underscore: Parquet readers of a directory (pandas, pyarrow, Spark) skip such files.
MANIFEST = "_manifest.json"


_PARQUET_OPTIONS = dict(
    compression="zstd",
    compression_level=3,
    use_dictionary=True,
    write_statistics=True,
    version="2.6",
    data_page_version="1.0",
    store_schema=True,
)


def shard_name(seed: int, index: int) -> str:
    return f"shard-{seed}-{index:05d}.parquet"


@dataclass(frozen=True)
class ShardRecord:
    index: int
    start: int  #: first sample
    stop: int  #: one past the last sample
    file: str


def shard_plan(n_samples: int, shard_size: int, seed: int) -> list[ShardRecord]:
    return [
        ShardRecord(i, start, min(start + shard_size, n_samples), shard_name(seed, i))
        for i, start in enumerate(range(0, n_samples, shard_size))
    ]


def parquet_bytes(table: pa.Table) -> bytes:
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, row_group_size=max(1, table.num_rows), **_PARQUET_OPTIONS)
    return sink.getvalue().to_pybytes()


def atomic_write(path: Path, data: bytes) -> None:
    """Write, fsync, rename: readers and a later run see the old file or the whole new one."""
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")  # hidden: directory readers skip it
    try:
        with open(tmp, "wb") as file:
            file.write(data)
            file.flush()
            os.fsync(file.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    try:  # make the rename itself durable
        fd = os.open(path.parent, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def remove_temporaries(out: Path) -> None:
    for pattern in (".shard-*.tmp", f".{MANIFEST}.*.tmp"):
        for stale in out.glob(pattern):
            stale.unlink(missing_ok=True)


def shard_entry(index: int, file: str, start: int, stop: int, table: pa.Table, data: bytes) -> dict[str, Any]:
    failed = table.num_rows - int(np.count_nonzero(table["status"].to_numpy(zero_copy_only=False) == "ok"))
    estimates = table["error_estimate"].to_numpy(zero_copy_only=False).astype(float)
    worst = float(np.nanmax(estimates)) if np.isfinite(estimates).any() else None
    return {
        "index": index,
        "file": file,
        "samples": [start, stop],
        "rows": table.num_rows,
        "failed_rows": failed,
        "max_error_estimate": worst,
        "sha256": hashlib.sha256(data).hexdigest(),
    }


def read_manifest(out_dir: str | os.PathLike) -> dict[str, Any]:
    path = Path(out_dir) / MANIFEST
    if not path.is_file():
        raise ValueError(f"{out_dir}: not a dataset directory (no {MANIFEST})")
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as err:  # a truncated or overwritten manifest
        raise ValueError(f"{path}: not a readable manifest ({err})") from None
