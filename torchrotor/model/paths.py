"""Paths into a rotor: 'sections[2].outer_radius', 'disks[1].material.density', 'bearings[*].k',
'bearings[each].k', and a table's entries 'bearings[0].k[3]' (k given against rpm): the grammar
`Rotor.get`, `Rotor.with_values`, design spaces, `tune` and `sensitivities` use.  Entries count
from 0, as in Python.

'[*]' is one number on every entry (tied): `with_values` sets it on all of them, a design space,
`tune --vary` and `sensitivities --paths` treat it as one number.  '[each]' is each entry on its
own: `with_values` takes one value per entry (a list), `tune` and `sensitivities` one number per
entry (as listing 'bearings[0].k', 'bearings[1].k', ...)."""

from __future__ import annotations

import re
from typing import Any

from ..validation import NO_VALUE, RotorValidationError, join
from .tables import children, field_names, unknown_key

SEGMENT = re.compile(r"([A-Za-z_]\w*)(?:\[(\d+|\*|each)\])?")
#: one number on every entry / each entry on its own
TIED, EACH = "[*]", "[each]"


def resolve(tree: dict[str, Any], root: type, path: str) -> list[tuple[Any, Any, str]]:
    """The slots (container, key or index, concrete path) that `path` names inside the to_dict()
    tree of a `root` dataclass ('bearings[*].k' names one slot per bearing)."""
    if not isinstance(path, str) or not path:
        raise RotorValidationError("path", path, "must be a non-empty string such as 'sections[2].outer_radius'")
    parts = path.split(".")
    nodes: list[tuple[dict[str, Any], type, str]] = [(tree, root, "")]
    for depth, part in enumerate(parts):
        match = SEGMENT.fullmatch(part)
        if match is None:
            raise RotorValidationError(path, NO_VALUE, "not a valid path (expected e.g. 'sections[2].outer_radius')")
        key, index = match.groups()
        last = depth == len(parts) - 1
        slots: list[tuple[Any, Any, str, type | None]] = []
        for table, cls, prefix in nodes:
            where = join(prefix, key)
            if key not in field_names(cls):
                raise unknown_key(where, cls)
            child, is_array = children(cls).get(key, (None, False))
            if index is None:
                if is_array and not last:
                    raise RotorValidationError(
                        where, NO_VALUE, f"needs an index, e.g. {key}[0], {key}[*] or {key}[each]"
                    )
                slots.append((table, key, where, None if is_array else child))
                continue
            items = table.get(key, [])
            if not is_array and not (last and _is_table(items)):  # a table's entries: 'bearings[0].k[3]'
                raise RotorValidationError(f"{where}[{index}]", NO_VALUE, f"{key} is not an array")
            indices: range | list[int]
            if index in ("*", "each"):
                indices = range(len(items))
            elif int(index) < len(items):
                indices = [int(index)]
            else:
                raise RotorValidationError(
                    f"{where}[{index}]", NO_VALUE, f"no such entry (there are {len(items)} {key})"
                )
            slots.extend((items, i, f"{where}[{i}]", child) for i in indices)
        if last:
            return [(container, slot, where) for container, slot, where, _ in slots]
        nodes = []
        for container, slot, where, child in slots:
            if child is None:
                raise RotorValidationError(f"{where}.{parts[depth + 1]}", NO_VALUE, f"{where} has no fields")
            value = read(container, slot)
            if value is None:
                raise RotorValidationError(where, NO_VALUE, "not set (the rotor's default applies)")
            nodes.append((value, child, where))
    raise AssertionError("unreachable")


def _is_table(value: Any) -> bool:
    """A table of numbers against speed (a bearing's k = [...] with rpm = [...])."""
    return isinstance(value, list) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)


def several(path: str) -> bool:
    """Whether `path` names every entry of an array ('[*]' or '[each]')."""
    return TIED in path or EACH in path


def slot_values(path: str, value: Any, count: int) -> list[Any]:
    """The value of each of the `count` slots `path` names: `value` on every one, or for an
    '[each]' path one value per entry, in order (a list or tuple of `count`)."""
    if EACH not in path:
        return [value] * count
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__len__") or len(value) != count:
        raise RotorValidationError(
            path, value, f"[each] takes one value per entry ({count}), e.g. a list; [*] sets one value on all"
        )
    return list(value)


def read_path(obj: Any, field: str) -> Any:
    """The value of a concrete field path such as 'sections[1].material.density' (NO_VALUE if unset)."""
    for name, index in SEGMENT.findall(field):
        obj = getattr(obj, name, None)
        if index:
            obj = obj[int(index)]
    return NO_VALUE if obj is None else obj


def read(container: Any, key: Any) -> Any:
    return container.get(key) if isinstance(container, dict) else container[key]
