"""Bearing coefficients tabulated against speed, as a bearing code gives them: the table's checks
and its interpolation.

Between the table's speeds a coefficient is interpolated by PCHIP (scipy's
PchipInterpolator: piecewise cubic, C1, and monotone on each interval where the data are, so it
never overshoots the table: a stiffness that rises with speed keeps rising, a damping table
that is non-negative stays non-negative).  Outside the table's speeds the bearing's `outside`
decides: "refuse" (the default) raises before any work, naming the bearing and the speed;
"hold" keeps the end values constant.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.interpolate import PchipInterpolator

from ..validation import RotorValidationError, is_number, to_float

#: the tabulated coefficients of a bearing, in the order the solver uses them
COEFFICIENTS = ("k", "k_cross", "c", "c_cross")
OUTSIDE = ("refuse", "hold")


def is_table(value: Any) -> bool:
    """A list, tuple or array of numbers (a TOML array), not one number."""
    return isinstance(value, (list, tuple, np.ndarray))


def _numbers(obj: Any, name: str, value: Any) -> tuple[float, ...]:
    out = []
    for i, v in enumerate(value):
        if not is_number(v) or not math.isfinite(to_float(v)):
            raise RotorValidationError(f"{name}[{i}]", v, "must be a finite number")
        out.append(to_float(v))
    return tuple(out)


def speed_field(obj: Any) -> tuple[float, ...]:
    """The table's speeds `rpm`: at least two, finite, >= 0, strictly increasing (no repeats)."""
    value = obj.rpm
    if not is_table(value):
        raise RotorValidationError("rpm", value, "must be a list of speeds in rev/min, e.g. rpm = [0, 1000, 3000]")
    rpm = _numbers(obj, "rpm", value)
    if len(rpm) < 2:
        raise RotorValidationError("rpm", value, "a table needs at least two speeds")
    if rpm[0] < 0:
        raise RotorValidationError("rpm", value, "speeds must not be negative")
    for i in range(1, len(rpm)):
        if not rpm[i] > rpm[i - 1]:
            rule = "repeats a speed" if rpm[i] == rpm[i - 1] else "is not sorted"
            raise RotorValidationError("rpm", value, f"must increase strictly: rpm[{i}] = {rpm[i]:g} {rule}")
    object.__setattr__(obj, "rpm", rpm)
    return rpm


def table_field(obj: Any, name: str, n: int, non_negative: bool, limit: float) -> None:
    """A coefficient: one number (constant) or a table of n numbers (one per speed of `rpm`)."""
    value = getattr(obj, name)
    if not is_table(value):
        return  # a number: the caller's scalar checks apply
    values = _numbers(obj, name, value)
    if len(values) != n:
        raise RotorValidationError(name, value, f"has {len(values)} values for the {n} speeds of rpm")
    for i, v in enumerate(values):
        if non_negative and v < 0:
            raise RotorValidationError(f"{name}[{i}]", v, "must not be negative")
        if abs(v) > limit:
            raise RotorValidationError(f"{name}[{i}]", v, f"must be at most {limit:g} in magnitude")
    object.__setattr__(obj, name, values)


def outside_field(obj: Any) -> None:
    if obj.outside is not None and obj.outside not in OUTSIDE:
        raise RotorValidationError("outside", obj.outside, f"must be one of {', '.join(map(repr, OUTSIDE))}")


class SpeedTable:
    """A bearing's four coefficients as functions of speed: constants and PCHIP tables.

    `reference`: the coefficients the speed-independent matrices carry, each table's mean over
    its speeds (the reduced solve's reference modes use them; the solve adds the difference at
    each speed)."""

    def __init__(self, bearing: Any):
        self.rpm = np.asarray(bearing.rpm, dtype=np.float64)
        self.outside = bearing.outside or "refuse"
        self.position = bearing.position
        values = [getattr(bearing, name) for name in COEFFICIENTS]
        self.curves = [PchipInterpolator(self.rpm, np.asarray(v, float)) if is_table(v) else v for v in values]
        self.reference = tuple(float(np.mean(v)) if is_table(v) else float(v) for v in values)

    def check(self, rpm: np.ndarray, where: str = "bearing") -> None:
        """Refuse speeds outside the table (outside = 'refuse'), naming the bearing and the speed."""
        if self.outside == "hold":
            return
        lo, hi = self.rpm[0], self.rpm[-1]
        tol = 1e-9 * max(1.0, hi)
        bad = rpm[(rpm < lo - tol) | (rpm > hi + tol)]
        if bad.size:
            raise ValueError(
                f"{where} at x = {self.position:g} m: speed {bad.flat[0]:g} rpm is outside its table"
                f' [{lo:g}, {hi:g}] rpm; extend the table or set outside = "hold" (end values held)'
            )

    def pieces(self) -> tuple[np.ndarray, np.ndarray]:
        """(x (T,), c (4, 4, T - 1)): the table's speeds and, per coefficient (k, k_cross, c,
        c_cross), its cubic on each interval in powers of (rpm - x_i), highest first (PCHIP's own
        pieces; a constant is flat on every interval), for evaluating in torch (RotorBatch)."""
        c = np.zeros((4, 4, len(self.rpm) - 1))
        for j, curve in enumerate(self.curves):
            if callable(curve):
                c[j] = curve.c
            else:
                c[j, 3] = curve
        return self.rpm, c

    def __call__(self, rpm: np.ndarray) -> np.ndarray:
        """(4, *rpm.shape) k, k_cross, c, c_cross at rpm (checked by `check` first)."""
        r = np.clip(rpm, self.rpm[0], self.rpm[-1])  # 'hold', and round-off at the ends
        return np.stack([c(r) if callable(c) else np.full(r.shape, c) for c in self.curves])
