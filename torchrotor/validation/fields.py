"""Checks of a frozen dataclass's fields, for its __post_init__: each coerces the field in place
(TOML ints and numpy/torch scalars become Python floats or ints) and refuses a bad value with a
RotorValidationError naming the field."""

from __future__ import annotations

import math
from typing import Any

from .errors import RotorValidationError
from .inputs import is_integer, is_number, to_float, to_int


def number_field(obj: Any, name: str) -> float:
    value = getattr(obj, name)
    if not is_number(value):  # Python, numpy and 0-d torch reals of any dtype; not bools
        raise RotorValidationError(name, value, "must be a number")
    try:
        number = to_float(value)
    except OverflowError:  # an int beyond float64 (TOML and Python ints are unbounded here)
        raise RotorValidationError(name, value, "must be finite (too large for a float64)") from None
    if not math.isfinite(number):
        raise RotorValidationError(name, value, "must be finite")
    object.__setattr__(obj, name, number)
    return number


def positive_field(obj: Any, name: str) -> float:
    value = number_field(obj, name)
    if value <= 0:
        raise RotorValidationError(name, value, "must be positive")
    return value


def non_negative_field(obj: Any, name: str) -> float:
    value = number_field(obj, name)
    if value < 0:
        raise RotorValidationError(name, value, "must not be negative")
    return value


def integer_field(obj: Any, name: str, minimum: int, maximum: int | None = None) -> int:
    value = getattr(obj, name)
    if not is_integer(value):  # Python, numpy and 0-d torch integers; not bools
        raise RotorValidationError(name, value, "must be an integer")
    value = to_int(value)
    if value < minimum:
        raise RotorValidationError(name, value, f"must be at least {minimum}")
    if maximum is not None and value > maximum:
        raise RotorValidationError(
            name, value, f"must be at most {maximum} (a larger basis would not fit in memory or in float64)"
        )
    object.__setattr__(obj, name, value)
    return value
