"""`torchrotor report`: the lateral analysis as one HTML page with its figures and JSON
(report/): model, Campbell diagram, critical speeds and API 684 margins, API 617 unbalance
response, UCS map, bearing loads, Level I stability."""

from __future__ import annotations

from ..arguments import print_json
from ..report import lateral_report
from .common import load_rotor, output_folder, progress_wanted, speed_range


def register(sub, rotor_command) -> None:
    p = rotor_command(
        sub,
        "report",
        "the lateral analysis report: one HTML page (Campbell, margins, API 617 unbalance response, UCS, loads,"
        " Level I stability) and its JSON",
        run_report,
        one_speed=False,
        progress=True,
        files=True,
    )
    p.add_argument("--operating", type=speed_range, required=True, help="operating range MIN:MAX rpm (MAX: the MCS)")
    p.add_argument(
        "--at", type=float, action="append", default=None, help="Level I: where the cross-coupling acts, m (repeat)"
    )
    p.add_argument("--qa", type=float, default=None, help="Level I: the anticipated cross-coupling Q_A, N/m")


def run_report(args) -> int:
    rotor = load_rotor(args)
    out = output_folder(args)
    if args.operating[0] <= 0:
        raise ValueError(f"--operating {args.operating[0]:g}:{args.operating[1]:g}: the minimum must be above 0 rpm")
    report = lateral_report(rotor, args.operating, args.at, args.qa, progress=progress_wanted(args))
    files = report.write(out, args.format) if out is not None else []
    if args.json:
        print_json({**report.content, "files": [str(f) for f in files]})
        return 0
    v = report.content["verdicts"]
    word = {True: "pass", False: "FAIL", None: "not checked"}
    print(f"{rotor.name or args.rotor}: lateral analysis over {args.operating[0]:g}-{args.operating[1]:g} rpm")
    print(f"  critical speed margins (API 684): {word[v['critical_speed_margins']]}")
    print(f"  unbalance response margins (API 617 unbalance): {word[v['response_margins']]}")
    print(f"  Level I stability (API 617): {word[v['level1_stability']]}")
    if files:
        print(f"wrote {files[0]} ({len(files) - 1} more files beside it)")
    return 0
