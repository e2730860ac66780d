"""`torchrotor stability`: API 617's Level I analysis at the rated speed: Q_A from the rotor
file's [[stages]] (or --qa), the first forward mode's log decrement from 0 to 10 Q_A, Q_0 and the
screening criteria; stability.csv and the figure in --out (default out/stability)."""

from __future__ import annotations

from ..analyses.stability import level1_stability
from ..arguments import print_json
from .common import load_rotor, output_folder


def register(sub, rotor_command) -> None:
    p = rotor_command(
        sub,
        "stability",
        "API 617 Level I stability: log decrement against applied cross-coupling, Q_A, Q_0, pass or fail",
        run_stability,
        files=True,
    )
    p.add_argument("--at", type=float, action="append", default=None, help="where the cross-coupling acts, m (repeat)")
    p.add_argument(
        "--qa", type=float, default=None, help="the anticipated cross-coupling Q_A, N/m (default: the stages')"
    )


def run_stability(args) -> int:
    rotor = load_rotor(args)
    out = output_folder(args)
    result = level1_stability(rotor, args.rpm, at=args.at, qa_n_per_m=args.qa)
    files = []
    if out is not None:
        figure = out / f"stability.{args.format}"
        result.plot(figure)
        files = [result.write_csv(out / "stability.csv"), figure]
    if args.json:
        print_json({**result.to_dict(), "files": [str(f) for f in files]})
        return 0
    where = ", ".join(f"{x:g} m ({100 * w:.0f} %)" for x, w in zip(result.stations_m, result.shares))
    print(f"{rotor.name or args.rotor}: API 617 Level I stability at {result.rpm:g} rpm; cross-coupling at {where}")
    print(f"Q_A = {result.qa_n_per_m:,.0f} N/m")
    q0 = "not reached (stable over the sweep)" if result.q0_n_per_m is None else f"{result.q0_n_per_m:,.0f} N/m"
    print(f"Q_0 = {q0}")
    for name, (value, limit, ok) in result.checks.items():
        label = {"log_decrement_at_qa": "log decrement at Q_A", "q0_over_qa": "Q_0 / Q_A"}[name]
        print(f"  {label:22} {value:10.4g}  (needs >= {limit:g})  {'pass' if ok else 'FAIL'}")
    print("Level I passes" if result.passes else "Level II required (API 617)")
    if files:
        print("wrote", ", ".join(str(f) for f in files))
    return 0
