"""What every command line here shares: the one-line argparse error, the argument types
(speeds, counts, ranges, frequencies; each refusal names the flag's value) and strict JSON output.

Used by `torchrotor` and `python -m surrogate.check`.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from ..model import Rotor
from ..validation import bounded, integer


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


class ArgumentParser(argparse.ArgumentParser):
    """argparse with a one-line error: 'torchrotor modes: error: ... (see torchrotor modes --help)', status 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def number(text: str, minimum: float = 0.0, strict: bool = False) -> float:
    """A flag's number, by the validation toolkit's rule (ValueError: the caller names the flag)."""
    return bounded(float(text), "value", minimum, strict)


def speed(text: str) -> float:
    """A spin speed in rev/min: finite, >= 0."""
    try:
        return number(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a spin speed in rpm, finite and >= 0") from None


def positive(text: str) -> float:
    try:
        return number(text, strict=True)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a positive number") from None


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        return integer(int(text), "value", minimum=1)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a positive integer") from None


def speed_list(text: str) -> list[float]:
    """'0:3000:31' (start:stop:count, inclusive) or '0,1500,3000' (rev/min)."""
    try:
        if ":" in text:
            a, b, n = text.split(":")
            count = int(n)
            if count < 2:
                raise ValueError
            return np.linspace(number(a), number(b), count).tolist()
        return [number(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--rpm {text!r}: expected START:STOP:COUNT (COUNT >= 2) or a comma list, speeds finite and >= 0"
        ) from None


def speed_range(text: str) -> tuple[float, float]:
    try:
        lo, hi = (number(v) for v in text.split(":"))
        if hi < lo:
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(f"--operating {text!r}: expected MIN:MAX in rpm, 0 <= MIN <= MAX") from None
    return lo, hi


def orders(text: str) -> list[float]:
    try:
        return [number(v, strict=True) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a comma list of positive excitation orders") from None


def int_list(text: str) -> list[int]:
    try:
        return [int(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a comma list of integers") from None


def cutoff(text: str) -> float | str | None:
    """--cutoff-hz: a frequency in Hz, 'auto' (the default basis's own ceiling) or 'full' (no reduction)."""
    if text in ("auto", "full"):
        return None if text == "full" else text
    try:
        return number(text, strict=True)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a positive frequency in Hz, 'auto' or 'full'") from None


def load_rotor(args) -> Rotor:
    """The rotor file of a subcommand, with --rigid-disks and --paper-shear-scaling applied."""
    rotor = Rotor.from_toml(args.rotor)
    if getattr(args, "rigid_disks", False):
        rotor = rotor.rigid_disks()
    if getattr(args, "paper_shear_scaling", False):
        rotor = rotor.replace(paper_shear_scaling=True)
    return rotor


def output_folder(args) -> Path | None:
    """The output folder, made before any work so that a bad --out costs nothing; None with --json
    and no --out (nothing is written)."""
    if args.json and args.out is None:
        return None
    out = Path(args.out if args.out is not None else f"{args.command}_out")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"--out {str(out)!r}: cannot make this folder ({e.strerror or e})") from None
    return out


def progress_wanted(args) -> bool:
    """Progress unless --no-progress (a bar on a terminal, plain lines in a log file: Progress)."""
    return not args.no_progress
