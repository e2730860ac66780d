"""What every command line of the project shares below the `torchrotor` command itself (its
parser, torchrotor/cli/, and `python -m surrogate.check`): strict JSON output and the integer
argument type.  A library module, so that surrogate/ does not import the torchrotor CLI.
"""

from __future__ import annotations

import argparse
import json
import math

from .validation import integer


def json_safe(obj):
    """obj with every non-finite float (NaN, +-inf) replaced by None: bare NaN is not JSON."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    return obj


def print_json(obj, indent: int | None = 1) -> None:
    """`--json` output: strict JSON on stdout (a NaN, e.g. the damping ratio of a rigid-body mode, is null)."""
    print(json.dumps(json_safe(obj), indent=indent, allow_nan=False))


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        return integer(int(text), "value", minimum=1)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a positive integer") from None
