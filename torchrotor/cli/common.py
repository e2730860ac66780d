"""What every `torchrotor` command shares: the one-line argparse error, the argument types
(speeds, ranges, frequencies; each refusal names the flag's value), the rotor file as the flags
modify it, the output folder and the extras a command needs.  Strict JSON output and the integer
type, which `python -m surrogate.check` uses too, are in torchrotor/arguments.py.
"""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

import numpy as np

from ..model import Rotor
from ..plausibility import check_plausible
from ..validation import bounded


@contextlib.contextmanager
def needs_extra(extra: str, command: str):
    """Imports inside this block come with `extra`; without it, a one-line error naming the
    extra to install (a ValueError: `main` prints it and exits 2), not a traceback."""
    try:
        yield
    except ImportError as err:
        raise ValueError(f'{command} needs the [{extra}] extra: pip install "torchrotor[{extra}]" ({err})') from None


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


def once(pairs, flag: str, advice: str, show=None) -> dict:
    """NAME=VALUE pairs of a repeatable flag (--set, --vary) as a dict; a name given twice is
    refused, naming it (and both values, shown by `show`, if given) with `advice`."""
    out: dict = {}
    for name, value in pairs or []:
        if name in out:
            both = "" if show is None else f" ({show(out[name])} and {show(value)})"
            raise ValueError(f"{flag} {name}: given twice{both}; {advice}")
        out[name] = value
    return out


def positive_values(text: str, spacing) -> list[float]:
    """'LOW:HIGH:COUNT' (spacing(LOW, HIGH, COUNT), inclusive; 0 < LOW < HIGH, COUNT >= 2) or a
    comma list of positive numbers (ValueError: the caller names the flag)."""
    if ":" in text:
        a, b, n = text.split(":")
        lo, hi, count = number(a, strict=True), number(b, strict=True), int(n)
        if count < 2 or hi <= lo:
            raise ValueError
        return [float(v) for v in spacing(lo, hi, count)]
    return [number(v, strict=True) for v in text.split(",")]


#: the --rpm forms of every command that takes several speeds (speed_list)
SPEEDS_HELP = "speeds, rev/min: one (3000), a comma list (0,1500,3000) or START:STOP:COUNT (0:3000:31)"


def speed_list(text: str) -> list[float]:
    """'3000' (one speed), '0,1500,3000' (a list) or '0:3000:31' (start:stop:count, inclusive), rev/min."""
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
            f"--rpm {text!r}: expected one speed, a comma list or START:STOP:COUNT (COUNT >= 2), speeds finite and >= 0"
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
    """The rotor file of a subcommand, with --rigid-disks and --paper-shear-scaling applied; a number
    that looks like a unit mistake is refused by name unless --accept-unusual (then it warns)."""
    rotor = Rotor.from_toml(args.rotor, accept_unusual=True, quiet=True)  # checked below, as modified
    if getattr(args, "rigid_disks", False):
        rotor = rotor.rigid_disks()
    if getattr(args, "paper_shear_scaling", False):
        rotor = rotor.replace(paper_shear_scaling=True)
    check_plausible(rotor, getattr(args, "accept_unusual", False), args.rotor)
    return rotor


#: where a command writes when --out is not given: out/<command> (ignored by the repository's .gitignore)
DEFAULT_OUT = "out"


def default_folder(command: str) -> str:
    """The folder a command writes to without --out: out/<command>, never the current folder itself."""
    return f"{DEFAULT_OUT}/{command}"


def output_folder(args) -> Path | None:
    """The output folder (--out, default out/<command>), made before any work so that a bad --out
    costs nothing; None with --json and no --out (nothing is written)."""
    if args.json and args.out is None:
        return None
    out = Path(args.out if args.out is not None else default_folder(args.command))
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"--out {str(out)!r}: cannot make this folder ({e.strerror or e})") from None
    return out


def progress_wanted(args) -> bool:
    """Progress unless --no-progress (a bar on a terminal, plain lines in a log file: Progress)."""
    return not args.no_progress
