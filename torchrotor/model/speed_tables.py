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

#: a bearing's coefficients of eq. (11), in the order the solver uses them
COEFFICIENTS = ("k", "k_cross", "c", "c_cross")
#: its anisotropic ones (None: isotropic, k_yy = k, k_yx = -k_cross, c_yy = c, c_yx = -c_cross)
ANISOTROPIC = ("k_yy", "k_yx", "c_yy", "c_yx")
#: all eight, as tables give them: k = k_xx, k_cross = k_xy, c = c_xx, c_cross = c_xy, then ANISOTROPIC
RAW = COEFFICIENTS + ANISOTROPIC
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


def _negated(value: Any) -> Any:
    return tuple(-v for v in value) if is_table(value) else -value


def split_support(xx, xy, yx, yy):
    """A real 2x2 support [[A_xx, A_xy], [A_yx, A_yy]] on (v, w) as a U + b conj(U) on U = v + j w:
    a = ((A_xx + A_yy) + j (A_yx - A_xy)) / 2 = k - j k_cross and b = ((A_xx - A_yy) + j (A_yx +
    A_xy)) / 2 = dk + j dk_x (solve/stationary.py), returned as ((k, k_cross), (dk, dk_x)); numbers,
    numpy arrays and torch tensors alike."""
    return ((xx + yy) / 2, (xy - yx) / 2), ((xx - yy) / 2, (yx + xy) / 2)


def split(raw) -> tuple[tuple, tuple]:
    """The eight RAW coefficients (each a number or an array) as the isotropic parts (k, k_cross,
    c, c_cross) and the anisotropic ones (dk, dk_x, dc, dc_x) (`split_support` of the stiffness and
    of the damping)."""
    kxx, kxy, cxx, cxy, kyy, kyx, cyy, cyx = raw
    (k, kx), (dk, dkx) = split_support(kxx, kxy, kyx, kyy)
    (c, cx), (dc, dcx) = split_support(cxx, cxy, cyx, cyy)
    return (k, kx, c, cx), (dk, dkx, dc, dcx)


class SpeedTable:
    """A bearing's eight coefficients (RAW: k_xx = k, k_xy = k_cross, c_xx, c_xy, then k_yy,
    k_yx, c_yy, c_yx, which default to the isotropic k, -k_cross, c, -c_cross) as functions of
    speed: constants and PCHIP tables of what the bearing code gave, split at each speed (`split`).

    `reference`, `reference_anisotropy`: the isotropic and anisotropic parts the speed-independent
    matrices carry, each table's mean over its speeds (the solve adds the difference at each
    speed)."""

    def __init__(self, bearing: Any):
        self.rpm = np.asarray(bearing.rpm, dtype=np.float64)
        self.outside = bearing.outside or "refuse"
        self.position = bearing.position
        values = [getattr(bearing, name) for name in COEFFICIENTS]
        isotropic = dict(zip(ANISOTROPIC, (values[0], _negated(values[1]), values[2], _negated(values[3]))))
        values += [isotropic[n] if getattr(bearing, n) is None else getattr(bearing, n) for n in ANISOTROPIC]
        self.curves = [PchipInterpolator(self.rpm, np.asarray(v, float)) if is_table(v) else v for v in values]
        means = np.array([float(np.mean(v)) if is_table(v) else float(v) for v in values])
        iso, aniso = split(means)
        self.reference = tuple(float(v) for v in iso)
        self.reference_anisotropy = tuple(float(v) for v in aniso)
        self.anisotropic = bool(np.abs(np.stack(split(self.raw(self.rpm))[1])).max() > 0)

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
        """(x (T,), c (8, 4, T - 1)): the table's speeds and, per coefficient of RAW, its cubic on
        each interval in powers of (rpm - x_i), highest first (PCHIP's own pieces; a constant is
        flat on every interval), for evaluating in torch (RotorBatch)."""
        c = np.zeros((len(RAW), 4, len(self.rpm) - 1))
        for j, curve in enumerate(self.curves):
            if callable(curve):
                c[j] = curve.c
            else:
                c[j, 3] = curve
        return self.rpm, c

    def raw(self, rpm: np.ndarray) -> np.ndarray:
        """(8, *rpm.shape) the RAW coefficients at rpm (checked by `check` first)."""
        r = np.clip(rpm, self.rpm[0], self.rpm[-1])  # 'hold', and round-off at the ends
        return np.stack([c(r) if callable(c) else np.full(r.shape, c) for c in self.curves])

    def __call__(self, rpm: np.ndarray) -> np.ndarray:
        """(4, *rpm.shape) the isotropic parts k, k_cross, c, c_cross at rpm (for an isotropic
        bearing its coefficients themselves)."""
        return np.stack(split(self.raw(rpm))[0])
