"""`torchrotor sensitivities` (how the lowest frequencies and damping ratios move with rotor
numbers) and `torchrotor tune` (rotor numbers that clear an operating band)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..analyses.sensitivities import sensitivities
from ..analyses.tune import tune
from ..arguments import print_json
from ..model.design_numbers import is_scale
from .common import (
    SPEEDS_HELP,
    load_rotor,
    needs_extra,
    number,
    once,
    orders,
    output_folder,
    progress_wanted,
    speed_list,
    speed_range,
)

#: the tuned rotor file, in --out
TUNED = "tuned.toml"


def register(sub, rotor_command) -> None:
    p = rotor_command(
        sub,
        "sensitivities",
        "d f / d p and d zeta / d p of the lowest modes for rotor numbers (paths), and (p / f) d f / d p",
        run_sensitivities,
        one_speed=False,
        n=10,
        reduces=True,
    )
    p.add_argument(
        "--paths",
        required=True,
        help="comma list of rotor-file paths, e.g. 'disks[*].thickness,bearings[each].k'"
        " ([*]: one number on every entry; [each]: each entry on its own)",
    )
    p.add_argument("--rpm", type=speed_list, default=[0.0], help=f"{SPEEDS_HELP} (default 0)")


def run_sensitivities(args) -> int:
    rotor = load_rotor(args)
    paths = [p.strip() for p in args.paths.split(",") if p.strip()]
    if not paths:
        raise ValueError(f"--paths {args.paths!r}: give at least one path")
    result = sensitivities(rotor, paths, rpm=args.rpm, n_modes=args.n_modes, cutoff_hz=args.cutoff_hz)
    if args.json:
        print_json(
            {"rotor": rotor.name, "paths": result.paths, "values": result.values.tolist(), "rows": result.rows()}
        )
        return 0
    print(f"{rotor.name or args.rotor}: (p / f) d f / d p, the relative change of each frequency per relative change")
    for j, path in enumerate(result.paths):
        what = f"{path}, the scale of its table" if is_scale(rotor, path) else path
        print(f"  p{j + 1} = {what} = {result.values[j]:.6g}")
    head = " ".join(f"{'p' + str(j + 1):>9}" for j in range(len(result.paths)))
    for s, rpm in enumerate(result.rpm):
        print(f"{rpm:g} rpm\n{'mode':>4} {'f (Hz)':>10} {head}")
        for k in range(result.shaft_view_hz.shape[1]):
            why = result.reasons[s][k]
            cells = " ".join(f"{x:9.3g}" for x in result.normalized[s, k]) if why is None else f"  ({why})"
            print(f"{k + 1:4d} {result.shaft_view_hz[s, k]:10.4f} {cells}")
    return 0


def _vary(text: str) -> tuple[str, tuple[float, float]]:
    """--vary 'PATH=LOW:HIGH'."""
    try:
        path, bounds = text.split("=")
        lo, hi = (number(v, minimum=-math.inf) for v in bounds.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--vary {text!r}: expected PATH=LOW:HIGH, e.g. 'disks[*].thickness=0.16:0.24'"
        ) from None
    return path.strip(), (lo, hi)


def _margin(text: str) -> str | float:
    """--margin API684, 15% or 0.15."""
    if text.upper() == "API684":
        return "API684"
    try:
        value = number(text[:-1]) / 100 if text.endswith("%") else number(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--margin {text!r}: expected API684, a percentage (15%) or a fraction"
        ) from None
    return value


def register_tune(sub, rotor_command) -> None:
    p = rotor_command(
        sub,
        "tune",
        "move every critical speed out of the operating band by its separation margin, smallest change",
        run_tune,
        one_speed=False,
        files=True,
        progress=True,
    )
    p.add_argument(
        "--vary",
        type=_vary,
        action="append",
        required=True,
        help="PATH=LOW:HIGH (repeat for more; 'bearings[*].k': one k on every bearing,"
        " 'bearings[each].k': each bearing's on its own)",
    )
    p.add_argument("--operating", type=speed_range, required=True, help="operating band MIN:MAX, rpm")
    p.add_argument("--orders", type=orders, default=[1.0], help="excitation orders, e.g. 1,2 (default 1)")
    p.add_argument(
        "--margin", type=_margin, default="API684", help="API684 (default), a percentage (15%%) or a fraction"
    )
    p.add_argument(
        "--surrogate",
        nargs="?",
        const="shipped",
        default=None,
        metavar="FILE",
        help="a fast first pass with a surrogate (default: the shipped one) to start the exact search near its answer",
    )


def run_tune(args) -> int:
    rotor = load_rotor(args)
    if args.out is not None and Path(args.out).suffix == ".toml":
        raise ValueError(f"--out {args.out!r}: a folder (the tuned rotor is written into it as {TUNED})")
    vary = once(args.vary, "--vary", "vary each path once")
    out = output_folder(args)
    initial, first = None, None
    if args.surrogate is not None:
        with needs_extra("surrogate", "tune --surrogate"):
            from surrogate import Surrogate
            from surrogate.tune import first_pass

        model = Surrogate.load(None if args.surrogate == "shipped" else args.surrogate)
        first = first_pass(model, rotor, vary, args.operating, args.orders, args.margin)
        initial = first.values
        if not args.json:
            print(first.summary())
    result = tune(
        rotor,
        vary,
        args.operating,
        orders=args.orders,
        margin=args.margin,
        initial=initial,
        progress=progress_wanted(args),
    )
    rotor_file = figure = None
    if out is not None:
        rotor_file, figure = out / TUNED, out / f"tuned_campbell.{args.format}"
        result.rotor.to_toml(rotor_file)
        result.plot(figure)
    if args.json:
        print_json(
            {
                "success": result.success,
                "message": result.message,
                "changes": result.changes(),
                "files": [] if out is None else [str(rotor_file), str(figure)],
                "surrogate_first_pass": None
                if first is None
                else {"start": first.values, "candidates": first.candidates, "feasible": first.feasible},
            }
        )
        return 0 if result.success else 1
    print(result.message)
    print(f"{'path':<28} {'before':>12} {'after':>12} {'change':>9}  bounds")
    for c in result.changes():
        lo, hi = c["bounds"]
        print(f"{c['path']:<28} {c['before']:12.6g} {c['after']:12.6g} {c['change_percent']:8.2f}%  {lo:g}:{hi:g}")
    print(f"wrote {rotor_file} and {figure}")
    return 0 if result.success else 1
