"""Checks of a parsed TOML table (a design space's [speed], [[parameters]], ...): known keys,
required keys, and values of the right kind, each refusal naming `where.key`."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from .errors import NO_VALUE, RotorValidationError, join
from .inputs import is_integer, is_number, to_float, to_int


def check_keys(table: Any, where: str, allowed: Sequence[str], required: Sequence[str] = ()) -> Mapping:
    """`table` itself, if it is a table with only `allowed` keys and every `required` one."""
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


def real_key(table: Mapping, key: str, where: str, default: Any = NO_VALUE) -> float:
    """table[key] (or `default`) as a finite float; numpy and 0-d torch reals too, not bools."""
    value = table.get(key, default)
    if not is_number(value) or not math.isfinite(to_float(value)):
        raise RotorValidationError(join(where, key), value, "must be a finite number")
    return to_float(value)


def integer_key(table: Mapping, key: str, where: str, default: Any, minimum: int) -> int:
    """table[key] (or `default`) as an int >= minimum; numpy and 0-d torch integers too, not bools."""
    value = table.get(key, default)
    if not is_integer(value):
        raise RotorValidationError(join(where, key), value, "must be an integer")
    if to_int(value) < minimum:
        raise RotorValidationError(join(where, key), value, f"must be at least {minimum}")
    return to_int(value)


def choice_key(table: Mapping, key: str, where: str, default: str, choices: Sequence[str]) -> str:
    """table[key] (or `default`), one of `choices`."""
    value = table.get(key, default)
    if value not in choices:
        raise RotorValidationError(join(where, key), value, f"must be one of: {', '.join(choices)}")
    return value
