"""Inputs at the public boundary: numbers, counts and arrays of any real type, converted once.

A user's process makes float32 tensors by default (torch.tensor([1.5]), torch.linspace) and
numpy hands out numpy scalars (np.float32, np.int64); every public function accepts those as
it accepts Python numbers, converts them here to float64 (or int) and computes in float64.

Range checks (`snap`, `snap_tensor`) tolerate the round-off of their own boundary values:
float32(23.599) is 23.599000930786133, so a float32 `rotor.length` lies on the shaft.  They
allow `BOUNDARY_TOLERANCE` of the range's length (or float32's rounding of the bound,
whichever is larger) beyond each end and move such values onto the end; anything further out
is still refused.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np
import torch

from ..units import rpm_to_rad_s
from .errors import short_repr

#: slack beyond each end of a range, relative to the range's length (float32 keeps ~6e-8)
BOUNDARY_TOLERANCE = 1e-6
#: float32's rounding of a bound b is at most |b| 2^-24; twice that covers two rounded bounds
FLOAT32_ROUNDING = 2.0**-23


def is_number(value: Any) -> bool:
    """A real scalar: a Python int or float, a numpy real scalar or 0-d array, or a 0-d real
    torch tensor (any float or integer dtype).  Bools (Python, numpy, torch) are not numbers."""
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, numbers.Real):
        return True
    if isinstance(value, torch.Tensor):
        return value.dim() == 0 and not value.is_complex() and value.dtype != torch.bool
    if isinstance(value, np.ndarray):
        return value.ndim == 0 and value.dtype.kind in "iuf"
    return False


def is_integer(value: Any) -> bool:
    """An integer scalar: a Python int, a numpy integer scalar or 0-d array, or a 0-d integer
    torch tensor.  Bools are not integers; neither are floats with integral values."""
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, numbers.Integral):
        return True
    if isinstance(value, torch.Tensor):
        return (
            value.dim() == 0 and not value.is_floating_point() and not value.is_complex() and value.dtype != torch.bool
        )
    if isinstance(value, np.ndarray):
        return value.ndim == 0 and value.dtype.kind in "iu"
    return False


def to_float(value: Any) -> float:
    """float(value) of a number (see is_number); may raise OverflowError for a huge int."""
    if isinstance(value, (torch.Tensor, np.ndarray)):
        value = value.item()
    return float(value)


def to_int(value: Any) -> int:
    """int(value) of an integer (see is_integer)."""
    if isinstance(value, (torch.Tensor, np.ndarray)):
        value = value.item()
    return int(value)


def as_float64(values: Any, device: Any = None) -> torch.Tensor:
    """values (a number, list, numpy array or tensor of any real dtype, on any device) as a
    float64 tensor on `device` (the tensor's own device if None)."""
    if isinstance(values, torch.Tensor):
        return values.detach().to(device=values.device if device is None else device, dtype=torch.float64)
    if isinstance(values, np.ndarray) and not values.flags.writeable:
        values = values.copy()  # e.g. pandas' to_numpy() over Arrow: torch warns on read-only memory
    return torch.as_tensor(values, dtype=torch.float64, device=device)


def as_float64_numpy(values: Any) -> np.ndarray:
    """values as a float64 numpy array (tensors from any device)."""
    return as_float64(values, device="cpu").numpy()


def tolerance(lo: float, hi: float) -> float:
    """How far beyond [lo, hi] a value still counts as on the range (then snapped onto it)."""
    return max(BOUNDARY_TOLERANCE * (hi - lo), FLOAT32_ROUNDING * max(abs(lo), abs(hi)))


def snap(x: float, lo: float, hi: float) -> float | None:
    """x moved onto [lo, hi] if it lies within `tolerance` of it, else None (NaN included)."""
    tol = tolerance(lo, hi)
    if not lo - tol <= x <= hi + tol:
        return None
    return min(max(x, lo), hi)


def snap_tensor(x: torch.Tensor, lo, hi) -> tuple[torch.Tensor, torch.Tensor]:
    """(x moved onto [lo, hi] where it lies within the tolerance, mask of the values outside
    even so (NaN included)); lo and hi are numbers or tensors that broadcast against x."""
    lo = torch.as_tensor(lo, dtype=x.dtype, device=x.device)
    hi = torch.as_tensor(hi, dtype=x.dtype, device=x.device)
    tol = torch.maximum(BOUNDARY_TOLERANCE * (hi - lo), FLOAT32_ROUNDING * torch.maximum(lo.abs(), hi.abs()))
    outside = ~((x >= lo - tol) & (x <= hi + tol))
    return torch.where(outside, x, torch.minimum(torch.maximum(x, lo), hi)), outside


def floats(values: Any, name: str) -> list[float]:
    """A number or a sequence / array / tensor of numbers as a list of Python floats (float64)."""
    try:
        return as_float64_numpy(values).reshape(-1).tolist()
    except (TypeError, ValueError, RuntimeError):
        raise ValueError(f"{name} = {values!r}: must be numbers") from None


def integer(value: Any, name: str, minimum: int | None = None) -> int:
    """value as an int (Python, numpy or 0-d torch integer; not a bool), at least `minimum`."""
    if not is_integer(value) or (minimum is not None and to_int(value) < minimum):
        rule = "an integer" if minimum is None else f"an integer >= {minimum}"
        raise ValueError(f"{name} = {value!r}: must be {rule}")
    return to_int(value)


def real(value: Any, name: str) -> float:
    """value as a float (Python, numpy or 0-d torch real; not a bool)."""
    if not is_number(value):
        raise ValueError(f"{name} = {value!r}: must be a number")
    return to_float(value)


def bounded(value: Any, name: str, minimum: float | None = None, strict: bool = False) -> float:
    """value as a finite float, at least `minimum` (above it if strict); ValueError naming it."""
    number = real(value, name)
    if not math.isfinite(number) or (minimum is not None and (number < minimum or (strict and number == minimum))):
        rule = "finite" if minimum is None else f"finite and {'>' if strict else '>='} {minimum:g}"
        raise ValueError(f"{name} = {value!r}: must be {rule}")
    return number


def _holds_bool(values: Any) -> bool:
    """A bool, or bools inside a (nested) list / tuple, numpy array or tensor."""
    if isinstance(values, (bool, np.bool_)):
        return True
    if isinstance(values, torch.Tensor):
        return values.dtype == torch.bool
    if isinstance(values, np.ndarray):
        return values.dtype.kind == "b"
    if isinstance(values, (list, tuple)):
        return any(_holds_bool(v) for v in values)
    return False


def _shown(values: Any) -> str:
    """A value as an error message shows it: as typed, arrays as lists, cut if long."""
    if isinstance(values, (torch.Tensor, np.ndarray)) and values.ndim:
        return short_repr(values.tolist())
    if isinstance(values, range):
        return short_repr(list(values))
    return short_repr(values.item() if isinstance(values, (torch.Tensor, np.ndarray)) else values)


def real_values(values: Any, name: str, device: Any = None, what: str = "values") -> torch.Tensor:
    """values (a number, a sequence, numpy array or tensor of real numbers, any real dtype) as a float64
    tensor of their shape, refused naming `name` and the value as typed (ValueError) if they are a
    bool or hold one, a string, anything else that is not real numbers, nothing at all, or NaN."""
    kind = "a string" if isinstance(values, (str, bytes)) else "a bool" if _holds_bool(values) else None
    if kind:
        raise ValueError(f"{name} = {_shown(values)}: must be a number or numbers, not {kind}")
    try:
        if (isinstance(values, torch.Tensor) and values.is_complex()) or (
            isinstance(values, np.ndarray) and values.dtype.kind not in "iuf"
        ):
            raise TypeError
        out = as_float64(values, device)
    except (TypeError, ValueError, RuntimeError):
        raise ValueError(f"{name} = {_shown(values)}: must be a number or numbers") from None
    if out.numel() == 0:
        raise ValueError(f"{name} = {_shown(values)}: no {what} given")
    nan = torch.isnan(out)
    if bool(nan.any()):
        first = nan.nonzero()[0].tolist()
        at = "" if not first else f" at index {first[0] if len(first) == 1 else tuple(first)}"
        raise ValueError(f"{name} = {_shown(values)}: NaN (not a number){at}")
    return out


def speeds(values: Any, name: str = "rpm", unit: str = "rpm", device: Any = None) -> torch.Tensor:
    """Spin speeds as typed (rpm= in rev/min, omega= in rad/s; a number, a sequence, numpy array or
    tensor, shape (S,) or (B, S)) as a float64 tensor; refused naming `name`, the values as typed and
    their unit: a bool, a string, no speeds, NaN (real_values), an infinite or a negative speed."""
    out = real_values(values, name, device, "speeds")
    if not bool(torch.isfinite(out).all()):
        raise ValueError(f"{name} = {_shown(values)}: speeds must be finite ({unit})")
    negative = out < 0
    if bool(negative.any()):
        # forward/backward whirl and the disk views are defined for a positive spin; a rotor
        # spinning the other way is this one mirrored
        bad = ", ".join(f"{v:g}" for v in out[negative].flatten().tolist()[:8])
        raise ValueError(
            f"{name} = {_shown(values)}: speeds must not be negative, got {bad} {unit}"
            " (a rotor spinning the other way is this one mirrored)"
        )
    return out


def speeds_rad_s(rpm=None, omega=None) -> torch.Tensor:
    """Spin speeds in rad/s from rpm= (rev/min) or omega= (rad/s), exactly one of them."""
    if (rpm is None) == (omega is None):
        raise ValueError("give exactly one of rpm= (rev/min) or omega= (rad/s)")
    if rpm is not None:  # checked as typed: a negative speed is reported in rpm
        return rpm_to_rad_s(speeds(rpm, "rpm", "rpm"))
    return speeds(omega, "omega", "rad/s")


def speeds_per_member(omega, n_batch: int, device) -> torch.Tensor:
    """Spin speeds (rad/s) as (n_batch, S): one grid (S,) for every member or one per member;
    finite and not negative, refused otherwise with the values."""
    om = torch.as_tensor(omega, dtype=torch.float64, device=device)
    if om.dim() == 0:
        om = om[None]
    if om.dim() == 1:
        om = om[None].expand(n_batch, -1)
    if om.shape[0] != n_batch or om.dim() != 2:
        raise ValueError(f"speeds must have shape (S,) or ({n_batch}, S), got {tuple(om.shape)}")
    if not torch.isfinite(om).all():
        raise ValueError(f"speeds must be finite, got {om.flatten().tolist()[:8]}")
    if (om < 0).any():
        # forward/backward whirl and the disk views are defined for a positive spin; a rotor
        # spinning the other way is this one mirrored
        raise ValueError(f"speeds must not be negative, got {om[om < 0].flatten().tolist()[:8]} rad/s")
    return om
