"""The numbers a design study varies (`sensitivities`, `tune`, design spaces), named by paths.

A path names a number ('bearings[0].k', 'disks[1].thickness'), one number on every entry
('disks[*].thickness', tied: its entries must hold one value), an entry of a table against
speed ('bearings[0].k[3]': the fourth speed's k), or a whole table ('bearings[0].k' where k is
given against rpm; 'bearings[*].k' for every bearing's).  A table's number is its scale: 1 as
given, and a value p multiplies each entry by p (what a design space's `scale = true` does), so
that d f / d p is the frequency's change per relative change of the whole table.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from ..validation import RotorValidationError
from .paths import EACH, TIED, resolve
from .rotor import Rotor
from .speed_tables import is_table


def concrete_paths(rotor: Rotor, paths: Sequence[str]) -> list[str]:
    """Every slot the paths name, one concrete path each ('bearings[*].k' and 'bearings[each].k'
    -> 'bearings[0].k', 'bearings[1].k', ...)."""
    tree = rotor.to_dict()
    return [where for path in paths for _, _, where in resolve(tree, Rotor, path)]


def is_scale(rotor: Rotor, path: str) -> bool:
    """Whether the number at `path` is a table's scale (the path names tables against speed)."""
    value = rotor.get(path)
    entries = value if TIED in path else (value,)
    tables = [is_table(v) for v in entries]
    if any(tables) and not all(tables):
        raise RotorValidationError(
            path, value, "names tables and numbers at once: vary them on their own ([each], or one path each)"
        )
    return bool(tables) and all(tables)


def number_at(rotor: Rotor, path: str) -> float:
    """The number at a concrete or tied path (1.0 for a table's scale); a RotorValidationError
    names the path where it is not one number."""
    if is_scale(rotor, path):
        return 1.0
    value = rotor.get(path)
    if TIED in path:
        if len(set(value)) != 1:
            raise RotorValidationError(
                path,
                value,
                "[*] is one number on every entry, and these differ; vary each on its own with"
                f" {path.replace(TIED, EACH)}, or set them equal first",
            )
        value = value[0]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RotorValidationError(path, value, "is not a number: it has no derivative")
    return float(value)


def expand_paths(rotor: Rotor, paths: Sequence[str]) -> list[str]:
    """The numbers `paths` name, one path per number: a concrete path is one, a tied path
    ('disks[*].thickness') is one, an '[each]' path is one per entry ('disks[each].thickness'
    -> 'disks[0].thickness', ...; 'bearings[0].k[each]': each speed's entry of a table); each
    must hold a number or a table (a RotorValidationError names the path otherwise)."""
    if isinstance(paths, str) or not all(isinstance(p, str) for p in paths):
        raise ValueError(f"paths = {paths!r}: must be a list of paths such as 'disks[0].thickness'")
    out = [q for p in paths for q in (concrete_paths(rotor, [p]) if EACH in p else [p])]
    for path in out:
        number_at(rotor, path)
    return out


def with_numbers(rotor: Rotor, numbers: Mapping[str, float]) -> Rotor:
    """`rotor` with each path's number set (`number_at`'s meaning: a table's scale multiplies the
    rotor's table), validated once."""
    changes: dict[str, Any] = {}
    for path, value in numbers.items():
        if not is_scale(rotor, path):
            changes[path] = float(value)
            continue
        for concrete in concrete_paths(rotor, [path]):
            changes[concrete] = scaled(rotor.get(concrete), value)
    return rotor.with_values(changes)


def scaled(value: Any, factor: float) -> Any:
    """A number or a table of numbers times `factor`."""
    if is_table(value):
        return [float(factor) * float(x) for x in value]
    return float(factor) * float(value)
