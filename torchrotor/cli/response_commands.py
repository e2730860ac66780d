"""`torchrotor response` (the unbalance response: Bode and polar plots, peaks, half-power AF,
API 684 margins) and `torchrotor ucs` (the undamped critical speed map)."""

from __future__ import annotations

import argparse
import math

import numpy as np

from ..analyses.response import Unbalance, unbalance_response
from ..analyses.response_peaks import peak_rows
from ..analyses.ucs import critical_speed_map
from ..arguments import print_json
from ..reports.tables import write_csv
from .common import SPEEDS_HELP, load_rotor, number, output_folder, positive_values, speed_list, speed_range

UNBALANCE_HELP = "disk=I,me=KG_M[,phase=DEG] or x=M,me=KG_M[,phase=DEG]; repeat for several"


def unbalance(text: str) -> Unbalance:
    """--unbalance 'disk=0,me=1e-3,phase=90' (disk 0-based) or 'x=2.6,me=1e-3' (m from the left end)."""
    try:
        fields = dict(part.split("=", 1) for part in text.split(","))
        if set(fields) - {"disk", "x", "me", "phase"} or "me" not in fields:
            raise ValueError
        return Unbalance(
            magnitude=float(fields["me"]),
            phase_deg=float(fields.get("phase", 0.0)),
            position=float(fields["x"]) if "x" in fields else None,
            disk=int(fields["disk"]) if "disk" in fields else None,
        )
    except ValueError as e:
        detail = f" ({e})" if str(e) else ""
        raise argparse.ArgumentTypeError(f"--unbalance {text!r}: expected {UNBALANCE_HELP}{detail}") from None


def stations(text: str) -> list[float]:
    try:
        return [number(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--stations {text!r}: expected a comma list of positions in m, >= 0"
        ) from None


def stiffness_range(text: str) -> list[float]:
    """'1e7:1e11:41' (log-spaced, inclusive) or a comma list, N/m."""
    try:
        return positive_values(text, lambda lo, hi, n: np.logspace(math.log10(lo), math.log10(hi), n))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--stiffness {text!r}: expected LOW:HIGH:COUNT (log-spaced, 0 < LOW < HIGH, COUNT >= 2)"
            " or a comma list, N/m"
        ) from None


def register(sub, rotor_command) -> None:
    p = rotor_command(
        sub,
        "response",
        "unbalance response: Bode and polar plots, peaks, half-power AF, API 684 margins",
        run_response,
        one_speed=False,
        files=True,
    )
    p.add_argument("--unbalance", type=unbalance, action="append", required=True, help=UNBALANCE_HELP)
    p.add_argument("--rpm", type=speed_list, default=None, help=f"{SPEEDS_HELP} (default 0:3600:361)")
    p.add_argument("--stations", type=stations, default=None, help="positions, m (default: each disk and bearing)")
    p.add_argument("--operating", type=speed_range, default=None, help="operating range MIN:MAX rpm: API 684 margins")

    u = rotor_command(
        sub,
        "ucs",
        "undamped critical speed map: critical speeds against bearing stiffness (log-log)",
        run_ucs,
        one_speed=False,
        n=4,
        files=True,
    )
    u.add_argument(
        "--stiffness",
        type=stiffness_range,
        default=None,
        help="LOW:HIGH:COUNT N/m, log-spaced (default 41 values from 1/100 of the swept bearings' smallest k"
        " to 100 x their largest)",
    )
    u.add_argument("--bearings", default=None, help="comma list of the bearings swept, 0-based (default all)")
    u.add_argument("--planar", action="store_true", help="natural frequencies at rest (no gyroscopics)")
    u.add_argument("--operating", type=speed_range, default=None, help="operating range MIN:MAX rpm, shaded")


def run_response(args) -> int:
    rotor = load_rotor(args)
    out = output_folder(args)
    rpm = args.rpm if args.rpm is not None else speed_list("0:3600:361")
    resp = unbalance_response(rotor, args.unbalance, rpm, args.stations)
    peaks = resp.peaks()
    rows = peak_rows(peaks, args.operating)
    files = []
    if out is not None:
        bode, polar = out / f"bode.{args.format}", out / f"polar.{args.format}"
        resp.plot_bode(bode, operating_rpm=args.operating)
        resp.plot_polar(polar)
        files = [
            resp.write_csv(out / "response.csv"),
            write_csv(out / "peaks.csv", rows, ("station", "rpm")),
            bode,
            polar,
        ]
    if args.json:
        print_json({"rotor": rotor.name, "files": [str(f) for f in files], "peaks": rows, "response": resp.rows()})
        return 0
    print(
        f"{rotor.name or args.rotor}: unbalance response at {len(resp.rpm)} speeds {resp.rpm[0]:g}-{resp.rpm[-1]:g} rpm"
    )
    print(f"{'station':>12} {'x (m)':>8} {'peak rpm':>10} {'amp (um)':>10} {'AF':>7}  half-power rpm")
    for r in rows:
        # a band that runs past an end of the sweep has no AF: say so rather than print nan
        lo, hi = (f"{v:.1f}" if math.isfinite(v) else "(past the sweep)" for v in r["rpm_half_power"])
        af = r["amplification_factor"]
        line = (
            f"{r['station']:>12} {r['x_m']:8.3f} {r['rpm']:10.1f} {1e6 * r['amplitude_m']:10.3g}"
            f" {f'{af:7.1f}' if math.isfinite(af) else '      -'}  {lo}-{hi}"
        )
        if args.operating and r["ok"] is not None:
            line += f"  margin {r['margin_percent']:.1f} % (API 684 needs {r['required_percent']:.1f} %)"
            line += "  ok" if r["ok"] else "  NOT OK"
        print(line)
    if not rows:
        print("  no resonance peak in the sweep")
    if files:
        print("wrote", ", ".join(str(f) for f in files))
    return 0


def run_ucs(args) -> int:
    rotor = load_rotor(args)
    out = output_folder(args)
    bearings = None
    if args.bearings is not None:
        try:
            bearings = [int(b) for b in args.bearings.split(",")]
        except ValueError:
            raise ValueError(f"--bearings {args.bearings!r}: expected a comma list of bearing indices") from None
    ucs = critical_speed_map(rotor, args.stiffness, args.n_modes, bearings, not args.planar, args.operating)
    files = []
    if out is not None:
        ucs.plot(out / f"ucs.{args.format}")
        files = [ucs.write_csv(out / "ucs.csv"), out / f"ucs.{args.format}"]
    actual = [{"stiffness_n_per_m": k, "rpm": r} for k, r in ucs.actual()]
    if args.json:
        print_json(
            {
                "rotor": rotor.name,
                "gyroscopic": ucs.gyroscopic,
                "bearings": list(ucs.swept),
                "files": [str(f) for f in files],
                "map": ucs.rows(),
                "at_bearing_stiffness": actual,
            }
        )
        return 0
    kind = "forward synchronous, with gyroscopics" if ucs.gyroscopic else "planar: natural frequencies at rest"
    print(f"{rotor.name or args.rotor}: undamped critical speeds ({kind}), bearings {list(ucs.swept)} swept")
    print(f"{'k (N/m)':>10} " + " ".join(f"{'mode ' + str(m + 1):>10}" for m in range(ucs.critical_rpm.shape[1])))
    for k, row in zip(ucs.stiffness, ucs.critical_rpm):
        print(f"{k:10.3g} " + " ".join(f"{r:10.1f}" for r in row))
    for i, k in ucs.bearing_stiffness.items():
        at = ucs.at_stiffness(k)
        print(f"bearing {i} (k = {k:.3g} N/m): " + ", ".join(f"{r:.1f}" for r in at) + " rpm")
    if files:
        print("wrote", ", ".join(str(f) for f in files))
    return 0
