"""The tables of a design-space file other than the rotor: [[parameters]] (the numbers that vary,
each tied to one or more rotor paths), [speed], [outputs] and [sampling] (docs/datasets.md).
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..modes.types import SHORT_LABELS
from ..validation import (
    NO_VALUE,
    RotorValidationError,
    check_keys,
    choice_key,
    integer_key,
    is_integer,
    is_number,
    real_key,
    to_float,
    to_int,
)

DISTRIBUTIONS = ("uniform", "log-uniform")


METHODS = ("sobol", "lhs")


VIEWS = ("shaft", "rotating", "disk")
FORMS = ("auto", "complex", "stationary")


#: `type{k}` column values; stored dictionary-encoded with these codes 0, 1, 2 (torchrotor.modes.types)
MODE_TYPES = tuple(SHORT_LABELS.values())


_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


_RESERVED = re.compile(r"(sample|rpm|status|f\d+_.*|whirl\d+|forward\d+|zeta\d+|type\d+)\Z")


@dataclass(frozen=True)
class Parameter:
    """One sampled number, written to every rotor path in `paths` (a tied group); with scale = true
    it multiplies the base rotor's value at each path instead (a number, or every entry of a
    bearing's table against speed: `paths = ["bearings[0].k"]` scales that bearing's k(rpm))."""

    name: str
    paths: tuple[str, ...]
    low: float
    high: float
    distribution: str = "uniform"
    scale: bool = False

    @classmethod
    def from_dict(cls, table: Any, where: str) -> Parameter:
        check_keys(
            table, where, ("name", "paths", "low", "high", "distribution", "scale"), ("name", "paths", "low", "high")
        )
        scale = table.get("scale", False)
        if not isinstance(scale, bool):
            raise RotorValidationError(f"{where}.scale", scale, "must be true or false")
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
        low, high = real_key(table, "low", where), real_key(table, "high", where)
        if not low < high:
            raise RotorValidationError(f"{where}.high", high, f"must be > low ({low!r})")
        distribution = choice_key(table, "distribution", where, "uniform", DISTRIBUTIONS)
        if distribution == "log-uniform" and low <= 0:
            raise RotorValidationError(f"{where}.low", low, "must be > 0 for a log-uniform distribution")
        return cls(name, tuple(paths), low, high, distribution, scale)

    def values(self, unit: np.ndarray) -> np.ndarray:
        """Map points of [0, 1) to the range (clipped, so round-off never leaves it)."""
        if self.distribution == "uniform":
            x = self.low + unit * (self.high - self.low)
        else:
            lo, hi = math.log(self.low), math.log(self.high)
            x = np.exp(lo + unit * (hi - lo))
        return np.clip(x, self.low, self.high)


SPACINGS = ("grid", "stratified")


@dataclass(frozen=True)
class SpeedGrid:
    """The spin speeds of each shard's rows, from rpm_low to rpm_high.

    spacing "grid": `count` evenly spaced speeds, both ends included, the same in every shard.
    spacing "stratified": the range cut into `count` equal cells and one speed drawn uniformly in
    each, afresh for every shard (seeded by the sampling seed and the shard's index), so the rows
    cover the whole range and a surrogate learns between any two speeds, not at 13 of them.
    """

    rpm_low: float
    rpm_high: float
    count: int
    spacing: str = "grid"

    @classmethod
    def from_dict(cls, table: Any, where: str = "speed") -> SpeedGrid:
        check_keys(table, where, ("rpm_low", "rpm_high", "count", "spacing"), ("rpm_low", "rpm_high", "count"))
        low, high = real_key(table, "rpm_low", where), real_key(table, "rpm_high", where)
        if low < 0:
            raise RotorValidationError(f"{where}.rpm_low", low, "must be >= 0")
        if high < low:
            raise RotorValidationError(f"{where}.rpm_high", high, f"must be >= rpm_low ({low!r})")
        count = integer_key(table, "count", where, NO_VALUE, 1)
        if count == 1 and high != low:
            raise RotorValidationError(f"{where}.count", count, "one speed needs rpm_high = rpm_low")
        spacing = choice_key(table, "spacing", where, cls.spacing, SPACINGS)
        if spacing == "stratified" and not high > low:
            raise RotorValidationError(
                f"{where}.rpm_high", high, f"stratified speeds need rpm_high > rpm_low ({low!r})"
            )
        return cls(low, high, count, spacing)

    @property
    def rpm(self) -> np.ndarray:
        """The grid (spacing "grid"); for "stratified", the centres of the cells."""
        if self.spacing == "grid":
            return np.linspace(self.rpm_low, self.rpm_high, self.count)
        width = (self.rpm_high - self.rpm_low) / self.count
        return self.rpm_low + width * (np.arange(self.count) + 0.5)

    def shard_rpm(self, seed: int, shard: int) -> np.ndarray:
        """The speeds of shard number `shard`'s rows (ascending)."""
        if self.spacing == "grid":
            return self.rpm
        width = (self.rpm_high - self.rpm_low) / self.count
        unit = np.random.default_rng([seed, shard]).random(self.count)
        return np.minimum(self.rpm_low + width * (np.arange(self.count) + unit), self.rpm_high)


@dataclass(frozen=True)
class Outputs:
    """What each row keeps: the `modes` lowest by |shaft-view frequency| (both whirl directions)."""

    modes: int = 20
    cutoff_hz: float | None = None  #: reduced solve (solve(..., cutoff_hz=)); None = full solve
    views: tuple[str, ...] = ("shaft",)
    #: the form the rows are solved in: "complex" (eq. 17, isotropic supports), "stationary" (the
    #: real form of anisotropic ones: its rows also carry each mode's forward fraction) or "auto"
    #: (stationary where the base rotor or a parameter is anisotropic; DesignSpace resolves it)
    form: str = "auto"

    @classmethod
    def from_dict(cls, table: Any, where: str = "outputs") -> Outputs:
        check_keys(table, where, ("modes", "cutoff_hz", "views", "form"))
        form = table.get("form", cls.form)
        if form not in FORMS:
            raise RotorValidationError(f"{where}.form", form, f"must be one of: {', '.join(FORMS)}")
        modes = integer_key(table, "modes", where, cls.modes, 1)
        cutoff = None
        if "cutoff_hz" in table:
            cutoff = real_key(table, "cutoff_hz", where)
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
        return cls(modes, cutoff, tuple(views), form)

    @property
    def patterns(self) -> list[str]:
        """Per-mode column names, '{k}' standing for the mode number 1..modes."""
        names = {"shaft": ["f{k}_hz"], "rotating": ["f{k}_rot_hz"], "disk": ["f{k}_disk_plus_hz", "f{k}_disk_minus_hz"]}
        whirl = ["whirl{k}", "forward{k}"] if self.form == "stationary" else ["whirl{k}"]
        return [p for view in VIEWS if view in self.views for p in names[view]] + [*whirl, "zeta{k}", "type{k}"]

    def columns(self) -> list[str]:
        return [p.format(k=k) for p in self.patterns for k in range(1, self.modes + 1)]


@dataclass(frozen=True)
class Sampling:
    method: str = "sobol"
    seed: int = 0

    @classmethod
    def from_dict(cls, table: Any, where: str = "sampling") -> Sampling:
        check_keys(table, where, ("method", "seed"))
        return cls(
            choice_key(table, "method", where, cls.method, METHODS), integer_key(table, "seed", where, cls.seed, 0)
        )

    def unit_points(self, n: int, d: int) -> np.ndarray:
        """n points of [0, 1)^d.  Sobol point i depends only on the seed and i (not on n)."""
        from scipy.stats import qmc  # on first use: scipy.stats costs 0.4 s to import

        if self.method == "sobol":
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", "The balance properties of Sobol' points", UserWarning)
                return qmc.Sobol(d, scramble=True, rng=self.seed).random(n)
        return qmc.LatinHypercube(d, rng=self.seed).random(n)


def plain_value(value: Any) -> Any:
    """A design-space table with numpy scalars and 0-d torch tensors replaced by Python ints and
    floats (their float64 values), tables and arrays copied; anything else as it is (refused later)."""
    if isinstance(value, Mapping):
        return {key: plain_value(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        items = [plain_value(item) for item in value]
        return items if isinstance(value, list) else tuple(items)
    if is_integer(value):
        return value if type(value) is int else to_int(value)
    if is_number(value):
        return value if type(value) in (int, float) else to_float(value)
    return value
