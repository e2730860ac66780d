"""A design space: a base rotor, the parameters that vary over a box, the speed grid, the outputs
and the sampling; checked (every corner a valid rotor within the small-strain model) before any work.
"""

from __future__ import annotations

import itertools
import numbers
import os
import tomllib
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, fields, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ..analyses.discretise import as_batch, frequency_ceiling
from ..analyses.modal import solve_form
from ..basis.refine import elements_per_span
from ..model import Basis, Rotor
from ..model.design_numbers import concrete_paths, scaled
from ..model.paths import EACH, SEGMENT
from ..model.speed_tables import ANISOTROPIC
from ..solve import check_spin_strain
from ..units import rpm_to_rad_s
from ..validation import NO_VALUE, RotorValidationError, check_keys, integer, integer_key
from .schema import Outputs, Parameter, Sampling, SpeedGrid, plain_value

#: every corner of the box is checked up to this many parameters; above it, a sparser set
FULL_CORNER_CHECK = 12


SPARSE_CHECK_POINTS = 2048


def _anisotropic(base: Rotor, parameters: Sequence[Parameter]) -> bool:
    """Whether a space's rotors may have anisotropic supports: the base's bearings (journal ones
    are), or a parameter that sets k_yy, k_yx, c_yy or c_yx (a bearing's or a pedestal's)."""
    if any(b.journal is not None or b.anisotropic for b in base.bearings):
        return True
    leaves = [SEGMENT.match(path.split(".")[-1]) for p in parameters for path in p.paths]
    return any(leaf is not None and leaf.group(1) in ANISOTROPIC for leaf in leaves)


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
        table = plain_value(table)  # numpy and torch numbers as Python ones: the table goes into the manifest (JSON)
        check_keys(table, "", cls.TOP_LEVEL, ("base", "parameters", "speed"))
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
        outputs = Outputs.from_dict(table.get("outputs", {}))
        if outputs.form == "auto":
            outputs = replace(outputs, form="stationary" if _anisotropic(base, parameters) else "complex")
        elif outputs.form == "complex" and _anisotropic(base, parameters):
            raise RotorValidationError(
                "outputs.form",
                "complex",
                "this space's supports are anisotropic (its base rotor's bearings, or a parameter setting"
                " k_yy, k_yx, c_yy or c_yx): the complex form holds for isotropic ones only;"
                ' use "stationary" or "auto"',
                source=source,
            )
        space = cls(
            base,
            parameters,
            SpeedGrid.from_dict(table["speed"]),
            outputs,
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
        seed = integer_key({"seed": seed}, "seed", "sampling", NO_VALUE, 0)
        return replace(self, sampling=Sampling(self.sampling.method, seed))

    @cached_property
    def rotor(self) -> Rotor:
        """The base rotor with the design space's [basis] override applied."""
        override = (self.table or {}).get("basis", {})
        check_keys(override, "basis", [f.name for f in fields(Basis)])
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
        extremes = as_batch([rotor, self._at(lows), self._at(highs)])
        ceiling = frequency_ceiling(extremes).max()
        corners = as_batch([self._at(point) for point in self._box_points()[0]])
        counts = elements_per_span(corners, ceiling.expand(len(corners)), rotor.basis.tolerance)
        return rotor.with_basis(elements_per_span=counts)

    @property
    def cutoff_hz(self) -> float | str | None:
        """What the rows are solved with (solve's cutoff_hz): [outputs] cutoff_hz if given, else
        each rotor's reduction at its frequency ceiling if the basis is chosen for a tolerance
        (the mesh `solved_rotor` fixes is still that choice), else the full problem."""
        if self.outputs.cutoff_hz is not None:
            return self.outputs.cutoff_hz
        return "ceiling" if self.rotor.basis.chosen else None

    def _at(self, values: Sequence[float] | np.ndarray, rotor: Rotor | None = None) -> Rotor:
        """`rotor` (default: the base with [basis] applied) with the parameters set to `values`."""
        rotor = self.rotor if rotor is None else rotor
        changes: dict[str, Any] = {}
        for p, v in zip(self.parameters, values):
            for path in p.paths:
                if not p.scale:
                    changes[path] = float(v)
                    continue
                for concrete in concrete_paths(rotor, [path]):  # each entry times v: numbers and tables
                    changes[concrete] = scaled(rotor.get(concrete), v)
        return rotor.with_values(changes)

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
        rotor = self.rotor
        owner: dict[str, str] = {}  # concrete path -> the parameter that sets it
        names = Counter(p.name for p in self.parameters)
        for i, p in enumerate(self.parameters):
            if names[p.name] > 1:
                raise RotorValidationError(f"parameters[{i}].name", p.name, "is used by another parameter")
            for j, path in enumerate(p.paths):
                where = f"parameters[{i}].paths[{j}]"
                if path.split(".")[0].split("[")[0] == "basis":
                    raise RotorValidationError(where, path, "the basis is fixed per dataset (set it in [basis])")
                if EACH in path:
                    raise RotorValidationError(
                        where, path, "a design number is one value: [*] sets it on every entry ([each]: one each)"
                    )
                try:
                    value = rotor.get(path)
                except RotorValidationError as err:
                    raise RotorValidationError(where, path, f"not a path of the base rotor ({err})") from None
                values = value if isinstance(value, tuple) else (value,)  # a wildcard's entries
                if not values:
                    raise RotorValidationError(where, path, "names no entries in the base rotor")
                if p.scale:  # a table's entries count as numbers: each is scaled
                    values = tuple(x for v in values for x in (v if isinstance(v, (list, tuple)) else (v,)))
                elif any(isinstance(v, (list, tuple)) for v in values):
                    raise RotorValidationError(
                        where,
                        path,
                        "names a table against speed: set scale = true to scale it (a number would replace it)",
                    )
                if any(isinstance(v, bool) or not isinstance(v, numbers.Real) for v in values if v is not None):
                    raise RotorValidationError(where, path, "must name a number")
                for concrete in concrete_paths(rotor, [path]):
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

    def rotor_at(self, values: Sequence[float], as_solved: bool = True) -> Rotor:
        """The rotor at one point of the box (one value per parameter, in order): on the mesh
        fixed for the whole box, as the dataset's rows are solved; as_solved=False keeps the base
        rotor's own basis settings (the converged default chooses its mesh per rotor: a design to
        work on rather than a row)."""
        return self._at(values, self.solved_rotor if as_solved else self.rotor)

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
        omega_high = torch.tensor([[rpm_to_rad_s(self.speed.rpm_high)]], dtype=torch.float64)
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
                check_spin_strain(as_batch(rotor), omega_high)
            except ValueError as err:
                raise RotorValidationError(
                    "speed.rpm_high",
                    self.speed.rpm_high,
                    f"at the {'corner' if full else 'point'} ({at()}): {err}",
                    source=self.source,
                ) from None
        modes = solve_form(
            self.solved_rotor, rpm=[self.speed.rpm_high], form=self.outputs.form, cutoff_hz=self.cutoff_hz
        )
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
