"""`torchrotor runup`: the unbalance response while the speed changes at constant accelerations
(run-up, or coast-down with negative ones): each run's peak amplitude and its speed at every
station, against the steady response's; peaks.csv and the figure in --out (default out/runup)."""

from __future__ import annotations

import argparse

from ..analyses.run_up import run_up
from ..arguments import positive_int, print_json
from .common import load_rotor, number, output_folder
from .response_commands import UNBALANCE_HELP, stations, unbalance


def rpm_pair(text: str) -> tuple[float, float]:
    try:
        a, b = (number(v) for v in text.split(":"))
        if a == b:
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--speeds {text!r}: expected FROM:TO in rpm, both finite and >= 0, different (FROM > TO: a coast-down)"
        ) from None
    return a, b


def accelerations(text: str) -> list[float]:
    try:
        out = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--accel {text!r}: expected a comma list of accelerations, rpm/s") from None
    return out


def register(sub, rotor_command) -> None:
    p = rotor_command(
        sub,
        "runup",
        "run-up / coast-down through critical speeds: peak amplitude and its speed against the acceleration",
        run_runup,
        one_speed=False,
        progress=True,
        files=True,
    )
    p.add_argument("--unbalance", type=unbalance, action="append", required=True, help=UNBALANCE_HELP)
    p.add_argument(
        "--speeds", type=rpm_pair, required=True, help="the run's speeds FROM:TO, rpm (FROM > TO: a coast-down)"
    )
    p.add_argument(
        "--accel", type=accelerations, required=True, help="accelerations A[,A2...], rpm/s (negative: coast-down)"
    )
    p.add_argument("--stations", type=stations, default=None, help="positions, m (default: each disk and bearing)")
    p.add_argument(
        "-n",
        "--modes",
        dest="n_modes",
        type=positive_int,
        default=None,
        help="modes in the basis (default: those below --cutoff-hz)",
    )
    p.add_argument(
        "--cutoff-hz", type=float, default=None, help="the basis's modes below this, Hz (default 3 x the top spin)"
    )


def run_runup(args) -> int:
    rotor = load_rotor(args)
    out = output_folder(args)
    rpm_from, rpm_to = args.speeds
    result = run_up(
        rotor,
        args.unbalance,
        rpm_from,
        rpm_to,
        args.accel,
        stations=args.stations,
        n_modes=args.n_modes,
        cutoff_hz=args.cutoff_hz,
        progress=not args.no_progress,
    )
    rows = result.peaks()
    files = []
    if out is not None:
        figure = out / f"run_up.{args.format}"
        result.plot(figure)
        files = [result.write_csv(out / "peaks.csv"), figure]
    if args.json:
        print_json({"rotor": rotor.name, "rpm_from": rpm_from, "rpm_to": rpm_to, "basis_size": result.basis_size,
                    "files": [str(f) for f in files], "peaks": rows})  # fmt: skip
        return 0
    kind = "run-up" if rpm_to > rpm_from else "coast-down"
    print(f"{rotor.name or args.rotor}: {kind} {rpm_from:g} -> {rpm_to:g} rpm, modal basis of {result.basis_size}")
    print(
        f"{'rpm/s':>9} {'station':>12} {'peak rpm':>10} {'amp (um)':>10} {'steady rpm':>11} {'steady (um)':>11} ratio"
    )
    for r in rows:
        print(
            f"{r['acceleration_rpm_per_s']:9g} {r['station']:>12} {r['rpm']:10.1f} {1e6 * r['amplitude_m']:10.4g}"
            f" {r['steady_rpm']:11.1f} {1e6 * r['steady_amplitude_m']:11.4g} {r['ratio']:5.3f}"
        )
    if files:
        print("wrote", ", ".join(str(f) for f in files))
    return 0
