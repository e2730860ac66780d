"""A frozen dataclass tree as TOML tables and back: the rotor file's schema is the dataclasses'
own fields, and a field typed as a dataclass (or a tuple of them) is a sub-table (or an array
of tables, [[sections]]).  Unknown and missing keys are refused, naming the path."""

from __future__ import annotations

import dataclasses
import difflib
import functools
import types
import typing
from collections.abc import Mapping
from dataclasses import fields
from typing import Any

import tomli_w

from ..validation import NO_VALUE, RotorValidationError, join, within

#: dataclasses.field metadata key: leave the field out of the file while it is at its default
OMIT_DEFAULT = "omit_default"


def _table_of(hint: Any) -> tuple[type, bool] | None:
    """(dataclass, is an array of tables) if a field of this type hint holds tables, else None."""
    if dataclasses.is_dataclass(hint):
        return typing.cast(type, hint), False
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is tuple and len(args) == 2 and args[1] is Ellipsis and dataclasses.is_dataclass(args[0]):
        return typing.cast(type, args[0]), True
    if origin in (typing.Union, types.UnionType):  # Material | None
        return next((t for t in map(_table_of, args) if t is not None), None)
    return None


@functools.cache
def children(cls: type) -> dict[str, tuple[type, bool]]:
    """The keys of `cls`'s table that hold a sub-table (False) or an array of tables (True)."""
    hints = typing.get_type_hints(cls)
    return {f.name: t for f in fields(cls) if (t := _table_of(hints[f.name])) is not None}


def field_names(cls: type) -> list[str]:
    return [f.name for f in fields(cls)]


def unknown_key(where: str, cls: type) -> RotorValidationError:
    names = field_names(cls)
    close = difflib.get_close_matches(str(where).rsplit(".", 1)[-1], names, n=1)
    hint = f"did you mean '{close[0]}'? " if close else ""
    return RotorValidationError(where, NO_VALUE, f"unknown key ({hint}expected one of: {', '.join(names)})")


def to_dict(obj: Any) -> dict[str, Any]:
    """Plain nested dict in the TOML layout; fields that are None are left out (TOML has no null),
    and so are fields marked OMIT_DEFAULT while at their default (a newer option an older file lacks)."""
    out: dict[str, Any] = {}
    for f in fields(obj):
        value = getattr(obj, f.name)
        if value is None or (f.metadata.get(OMIT_DEFAULT) and value == f.default):
            continue
        if dataclasses.is_dataclass(value):
            value = to_dict(value)
        elif isinstance(value, tuple):
            value = [to_dict(item) if dataclasses.is_dataclass(item) else item for item in value]
        out[f.name] = value
    return out


def from_table(cls: type, data: Any, path: str = "") -> Any:
    """Build and validate a `cls` from its table; errors name the path under `path`."""
    if not isinstance(data, Mapping):
        raise RotorValidationError(path or "(top level)", data, "must be a table")
    for key in data:
        if key not in field_names(cls):
            raise unknown_key(join(path, key), cls)
    for f in fields(cls):
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        if required and f.name not in data:
            raise RotorValidationError(join(path, f.name), NO_VALUE, "missing required key")
    kwargs = dict(data)
    for key, (child, is_array) in children(cls).items():
        if key not in kwargs:
            continue
        where = join(path, key)
        if not is_array:
            kwargs[key] = from_table(child, kwargs[key], where)
        elif isinstance(kwargs[key], (list, tuple)):
            kwargs[key] = tuple(from_table(child, item, f"{where}[{i}]") for i, item in enumerate(kwargs[key]))
        else:
            raise RotorValidationError(where, kwargs[key], f"must be an array of tables ([[{key}]])")
    with within(path):
        return cls(**kwargs)


def dump_toml(data: dict[str, Any]) -> str:
    # tomli_w writes short arrays of tables inline; spell them out as [[sections]] etc. to match hand-written files.
    arrays = {k: v for k, v in data.items() if isinstance(v, list) and v and all(isinstance(t, dict) for t in v)}
    text = tomli_w.dumps({k: v for k, v in data.items() if k not in arrays})
    for key, tables in arrays.items():
        for table in tables:
            text += f"\n[[{key}]]\n" + tomli_w.dumps({k: v for k, v in table.items() if not isinstance(v, dict)})
            for sub, value in table.items():
                if isinstance(value, dict):
                    text += f"\n[{key}.{sub}]\n" + tomli_w.dumps(value)
    return text
