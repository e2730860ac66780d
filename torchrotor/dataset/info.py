"""What a dataset directory holds: rows, shards (missing ones), ranges, failed rows by reason."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from ..model import Basis
from ..reports.modes_table import basis_label
from .files import read_manifest, shard_name
from .space import DesignSpace


def info(out_dir: str | os.PathLike, verify: bool = False) -> dict[str, Any]:
    """What a dataset directory holds: rows, shards (missing ones), ranges, failed rows by reason.

    verify: also recompute every shard's checksum (reads every file whole).
    """
    out = Path(out_dir)
    manifest = read_manifest(out)
    entries = {entry["index"]: entry for entry in manifest["shards"]}
    space = DesignSpace.from_worker_dict(manifest)
    names = space.parameter_names
    missing, corrupt, tables = [], [], []
    for index in range(manifest["n_shards"]):
        path = out / shard_name(manifest["seed"], index)
        entry = entries.get(index)
        if entry is None or not path.is_file():
            missing.append(index)
        elif verify and hashlib.sha256(path.read_bytes()).hexdigest() != entry["sha256"]:
            corrupt.append(index)
        else:
            try:
                tables.append(pq.read_table(path, columns=["sample", "rpm", "status", *names]))
            except (pa.ArrowException, OSError):  # unreadable without --verify: corrupt all the same
                corrupt.append(index)
    empty = pa.table(
        {
            "sample": pa.array([], pa.int64()),
            "rpm": pa.array([], pa.float64()),
            "status": pa.array([], pa.string()),
            **{n: pa.array([], pa.float64()) for n in names},
        }
    )
    table = pa.concat_tables(tables) if tables else empty
    status = table["status"].to_numpy(zero_copy_only=False)
    samples = table["sample"].to_numpy()
    failures = []
    for reason in sorted(set(status.tolist()) - {"ok"}):
        hit = status == reason
        failures.append({"status": reason, "rows": int(hit.sum()), "samples": np.unique(samples[hit]).tolist()})

    def observed(column: str) -> list[float | None]:
        data = table[column].to_numpy()
        return [float(data.min()), float(data.max())] if len(data) else [None, None]

    # the basis as the rows were solved (a chosen mesh fixed for the whole box)
    basis = Basis(**{k: v for k, v in manifest["basis"].items() if k in Basis.__dataclass_fields__})
    n_disks = len(manifest["base_rotor"].get("disks", []))
    spans = basis.elements_per_span
    counts: tuple[int, ...] = (
        (int(basis.bending), int(basis.shear))
        if basis.family == "paper"
        else (spans if isinstance(spans, tuple) else (int(spans or 1),))
    )
    chosen_for = space.rotor.basis.tolerance if space.rotor.basis.chosen else None

    return {
        "directory": os.fspath(out),
        "complete": manifest["complete"] and not missing and not corrupt,
        "rows": table.num_rows,
        "expected_rows": manifest["n_samples"] * len(manifest["speeds_rpm"]),
        "shards": len(tables),
        "expected_shards": manifest["n_shards"],
        "missing_shards": missing,
        "corrupt_shards": corrupt,
        "seed": manifest["seed"],
        "sampling": manifest["sampling"],
        "samples": manifest["n_samples"],
        "basis": manifest["basis"],
        "basis_label": basis_label(basis.family, counts, n_disks, basis.n_disk_modes, chosen_for),
        "cutoff_hz": manifest["outputs"]["cutoff_hz"],
        "modes": manifest["outputs"]["modes"],
        "parameters": [
            {
                "name": p.name,
                "paths": list(p.paths),
                "distribution": p.distribution,
                "low": p.low,
                "high": p.high,
                "observed": observed(p.name),
            }
            for p in space.parameters
        ],
        "speed": {
            "rpm_low": space.speed.rpm_low,
            "rpm_high": space.speed.rpm_high,
            "count": space.speed.count,  # per geometry
            "spacing": space.speed.spacing,
            "distinct": int(len(np.unique(table["rpm"].to_numpy()))),  # in the rows present
            "observed": observed("rpm"),
        },
        "failed_rows": int(sum(f["rows"] for f in failures)),
        "failures": failures,
    }


def read_dataset(out_dir: str | os.PathLike, ok_only: bool = False) -> pa.Table:
    """Every row of a dataset as one Arrow table, shards in order (`.to_pandas()` for a
    DataFrame); only the shards its manifest lists, each checked against its sha256.
    ok_only: leave out the rows whose solve failed (status != "ok")."""
    out = Path(out_dir)
    manifest = read_manifest(out)
    tables = []
    for entry in manifest["shards"]:
        data = (out / entry["file"]).read_bytes()
        if hashlib.sha256(data).hexdigest() != entry["sha256"]:
            raise ValueError(f"{out / entry['file']}: does not match its checksum in the manifest")
        tables.append(pq.read_table(pa.BufferReader(data)))
    if not tables:
        raise ValueError(f"{out}: the manifest lists no shards yet")
    table = pa.concat_tables(tables)
    return table.filter(pc.equal(table["status"], "ok")) if ok_only else table
