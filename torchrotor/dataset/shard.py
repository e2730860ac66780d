"""One shard: its geometries solved at every speed (in bounded batches, a failing geometry kept
with its reason) and laid out as an Arrow table of rows; `write_shard` is the unit of work.
"""

from __future__ import annotations

import typing
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import torch

from ..analyses.modal import solve_form
from ..model import Rotor
from ..modes.base import SolvedModes
from ..modes.stationary import StationaryModes
from ..modes.types import mode_types
from ..validation import RotorValidationError
from .files import atomic_write, parquet_bytes, shard_entry
from .schema import MODE_TYPES
from .space import DesignSpace

#: state matrices (geometries x speeds) per solve call: bounds memory, fixed so chunks (and
#: therefore results) do not depend on the machine
MATRICES_PER_SOLVE = 2048


def _mode_types(modes: SolvedModes) -> torch.Tensor:
    """0 shaft / 1 coupled / 2 disk (MODE_TYPES, the rule of torchrotor.analyses.campbell.mode_types),
    -1 where there is no strain energy (rigid-body modes)."""
    energy = modes.strain_energy_fractions()
    return torch.where(energy[..., 0].isnan(), -1, mode_types(modes, energy).to(torch.int64))


def _solve_geometries(
    space: DesignSpace, rotors: list[Rotor], rpm: np.ndarray
) -> tuple[dict[str, np.ndarray], list[str | None]]:
    """The output arrays (geometries, speeds, modes) by column pattern, and per geometry why its
    solve failed (None if it did not; solve reports a member that fails numerically this way)."""
    out = space.outputs
    solved = solve_form(rotors, rpm=torch.as_tensor(rpm), form=out.form, cutoff_hz=space.cutoff_hz)
    modes = solved.lowest(out.modes)
    result = {
        "f{k}_hz": modes.shaft_view_hz,
        "whirl{k}": modes.whirl,
        "zeta{k}": modes.damping_ratio,
        "type{k}": _mode_types(modes),
        "error_estimate": modes.error_estimate().amax(-1),
    }
    if "forward{k}" in out.patterns:  # the orbit's forward share: 1 forward, 0 backward, 1/2 a line
        result["forward{k}"] = typing.cast(StationaryModes, modes).forward_fraction
    if "rotating" in out.views:
        result["f{k}_rot_hz"] = modes.rotating_hz
    if "disk" in out.views:
        disk = modes.disk_view_hz
        result["f{k}_disk_plus_hz"], result["f{k}_disk_minus_hz"] = disk[..., 0], disk[..., 1]
    reasons = list(solved.failure_reasons or (None,) * len(rotors))
    return {key: value.cpu().numpy() for key, value in result.items()}, reasons


def _first_line(text: str) -> str:
    lines = text.strip().splitlines()
    return lines[0] if lines else ""


def _reason(err: BaseException) -> str:
    message = _first_line(str(err))
    return f"{type(err).__name__}: {message}" if message else type(err).__name__


def shard_table(space: DesignSpace, samples: Sequence[int], values: np.ndarray, shard: int = 0) -> pa.Table:
    """The rows of the geometries `samples` (global indices) at `values` (geometries, parameters),
    at the speeds of shard number `shard` (SpeedGrid.shard_rpm).

    A geometry whose rotor or solve fails gets its reason in `status` and null results.  When a
    batched solve fails, its geometries are solved one at a time to find the failing ones.
    """
    rpm = space.speed.shard_rpm(space.sampling.seed, shard)
    G, S, n = len(samples), len(rpm), space.outputs.modes
    status = np.full((G, S), "ok", dtype=object)
    results: dict[str, np.ndarray] = {}
    rotors: dict[int, Rotor] = {}
    for g, point in enumerate(values):
        try:
            rotors[g] = space.rotor_at(point)
        except RotorValidationError as err:
            status[g] = f"invalid rotor: {err}"

    def store(members: list[int]) -> None:
        part, reasons = _solve_geometries(space, [rotors[g] for g in members], rpm)
        for key, value in part.items():
            results.setdefault(key, np.full((G, S, n)[: value.ndim], np.nan))[members] = value
        for g, reason in zip(members, reasons):
            if reason is not None:
                status[g] = f"solve failed: {_first_line(reason)}"

    built = list(rotors)
    chunk = max(1, MATRICES_PER_SOLVE // S)
    for start in range(0, len(built), chunk):
        members = built[start : start + chunk]
        try:
            store(members)
        except Exception:
            for g in members:
                try:
                    store([g])
                except Exception as err:
                    status[g] = f"solve failed: {_reason(err)}"
    if results:
        finite = np.isfinite(results["f{k}_hz"]).all(-1) & np.isfinite(results["zeta{k}"]).all(-1)
        status[(status == "ok") & ~finite] = "non-finite eigenvalues"
    failed = (status != "ok").reshape(-1)

    columns: dict[str, pa.Array] = {
        "sample": pa.array(np.repeat(np.asarray(samples, dtype=np.int64), S)),
        **{p.name: pa.array(np.repeat(values[:, j], S)) for j, p in enumerate(space.parameters)},
        "rpm": pa.array(np.tile(rpm, G)),
        "status": pa.array(status.reshape(-1).tolist(), type=pa.string()),
        # relative error bound of the row's modes against the continuum (Modes.error_estimate)
        "error_estimate": pa.array(results.get("error_estimate", np.full((G, S), np.nan)).reshape(-1), mask=failed),
    }
    types = pa.array(MODE_TYPES)
    for pattern in space.outputs.patterns:
        quantity = results.get(pattern, np.full((G, S, n), np.nan))  # all geometries failed: all null
        for k in range(1, n + 1):
            data = quantity[..., k - 1].reshape(-1)
            if pattern == "whirl{k}":
                column = pa.array(np.nan_to_num(data).astype(np.int8), mask=failed)
            elif pattern == "type{k}":
                codes = np.nan_to_num(data, nan=-1).astype(np.int8)
                column = pa.DictionaryArray.from_arrays(pa.array(codes, mask=failed | (codes < 0)), types)
            else:
                column = pa.array(data, mask=failed)
            columns[pattern.format(k=k)] = column
    return pa.table(columns)


def write_shard(job: Mapping[str, Any]) -> dict[str, Any]:
    """Solve and write one shard: the unit of work (locally or on a Dask worker).

    `job` holds the design space (DesignSpace.to_dict()), the shard's index, file name, sample
    range and parameter values, and the output directory.  Returns the shard's manifest entry.
    """
    space = DesignSpace.from_worker_dict(job)
    start, stop = job["samples"]
    table = shard_table(space, range(start, stop), np.asarray(job["values"], dtype=np.float64), job["index"])
    data = parquet_bytes(table)
    atomic_write(Path(job["out_dir"]) / job["file"], data)
    return shard_entry(job["index"], job["file"], start, stop, table, data)
