"""Datasets of coupled natural frequencies over a design space of rotors and spin speeds.

A design space (TOML) names a base rotor file and the numbers that vary; `generate` samples it
(scrambled Sobol or Latin hypercube, seeded), solves every geometry at every speed of the speed
grid in batches and writes Parquet shards plus a manifest.  The format, the design-space keys
and how to read, resume and distribute are in docs/datasets.md.

Guarantees:
  * the same design space, seed, sample count and shard size give the same files, byte for byte
    (no timestamps or paths inside; fixed Parquet writer options), locally or on Dask;
  * every file is written atomically (temporary file, fsync, rename), so a run killed at any
    point loses nothing written before, and the same command started again finishes the rest;
  * a geometry whose solve fails is kept, with its reason in `status` and null results.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import numbers
import os
import platform
import re
import tomllib
import uuid
import warnings
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, fields, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import scipy
import torch
from scipy.stats import qmc

from .assembly import assemble
from .basis import refine
from .batch import RotorBatch
from .campbell import DISK_SHARE_DISK, DISK_SHARE_SHAFT, MOMENT_CANCEL, mode_types
from .model import Basis, Rotor
from .modes import Modes
from .progress import Progress
from .solve import RPM, _check_small_strain, solve
from .validation import NO_VALUE, RotorValidationError, integer, is_integer, is_number, join, to_float, to_int

__all__ = [
    "DesignSpace",
    "Parameter",
    "SpeedGrid",
    "Outputs",
    "Sampling",
    "generate",
    "info",
    "shard_table",
    "write_shard",
    "read_manifest",
    "MODE_TYPES",
    "MANIFEST",
]

FORMAT = "torchrotor-dataset/1"
# Leading underscore: Parquet readers of a directory (pandas, pyarrow, Spark) skip such files.
MANIFEST = "_manifest.json"
DISTRIBUTIONS = ("uniform", "log-uniform")
METHODS = ("sobol", "lhs")
VIEWS = ("shaft", "rotating", "disk")
#: `type{k}` column values; stored dictionary-encoded with these codes 0, 1, 2
MODE_TYPES = ("shaft", "coupled", "disk")  # codes 0, 1, 2 of torchrotor.campbell.mode_types
#: every corner of the box is checked up to this many parameters; above it, a sparser set
FULL_CORNER_CHECK = 12
SPARSE_CHECK_POINTS = 2048
#: state matrices (geometries x speeds) per solve call: bounds memory, fixed so chunks (and
#: therefore results) do not depend on the machine
MATRICES_PER_SOLVE = 2048
#: shard sizes this large leave the progress bar and resumption coarse but cost nothing else
DEFAULT_SHARD_SIZE = 64

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_RESERVED = re.compile(r"(sample|rpm|status|f\d+_.*|whirl\d+|zeta\d+|type\d+)\Z")

_PARQUET_OPTIONS = dict(
    compression="zstd",
    compression_level=3,
    use_dictionary=True,
    write_statistics=True,
    version="2.6",
    data_page_version="1.0",
    store_schema=True,
)


# --- reading the design-space file --------------------------------------------------------------


def _check_keys(table: Any, where: str, allowed: Sequence[str], required: Sequence[str] = ()) -> Mapping:
    if not isinstance(table, Mapping):
        raise RotorValidationError(where or "(top level)", table, "must be a table")
    for key in table:
        if key not in allowed:
            raise RotorValidationError(
                join(where, key), NO_VALUE, f"unknown key (expected one of: {', '.join(allowed)})"
            )
    for key in required:
        if key not in table:
            raise RotorValidationError(join(where, key), NO_VALUE, "missing required key")
    return table


def _real(table: Mapping, key: str, where: str, default: Any = NO_VALUE) -> float:
    value = table.get(key, default)
    if not is_number(value) or not math.isfinite(to_float(value)):  # numpy and 0-d torch too; not bools
        raise RotorValidationError(join(where, key), value, "must be a finite number")
    return to_float(value)


def _int(table: Mapping, key: str, where: str, default: Any, minimum: int) -> int:
    value = table.get(key, default)
    if not is_integer(value):  # numpy and 0-d torch integers too; not bools
        raise RotorValidationError(join(where, key), value, "must be an integer")
    if to_int(value) < minimum:
        raise RotorValidationError(join(where, key), value, f"must be at least {minimum}")
    return to_int(value)


def _choice(table: Mapping, key: str, where: str, default: str, choices: Sequence[str]) -> str:
    value = table.get(key, default)
    if value not in choices:
        raise RotorValidationError(join(where, key), value, f"must be one of: {', '.join(choices)}")
    return value


@dataclass(frozen=True)
class Parameter:
    """One sampled number, written to every rotor path in `paths` (a tied group)."""

    name: str
    paths: tuple[str, ...]
    low: float
    high: float
    distribution: str = "uniform"

    @classmethod
    def from_dict(cls, table: Any, where: str) -> Parameter:
        _check_keys(table, where, ("name", "paths", "low", "high", "distribution"), ("name", "paths", "low", "high"))
        name = table["name"]
        if not isinstance(name, str) or not _NAME.match(name):
            raise RotorValidationError(f"{where}.name", name, "must be an identifier (letters, digits, _)")
        if _RESERVED.match(name):
            raise RotorValidationError(f"{where}.name", name, "is the name of an output column")
        paths = table["paths"]
        if not isinstance(paths, list) or not paths or not all(isinstance(p, str) and p for p in paths):
            # a bare string is refused too: the schema says a list, even for one path
            raise RotorValidationError(
                f"{where}.paths",
                table["paths"],
                'must be a non-empty list of rotor paths such as ["disks[0].rim_radius"]',
            )
        low, high = _real(table, "low", where), _real(table, "high", where)
        if not low < high:
            raise RotorValidationError(f"{where}.high", high, f"must be > low ({low!r})")
        distribution = _choice(table, "distribution", where, "uniform", DISTRIBUTIONS)
        if distribution == "log-uniform" and low <= 0:
            raise RotorValidationError(f"{where}.low", low, "must be > 0 for a log-uniform distribution")
        return cls(name, tuple(paths), low, high, distribution)

    def values(self, unit: np.ndarray) -> np.ndarray:
        """Map points of [0, 1) to the range (clipped, so round-off never leaves it)."""
        if self.distribution == "uniform":
            x = self.low + unit * (self.high - self.low)
        else:
            lo, hi = math.log(self.low), math.log(self.high)
            x = np.exp(lo + unit * (hi - lo))
        return np.clip(x, self.low, self.high)


@dataclass(frozen=True)
class SpeedGrid:
    """`count` evenly spaced spin speeds from rpm_low to rpm_high, both included."""

    rpm_low: float
    rpm_high: float
    count: int

    @classmethod
    def from_dict(cls, table: Any, where: str = "speed") -> SpeedGrid:
        _check_keys(table, where, ("rpm_low", "rpm_high", "count"), ("rpm_low", "rpm_high", "count"))
        low, high = _real(table, "rpm_low", where), _real(table, "rpm_high", where)
        if low < 0:
            raise RotorValidationError(f"{where}.rpm_low", low, "must be >= 0")
        if high < low:
            raise RotorValidationError(f"{where}.rpm_high", high, f"must be >= rpm_low ({low!r})")
        count = _int(table, "count", where, NO_VALUE, 1)
        if count == 1 and high != low:
            raise RotorValidationError(f"{where}.count", count, "one speed needs rpm_high = rpm_low")
        return cls(low, high, count)

    @property
    def rpm(self) -> np.ndarray:
        return np.linspace(self.rpm_low, self.rpm_high, self.count)


@dataclass(frozen=True)
class Outputs:
    """What each row keeps: the `modes` lowest by |shaft-view frequency| (both whirl directions)."""

    modes: int = 20
    cutoff_hz: float | None = None  #: reduced solve (solve(..., cutoff_hz=)); None = full solve
    views: tuple[str, ...] = ("shaft",)

    @classmethod
    def from_dict(cls, table: Any, where: str = "outputs") -> Outputs:
        _check_keys(table, where, ("modes", "cutoff_hz", "views"))
        modes = _int(table, "modes", where, cls.modes, 1)
        cutoff = None
        if "cutoff_hz" in table:
            cutoff = _real(table, "cutoff_hz", where)
            if cutoff <= 0:
                raise RotorValidationError(f"{where}.cutoff_hz", cutoff, "must be positive")
        views = table.get("views", list(cls.views))
        if (
            not isinstance(views, list)
            or not views
            or any(v not in VIEWS for v in views)
            or len(set(views)) != len(views)
        ):
            raise RotorValidationError(
                f"{where}.views", views, f"must be a list of distinct views from: {', '.join(VIEWS)}"
            )
        return cls(modes, cutoff, tuple(views))

    @property
    def patterns(self) -> list[str]:
        """Per-mode column names, '{k}' standing for the mode number 1..modes."""
        names = {"shaft": ["f{k}_hz"], "rotating": ["f{k}_rot_hz"], "disk": ["f{k}_disk_plus_hz", "f{k}_disk_minus_hz"]}
        return [p for view in VIEWS if view in self.views for p in names[view]] + ["whirl{k}", "zeta{k}", "type{k}"]

    def columns(self) -> list[str]:
        return [p.format(k=k) for p in self.patterns for k in range(1, self.modes + 1)]


@dataclass(frozen=True)
class Sampling:
    method: str = "sobol"
    seed: int = 0

    @classmethod
    def from_dict(cls, table: Any, where: str = "sampling") -> Sampling:
        _check_keys(table, where, ("method", "seed"))
        return cls(_choice(table, "method", where, cls.method, METHODS), _int(table, "seed", where, cls.seed, 0))

    def unit_points(self, n: int, d: int) -> np.ndarray:
        """n points of [0, 1)^d.  Sobol point i depends only on the seed and i (not on n)."""
        if self.method == "sobol":
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", "The balance properties of Sobol' points", UserWarning)
                return qmc.Sobol(d, scramble=True, rng=self.seed).random(n)
        return qmc.LatinHypercube(d, rng=self.seed).random(n)


def _plain(value: Any) -> Any:
    """A design-space table with numpy scalars and 0-d torch tensors replaced by Python ints and
    floats (their float64 values), tables and arrays copied; anything else as it is (refused later)."""
    if isinstance(value, Mapping):
        return {key: _plain(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        items = [_plain(item) for item in value]
        return items if isinstance(value, list) else tuple(items)
    if is_integer(value):
        return value if type(value) is int else to_int(value)
    if is_number(value):
        return value if type(value) in (int, float) else to_float(value)
    return value


def _concrete_paths(rotor: Rotor, path: str) -> list[str]:
    """'bearings[*].k' -> ['bearings[0].k', ...], to find paths two parameters both set."""
    if "[*]" not in path:
        return [path]
    head = path[: path.index("[*]")]
    count = len(rotor.get(head))
    return [p for i in range(count) for p in _concrete_paths(rotor, path.replace("[*]", f"[{i}]", 1))]


@dataclass(frozen=True, eq=False)
class DesignSpace:
    """A base rotor, the parameters that vary (a box), the speed grid, the outputs, the sampling."""

    base: Rotor  #: the base rotor file's rotor, before the [basis] override
    parameters: tuple[Parameter, ...]
    speed: SpeedGrid
    outputs: Outputs = Outputs()
    sampling: Sampling = Sampling()
    name: str = ""
    description: str = ""
    table: Mapping[str, Any] | None = None  #: the design-space file as parsed
    source: str | None = None  #: the file it came from, for messages

    TOP_LEVEL = ("name", "description", "base", "basis", "parameters", "speed", "outputs", "sampling")

    @classmethod
    def from_toml(cls, path: str | os.PathLike) -> DesignSpace:
        """Read a design-space file; `base` is relative to the file.  Errors name the file."""
        path = Path(path)
        try:
            table = tomllib.loads(path.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as err:
            raise RotorValidationError("", NO_VALUE, f"not valid TOML ({err})", source=os.fspath(path)) from None
        try:
            return cls.from_dict(table, base_dir=path.parent, source=os.fspath(path))
        except RotorValidationError as err:
            raise (err if err.source else err.in_file(path)) from None

    @classmethod
    def from_dict(
        cls,
        table: Mapping[str, Any],
        base: Rotor | None = None,
        base_dir: str | os.PathLike = ".",
        source: str | None = None,
    ) -> DesignSpace:
        """Build from a parsed file; `base` (the base rotor) spares reading the `base` file (Dask workers)."""
        table = _plain(table)  # numpy and torch numbers as Python ones: the table goes into the manifest (JSON)
        _check_keys(table, "", cls.TOP_LEVEL, ("base", "parameters", "speed"))
        for key in ("name", "description", "base"):
            if key in table and not isinstance(table[key], str):
                raise RotorValidationError(key, table[key], "must be a string")
        if base is None:
            file = Path(base_dir) / table["base"]
            if not file.is_file():
                raise RotorValidationError("base", table["base"], f"no such rotor file ({file})")
            base = Rotor.from_toml(file)
        raw = table["parameters"]
        if not isinstance(raw, list) or not raw:
            raise RotorValidationError("parameters", NO_VALUE, "needs at least one [[parameters]] table")
        parameters = tuple(Parameter.from_dict(p, f"parameters[{i}]") for i, p in enumerate(raw))
        space = cls(
            base,
            parameters,
            SpeedGrid.from_dict(table["speed"]),
            Outputs.from_dict(table.get("outputs", {})),
            Sampling.from_dict(table.get("sampling", {})),
            table.get("name", ""),
            table.get("description", ""),
            table,
            source,
        )
        space._check_parameters()  # also applies (and so validates) [basis]
        return space

    def with_seed(self, seed: int) -> DesignSpace:
        """The same space sampled with another seed."""
        seed = _int({"seed": seed}, "seed", "sampling", NO_VALUE, 0)
        return replace(self, sampling=Sampling(self.sampling.method, seed))

    @cached_property
    def rotor(self) -> Rotor:
        """The base rotor with the design space's [basis] override applied."""
        override = (self.table or {}).get("basis", {})
        _check_keys(override, "basis", [f.name for f in fields(Basis)])
        return self.base.with_basis(**override) if override else self.base

    @cached_property
    def solved_rotor(self) -> Rotor:
        """`rotor` with its mesh fixed for the whole box, if its basis is chosen for a tolerance:
        per span the most elements any point of the box needs (its corners, see `check`) at the
        highest frequency ceiling of the base, all-low and all-high rotors.  Every sample is
        solved on this one basis, so a row does not depend on its shard."""
        rotor = self.rotor
        if not rotor.basis.chosen:
            return rotor
        lows, highs = (np.array([getattr(p, end) for p in self.parameters]) for end in ("low", "high"))
        extremes = RotorBatch.stack([rotor, self._at(lows), self._at(highs)])
        from .basis.local import LocalShaftBasis

        ceiling = refine.frequency_ceiling(assemble(extremes, shaft_basis=LocalShaftBasis(extremes, 1))).max()
        corners = RotorBatch.stack([self._at(point) for point in self._box_points()[0]])
        counts = refine.elements_per_span(corners, ceiling.expand(len(corners)), rotor.basis.tolerance)
        return rotor.with_basis(elements_per_span=counts)

    @property
    def cutoff_hz(self) -> float | str | None:
        """What the rows are solved with (solve's cutoff_hz): [outputs] cutoff_hz if given, else
        each rotor's reduction at its frequency ceiling if the basis is chosen for a tolerance
        (the mesh `solved_rotor` fixes is still that choice), else the full problem."""
        if self.outputs.cutoff_hz is not None:
            return self.outputs.cutoff_hz
        return "ceiling" if self.rotor.basis.chosen else None

    def _at(self, values: Sequence[float], rotor: Rotor | None = None) -> Rotor:
        """`rotor` (default: the base with [basis] applied) with the parameters set to `values`."""
        rotor = self.rotor if rotor is None else rotor
        return rotor.with_values({path: float(v) for p, v in zip(self.parameters, values) for path in p.paths})

    def _box_points(self):
        """The points `check` validates: every corner, or (many parameters) a sparse set; and
        whether that is every corner."""
        lows = np.array([p.low for p in self.parameters])
        highs = np.array([p.high for p in self.parameters])
        d = len(lows)
        if d <= FULL_CORNER_CHECK:
            return [
                np.where(np.array(bits, dtype=bool), highs, lows) for bits in itertools.product((0, 1), repeat=d)
            ], True
        eye = np.eye(d, dtype=bool)
        corners = [lows, highs, *np.where(eye, highs, lows), *np.where(eye, lows, highs)]
        inner = Sampling("sobol", 0).unit_points(SPARSE_CHECK_POINTS, d)
        return corners + list(lows + inner * (highs - lows)), False

    def _check_parameters(self) -> None:
        rotor, owner = self.rotor, {}
        names = Counter(p.name for p in self.parameters)
        for i, p in enumerate(self.parameters):
            if names[p.name] > 1:
                raise RotorValidationError(f"parameters[{i}].name", p.name, "is used by another parameter")
            for j, path in enumerate(p.paths):
                where = f"parameters[{i}].paths[{j}]"
                if path.split(".")[0].split("[")[0] == "basis":
                    raise RotorValidationError(where, path, "the basis is fixed per dataset (set it in [basis])")
                try:
                    value = rotor.get(path)
                except RotorValidationError as err:
                    raise RotorValidationError(where, path, f"not a path of the base rotor ({err})") from None
                values = value if isinstance(value, tuple) else (value,)
                if not values:
                    raise RotorValidationError(where, path, "names no entries in the base rotor")
                if any(isinstance(v, bool) or not isinstance(v, numbers.Real) for v in values if v is not None):
                    raise RotorValidationError(where, path, "must name a number")
                for concrete in _concrete_paths(rotor, path):
                    if concrete in owner:
                        raise RotorValidationError(where, path, f"sets {concrete}, which {owner[concrete]} also sets")
                    owner[concrete] = f"parameters[{i}] ({p.name})"

    # --- samples and rotors ---

    @property
    def parameter_names(self) -> list[str]:
        return [p.name for p in self.parameters]

    @property
    def columns(self) -> list[str]:
        return ["sample", *self.parameter_names, "rpm", "status", "error_estimate", *self.outputs.columns()]

    def sample(self, n: int) -> np.ndarray:
        """The first n samples, (n, parameters), in the parameters' units."""
        n = integer(n, "n", 0)
        unit = self.sampling.unit_points(n, len(self.parameters))
        return np.column_stack([p.values(unit[:, j]) for j, p in enumerate(self.parameters)])

    def rotor_at(self, values: Sequence[float]) -> Rotor:
        """The rotor at one point of the box (one value per parameter, in order)."""
        return self._at(values, self.solved_rotor)

    def check(self) -> None:
        """Refuse, before any work, a space whose ranges allow rotors that are not valid.

        Rotor validity is not monotone in general, but the rules a box of a rotor's numbers
        breaks (a hub smaller than the shaft under it, disks running into each other, a bore
        wider than its section) are monotone in each number, so every corner of the box is
        built and validated (up to FULL_CORNER_CHECK parameters; above that, the corners next
        to the all-low and all-high ones plus SPARSE_CHECK_POINTS Sobol points).  Each sample
        is validated again when it is built; one that fails anyway is recorded, not fatal.
        Then a trial solve of the base rotor checks that the outputs exist.
        """
        points, full = self._box_points()
        omega_high = torch.tensor([[self.speed.rpm_high * RPM]], dtype=torch.float64)
        for point in points:
            at = lambda: ", ".join(f"{p.name} = {v!r}" for p, v in zip(self.parameters, point.tolist()))  # noqa: E731
            try:
                rotor = self._at(point)
            except RotorValidationError as err:
                raise RotorValidationError(
                    "parameters",
                    NO_VALUE,
                    f"the {'corner' if full else 'point'} ({at()}) is not a valid rotor: {err}",
                    source=self.source,
                ) from None
            try:  # centrifugal strain grows with radius and density, falls with E: corners bound it
                _check_small_strain(RotorBatch.stack(rotor), omega_high)
            except ValueError as err:
                raise RotorValidationError(
                    "speed.rpm_high",
                    self.speed.rpm_high,
                    f"at the {'corner' if full else 'point'} ({at()}): {err}",
                    source=self.source,
                ) from None
        modes = solve(self.solved_rotor, rpm=[self.speed.rpm_high], cutoff_hz=self.cutoff_hz)
        if modes.n_modes < self.outputs.modes:
            raise RotorValidationError(
                "outputs.modes",
                self.outputs.modes,
                f"the solve gives only {modes.n_modes} modes with this basis",
                source=self.source,
            )

    def to_dict(self) -> dict[str, Any]:
        """What a worker needs to rebuild this space (plain JSON types)."""
        table = dict(self.table or {})
        table["sampling"] = asdict(self.sampling)
        # the mesh the whole box is solved on, chosen once here (it builds every corner)
        counts = self.solved_rotor.basis.elements_per_span
        return {
            "design_space": table,
            "base_rotor": self.base.to_dict(),
            "elements_per_span": list(counts) if isinstance(counts, tuple) else counts,
        }

    @classmethod
    def from_worker_dict(cls, data: Mapping[str, Any]) -> DesignSpace:
        space = cls.from_dict(data["design_space"], base=Rotor.from_dict(data["base_rotor"]))
        if space.rotor.basis.chosen and data.get("elements_per_span") is not None:
            space.__dict__["solved_rotor"] = space.rotor.with_basis(elements_per_span=data["elements_per_span"])
        return space


# --- solving one shard ---------------------------------------------------------------------------


def _mode_types(modes: Modes) -> torch.Tensor:
    """0 shaft / 1 coupled / 2 disk (MODE_TYPES, the rule of torchrotor.campbell.mode_types),
    -1 where there is no strain energy (rigid-body modes)."""
    energy = modes.strain_energy_fractions()
    return torch.where(energy[..., 0].isnan(), -1, mode_types(modes, energy).to(torch.int64))


def _solve_geometries(
    space: DesignSpace, rotors: list[Rotor], samples: list[int], fail_samples: frozenset[int]
) -> tuple[dict[str, np.ndarray], list[str | None]]:
    """The output arrays (geometries, speeds, modes) by column pattern, and per geometry why its
    solve failed (None if it did not; solve reports a member that fails numerically this way)."""
    injected = fail_samples.intersection(samples)
    if injected:
        raise RuntimeError(f"injected failure of sample {min(injected)} (test hook)")
    out = space.outputs
    solved = solve(rotors, rpm=torch.as_tensor(space.speed.rpm), cutoff_hz=space.cutoff_hz)
    modes = solved.lowest(out.modes)
    result = {
        "f{k}_hz": modes.shaft_view_hz,
        "whirl{k}": modes.whirl,
        "zeta{k}": modes.damping_ratio,
        "type{k}": _mode_types(modes),
        "error_estimate": modes.error_estimate().amax(-1),
    }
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


def shard_table(
    space: DesignSpace, samples: Sequence[int], values: np.ndarray, fail_samples: frozenset[int] = frozenset()
) -> pa.Table:
    """The rows of the geometries `samples` (global indices) at `values` (geometries, parameters).

    A geometry whose rotor or solve fails gets its reason in `status` and null results.  When a
    batched solve fails, its geometries are solved one at a time to find the failing ones.
    """
    rpm = space.speed.rpm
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
        part, reasons = _solve_geometries(
            space, [rotors[g] for g in members], [int(samples[g]) for g in members], fail_samples
        )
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


# --- files ---------------------------------------------------------------------------------------


def shard_name(seed: int, index: int) -> str:
    return f"shard-{seed}-{index:05d}.parquet"


@dataclass(frozen=True)
class _Shard:
    index: int
    start: int  #: first sample
    stop: int  #: one past the last sample
    file: str


def _plan(n_samples: int, shard_size: int, seed: int) -> list[_Shard]:
    return [
        _Shard(i, start, min(start + shard_size, n_samples), shard_name(seed, i))
        for i, start in enumerate(range(0, n_samples, shard_size))
    ]


def _parquet_bytes(table: pa.Table) -> bytes:
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink, row_group_size=max(1, table.num_rows), **_PARQUET_OPTIONS)
    return sink.getvalue().to_pybytes()


def _atomic_write(path: Path, data: bytes) -> None:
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


def _remove_temporaries(out: Path) -> None:
    for pattern in (".shard-*.tmp", f".{MANIFEST}.*.tmp"):
        for stale in out.glob(pattern):
            stale.unlink(missing_ok=True)


def _entry(index: int, file: str, start: int, stop: int, table: pa.Table, data: bytes) -> dict[str, Any]:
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


def write_shard(job: Mapping[str, Any]) -> dict[str, Any]:
    """Solve and write one shard: the unit of work (locally or on a Dask worker).

    `job` holds the design space (DesignSpace.to_dict()), the shard's index, file name, sample
    range and parameter values, and the output directory.  Returns the shard's manifest entry.
    """
    space = DesignSpace.from_worker_dict(job)
    start, stop = job["samples"]
    table = shard_table(
        space, range(start, stop), np.asarray(job["values"], dtype=np.float64), frozenset(job.get("fail_samples", ()))
    )
    data = _parquet_bytes(table)
    _atomic_write(Path(job["out_dir"]) / job["file"], data)
    return _entry(job["index"], job["file"], start, stop, table, data)


# --- the manifest --------------------------------------------------------------------------------


def _versions() -> dict[str, str]:
    from . import __version__

    return {
        "torchrotor": __version__,
        "torch": torch.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "pyarrow": pa.__version__,
        "python": platform.python_version(),
    }


def _head(space: DesignSpace, n_samples: int, shard_size: int) -> dict[str, Any]:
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
        "speeds_rpm": space.speed.rpm.tolist(),
        "outputs": {"modes": out.modes, "cutoff_hz": space.cutoff_hz, "views": list(out.views)},
        "mode_types": {
            "values": list(MODE_TYPES),
            "rule": f"shaft if the disks hold < {DISK_SHARE_SHAFT} of the strain energy; disk if they "
            f"hold >= {DISK_SHARE_DISK} or their moments on the shaft cancel "
            f"(|sum m| / sum |m| <= {MOMENT_CANCEL}); else coupled; null without strain energy",
        },
        "columns": space.columns,
        "versions": _versions(),
    }


def _write_manifest(out: Path, head: Mapping[str, Any], entries: Mapping[int, dict], complete: bool) -> dict:
    worst = [e.get("max_error_estimate") for e in entries.values()]
    worst = max((w for w in worst if w is not None), default=None)
    manifest = {
        **head,
        "complete": complete,
        "max_error_estimate": worst,
        "shards": [entries[i] for i in sorted(entries)],
    }
    _atomic_write(out / MANIFEST, (json.dumps(manifest, indent=1) + "\n").encode())
    return manifest


def read_manifest(out_dir: str | os.PathLike) -> dict[str, Any]:
    path = Path(out_dir) / MANIFEST
    if not path.is_file():
        raise ValueError(f"{out_dir}: not a dataset directory (no {MANIFEST})")
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as err:  # a truncated or overwritten manifest
        raise ValueError(f"{path}: not a readable manifest ({err})") from None


def _verified_entry(space: DesignSpace, shard: _Shard, values: np.ndarray, data: bytes) -> dict | None:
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
    return _entry(shard.index, shard.file, shard.start, shard.stop, table, data)


def _finished_shards(
    out: Path, head: Mapping[str, Any], shards: list[_Shard], space: DesignSpace, values: np.ndarray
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


# --- generation ----------------------------------------------------------------------------------


def _count(value: Any, name: str) -> int:
    if not is_integer(value) or to_int(value) < 1:  # numpy and 0-d torch integers too; not bools
        raise ValueError(f"{name} = {value!r}: must be an integer >= 1")
    return to_int(value)


def generate(
    space: DesignSpace | str | os.PathLike,
    n_samples: int,
    out_dir: str | os.PathLike,
    shard_size: int = DEFAULT_SHARD_SIZE,
    scheduler: Any = None,
    progress: bool = True,
    seed: int | None = None,
    _fail_samples: Sequence[int] = (),
) -> dict[str, Any]:
    """Sample `n_samples` geometries of `space`, solve each at every speed and write the dataset.

    Sample i goes to shard i // shard_size, file `shard-{seed}-{index:05d}.parquet` in out_dir,
    listed with its checksum in `_manifest.json`.  Shards already there (same dataset, checksum
    matching) are kept, so rerunning a killed run finishes it.  scheduler: a Dask distributed
    address ('tcp://host:8786') or Client to run the shards on (workers write the files, so
    out_dir must be reachable from them); None runs them in this process.  seed overrides the
    file's [sampling] seed.  `_fail_samples` (tests only) makes those samples' solves fail.
    Returns the manifest.
    """
    if not isinstance(space, DesignSpace):
        space = DesignSpace.from_toml(space)
    if seed is not None:
        space = space.with_seed(seed)
    n_samples, shard_size = _count(n_samples, "samples"), _count(shard_size, "shard_size")
    space.check()
    out = Path(out_dir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    values = space.sample(n_samples)
    head = _head(space, n_samples, shard_size)
    shards = _plan(n_samples, shard_size, space.sampling.seed)
    done = _finished_shards(out, head, shards, space, values)
    _remove_temporaries(out)
    _write_manifest(out, head, done, complete=False)

    pending = [s for s in shards if s.index not in done]
    common = {**space.to_dict(), "out_dir": os.fspath(out), "fail_samples": sorted(set(_fail_samples))}
    jobs = [
        {**common, "index": s.index, "file": s.file, "samples": [s.start, s.stop], "values": values[s.start : s.stop]}
        for s in pending
    ]
    initial = n_samples - sum(s.stop - s.start for s in pending)
    bar = Progress(n_samples, space.name or "generate", "sample", enabled=progress, initial=initial)

    def finished(entry: dict) -> None:
        done[entry["index"]] = entry
        _write_manifest(out, head, done, complete=False)
        bar.update(entry["samples"][1] - entry["samples"][0])

    with bar:
        if scheduler is None:
            for job in jobs:
                finished(write_shard(job))
        else:
            _run_on_dask(scheduler, jobs, finished)
    return _write_manifest(out, head, done, complete=True)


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


# --- inspection ----------------------------------------------------------------------------------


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
            "count": space.speed.count,
            "observed": observed("rpm"),
        },
        "failed_rows": int(sum(f["rows"] for f in failures)),
        "failures": failures,
    }
