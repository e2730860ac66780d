"""The `torchrotor` parser: every subcommand, each shared idea spelled one way on every command
where it applies, and `main` (one-line errors and warnings, exit status 2 for bad input).
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings

from ..arguments import positive_int
from ..validation import RotorValidationError
from ..version import __version__
from . import (
    commands,
    dataset_commands,
    frf_command,
    report_command,
    response_commands,
    run_up_command,
    sensitivity_commands,
    stability_command,
    static_command,
    whatif_command,
)
from .common import (
    SPEEDS_HELP,
    ArgumentParser,
    cutoff,
    default_folder,
    int_list,
    orders,
    positive,
    speed,
    speed_list,
    speed_range,
)


def _rotor_command(
    sub,
    name: str,
    help: str,
    run,
    *,
    one_speed: bool = True,
    n: int | None = None,
    n_what: str = "modes",
    reduces: bool = False,
    rigid: bool = False,
    progress: bool = False,
    files: bool = False,
) -> argparse.ArgumentParser:
    """A subcommand on one rotor file, with each shared idea spelled one way on every command
    where it applies: --rpm (one speed), -n/--modes, --paper-shear-scaling, --rigid-disks,
    --cutoff-hz, --no-progress, --out/--format and --json."""
    p = sub.add_parser(name, help=help)
    p.add_argument("rotor", help="rotor file (TOML)")
    if one_speed:
        p.add_argument("--rpm", type=speed, default=0.0, help="spin speed, rev/min (default 0)")
    if n is not None:
        p.add_argument(
            "-n", "--modes", dest="n_modes", type=positive_int, default=n, help=f"how many {n_what} (default {n})"
        )
    p.add_argument("--paper-shear-scaling", action="store_true", help="kGA * S^2, as the paper's Table 2 behaves")
    p.add_argument(
        "--accept-unusual",
        action="store_true",
        help="solve a rotor whose numbers look like unit mistakes or lie beyond the model (refused otherwise;"
        " each is then a warning)",
    )
    if rigid:
        p.add_argument("--rigid-disks", action="store_true", help="ND = 0: the flexible-shaft/rigid-disk model")
    if reduces:
        p.add_argument(
            "--cutoff-hz",
            type=cutoff,
            default="auto",
            help="reduced solve on the modes below this, Hz; 'full' for none (default auto: the"
            " basis's own ceiling for the default basis, none for a basis named in the rotor file)",
        )
    if progress:
        p.add_argument(
            "--no-progress",
            action="store_true",
            help="no progress (otherwise a bar on a terminal, plain lines in a log file)",
        )
    if files:
        p.add_argument(
            "--out",
            default=None,
            help=f"output folder (default {default_folder(name)}; with --json and no --out nothing is written)",
        )
        p.add_argument("--format", choices=["png", "pdf", "svg"], default="png", help="figure format (default png)")
    p.add_argument("--json", action="store_true", help="machine-readable output (strict JSON on stdout)")
    p.set_defaults(run=run)
    return p


def build_parser() -> argparse.ArgumentParser:

    p = ArgumentParser(
        prog="torchrotor",
        description="Coupled shaft/disk natural frequencies of spinning rotors (Timoshenko shaft, elastic disks,"
        " journal bearings): modes, Campbell diagrams, critical speeds, unbalance response, datasets and a"
        " surrogate. A rotor file is TOML in SI units (docs/rotor-file.md).",
        epilog="Start with: torchrotor modes data/turbine_generator.toml --rpm 3000. Each command has its own"
        " --help. Bad input exits with status 2 and a one-line message.",
    )
    p.add_argument("--version", action="version", version=f"torchrotor {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    m = _rotor_command(
        sub,
        "modes",
        "lowest natural frequencies of a rotor at one speed (as the paper's Table 3)",
        commands.run_modes,
        n=15,
        reduces=True,
        rigid=True,
    )
    m.add_argument(
        "--whirl",
        choices=["forward", "backward", "both"],
        default="forward",
        help="which modes to list (default forward; 'both' lists by |frequency|)",
    )
    m.add_argument(
        "--allow-unresolved",
        action="store_true",
        help="print modes beyond what the basis resolves (marked UNRESOLVED) and exit 0; without it they are"
        " left out and the exit status is 1",
    )
    _rotor_command(
        sub,
        "tables",
        "the paper's Tables 1-3 (convergence study) beside ours",
        commands.run_tables,
        one_speed=False,
        progress=True,
    )

    c = _rotor_command(
        sub,
        "campbell",
        "Campbell diagram (shaft and disk views), critical speeds, margins",
        commands.run_campbell,
        one_speed=False,
        reduces=True,
        rigid=True,
        progress=True,
        files=True,
    )
    c.add_argument(
        "--rpm",
        type=speed_list,
        default=None,
        help=f"{SPEEDS_HELP} (default 31 speeds up to 1.25 x the top of --operating, else 0:3000:31)",
    )
    c.add_argument("--orders", type=orders, default=[1.0], help="excitation orders, e.g. 1,2 (default 1)")
    c.add_argument(
        "--window",
        type=positive,
        default=None,
        help="frequency window, Hz (default: framing the crossings with the --orders lines over the sweep)",
    )
    c.add_argument("--operating", type=speed_range, default=None, help="operating range MIN:MAX rpm: API 684 margins")

    _rotor_command(
        sub,
        "shapes",
        "mode shapes, rigid-disk and elastic-disk models side by side (Fig. 8)",
        commands.run_shapes,
        n=10,
        n_what="forward modes",
        reduces=True,
        files=True,
    )

    v = _rotor_command(
        sub,
        "converge",
        "convergence study in NS1, NS2, ND (as the paper's Tables 1-3)",
        commands.run_converge,
        n=15,
        n_what="forward modes",
        progress=True,
    )
    v.add_argument("--bending", type=int_list, default=[10, 15, 20, 22, 24, 26], help="NS1 values (default 10,...,26)")
    v.add_argument("--shear", type=int_list, default=[0, 5, 10, 15], help="NS2 values (default 0,5,10,15)")
    v.add_argument("--disk", type=int_list, default=[0, 1, 2, 5], help="ND values (default 0,1,2,5)")
    v.add_argument("--digits", type=int, default=3, help="decimals compared for the '*' marks")

    _rotor_command(
        sub,
        "compare",
        "rigid-disk vs elastic-disk model side by side (Fig. 6a vs 6b)",
        commands.run_compare,
        n=15,
        reduces=True,
    )

    sensitivity_commands.register(sub, _rotor_command)
    sensitivity_commands.register_tune(sub, _rotor_command)
    response_commands.register(sub, _rotor_command)
    run_up_command.register(sub, _rotor_command)
    static_command.register(sub, _rotor_command)
    stability_command.register(sub, _rotor_command)
    frf_command.register(sub, _rotor_command)
    report_command.register(sub, _rotor_command)
    dataset_commands.register(sub)
    whatif_command.register(sub)
    return p


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning as the CLI's other messages are: one line, no source location."""
    print(f"torchrotor: warning: {message}", file=sys.stderr)


def _kept(args) -> str:
    """What an interrupted command kept, and how to resume it."""
    if args.command == "generate":
        return f"the shards already written to {args.out} are kept: run the same command again to resume"
    if args.command == "tune":
        return "nothing was written (the iterations above show how far the search got)"
    return "nothing was written (results are written when the work is done)"


def main(argv=None) -> int:

    args = build_parser().parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _one_line_warning
            return args.run(args)
    except KeyboardInterrupt:  # Ctrl-C: one line, what was kept and how to go on; no traceback
        print(f"torchrotor {args.command}: interrupted; {_kept(args)}", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `torchrotor ... | head`: the reader left, not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except RotorValidationError as e:
        print(f"torchrotor: invalid input: {e}", file=sys.stderr)
        return 2
    except OSError as e:  # a missing file, an unwritable output path, an unreachable scheduler
        print(f"torchrotor: {e}", file=sys.stderr)
        return 2
    except ValueError as e:
        print(f"torchrotor: {e}", file=sys.stderr)
        return 2
