"""The one error type of every input check: rotor files, design spaces, API arguments.

A `RotorValidationError` names the field (a path such as 'sections[1].inner_radius'), the value
and the rule it breaks; `join` builds those paths and `within` places a nested object's errors
under its path in the whole.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


class _NoValue:
    def __repr__(self) -> str:
        return "<no value>"


NO_VALUE: Any = _NoValue()


class RotorValidationError(ValueError):
    """Invalid rotor input.

    `field` is a path such as 'sections[1].inner_radius', `value` the offending value (`NO_VALUE` when the
    problem is the key itself, e.g. a missing or unknown key), `rule` what was violated and `source` the
    file it came from, if any.
    """

    def __init__(self, field: str, value: Any, rule: str, *, source: str | None = None):
        self.field = field
        self.value = value
        self.rule = rule
        self.source = source
        where = field if value is NO_VALUE else f"{field} = {short_repr(value)}"
        message = f"{where}: {rule}" if where else rule
        super().__init__(f"{source}: {message}" if source else message)

    def __reduce__(self):
        return _rebuild_error, (self.field, self.value, self.rule, self.source)

    def within(self, prefix: str) -> RotorValidationError:
        """The same error with its field path placed under `prefix` (e.g. 'sections[1]')."""
        return RotorValidationError(join(prefix, self.field), self.value, self.rule, source=self.source)

    def in_file(self, source: str | os.PathLike) -> RotorValidationError:
        """The same error, attributed to the file `source`."""
        return RotorValidationError(self.field, self.value, self.rule, source=os.fspath(source))


def short_repr(value: Any, limit: int = 100) -> str:
    """repr(value), cut in the middle if longer than `limit` (a 400-digit integer, a long string)."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[: limit // 2]}...{text[-limit // 4 :]} ({len(text)} characters)"


def _rebuild_error(field, value, rule, source):
    return RotorValidationError(field, value, rule, source=source)


def join(prefix: str, field: str) -> str:
    if not prefix:
        return field
    if not field:
        return prefix
    return prefix + field if field.startswith("[") else f"{prefix}.{field}"


@contextmanager
def within(prefix: str) -> Iterator[None]:
    try:
        yield
    except RotorValidationError as err:
        raise err.within(prefix) from None


#: torchrotor's own folder: a warning points at the first line outside it
_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def user_stacklevel() -> int:
    """The `stacklevel` for warnings.warn that points at the first caller outside torchrotor (the
    user's line, however deep inside the package the warning is raised); call it where you warn."""
    import sys
    import types

    frame: types.FrameType | None = sys._getframe(1)
    level = 1
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(_PACKAGE + os.sep):
        frame, level = frame.f_back, level + 1
    return level
