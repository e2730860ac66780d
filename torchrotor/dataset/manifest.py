"""The manifest: what makes two runs the same dataset (its head), the shards done, and which shards
an earlier run left on disk that this run may keep (resume).
"""

from __future__ import annotations

import hashlib
import json
import math
import platform
from collections.abc import Mapping
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import scipy
import torch

from ..modes.types import RULE
from ..version import __version__
from .files import FORMAT, MANIFEST, ShardRecord, atomic_write, read_manifest, shard_entry
from .schema import MODE_TYPES
from .space import DesignSpace


def _versions() -> dict[str, str]:
    return {
        "torchrotor": __version__,
        "torch": torch.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "pyarrow": pa.__version__,
        "python": platform.python_version(),
    }


def manifest_head(space: DesignSpace, n_samples: int, shard_size: int) -> dict[str, Any]:
    """Everything in the manifest but the shard list: what makes two runs the same dataset."""
    out = space.outputs
    return {
        "format": FORMAT,
        "design_space": space.table,
        "base_rotor": space.base.to_dict(),
        "seed": space.sampling.seed,
        "sampling": space.sampling.method,
        "n_samples": n_samples,
        "shard_size": shard_size,
        "n_shards": math.ceil(n_samples / shard_size),
        "basis": asdict(space.solved_rotor.basis),
        "speeds_rpm": space.speed.rpm.tolist(),  # stratified: the cells' centres; each row has its rpm
        "speed_spacing": space.speed.spacing,
        "outputs": {"modes": out.modes, "cutoff_hz": space.cutoff_hz, "views": list(out.views)},
        "mode_types": {"values": list(MODE_TYPES), "rule": f"{RULE}; null without strain energy"},
        "columns": space.columns,
        "versions": _versions(),
    }


def write_manifest(out: Path, head: Mapping[str, Any], entries: Mapping[int, dict], complete: bool) -> dict:
    estimates = [e.get("max_error_estimate") for e in entries.values()]
    worst = max((w for w in estimates if w is not None), default=None)
    manifest = {
        **head,
        "complete": complete,
        "max_error_estimate": worst,
        "shards": [entries[i] for i in sorted(entries)],
    }
    atomic_write(out / MANIFEST, (json.dumps(manifest, indent=1) + "\n").encode())
    return manifest


def _verified_entry(space: DesignSpace, shard: ShardRecord, values: np.ndarray, data: bytes) -> dict | None:
    """The entry of a shard file the manifest does not list yet, if it is the shard this run would write."""
    try:
        table = pq.read_table(pa.BufferReader(data))
    except (pa.ArrowException, OSError):
        return None
    S = space.speed.count
    if table.column_names != space.columns or table.num_rows != (shard.stop - shard.start) * S:
        return None
    if not np.array_equal(table["sample"].to_numpy(), np.repeat(np.arange(shard.start, shard.stop), S)):
        return None
    for j, name in enumerate(space.parameter_names):
        if not np.array_equal(table[name].to_numpy(), np.repeat(values[shard.start : shard.stop, j], S)):
            return None
    return shard_entry(shard.index, shard.file, shard.start, shard.stop, table, data)


def finished_shards(
    out: Path, head: Mapping[str, Any], shards: list[ShardRecord], space: DesignSpace, values: np.ndarray
) -> dict[int, dict]:
    """Shards already on disk from an earlier run of the same dataset."""
    known: dict[int, dict] = {}
    if (out / MANIFEST).is_file():
        old = read_manifest(out)
        expected = json.loads(json.dumps(head))
        progress = {"complete", "shards", "max_error_estimate"}  # what a run adds, not what defines it
        differ = sorted(k for k in (set(expected) | set(old)) - progress if old.get(k) != expected.get(k))
        if differ:
            raise ValueError(
                f"{out} holds another dataset (it differs in: {', '.join(differ)}); "
                "write to a new directory, or rerun with the settings it was made with"
            )
        known = {entry["index"]: entry for entry in old["shards"]}
    done = {}
    for shard in shards:
        path = out / shard.file
        if not path.is_file():
            continue
        data = path.read_bytes()
        entry = known.get(shard.index)
        if entry is None:  # written, but killed before the manifest listed it
            entry = _verified_entry(space, shard, values, data)
        elif entry["sha256"] != hashlib.sha256(data).hexdigest():
            entry = None
        if entry is not None:
            done[shard.index] = entry
    return done
