"""`torchrotor sensitivities`: how the lowest frequencies and damping ratios move with rotor numbers."""

from __future__ import annotations

from ..results.sensitivities import sensitivities
from .common import load_rotor, print_json, speed_list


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
        help="comma list of rotor-file paths, e.g. 'disks[*].thickness,bearings[*].k' (a wildcard: each entry)",
    )
    p.add_argument("--rpm", type=speed_list, default=[0.0], help="speeds, rev/min: 3000, 0,1500,3000 or 0:3000:7")


def run_sensitivities(args) -> int:
    rotor = load_rotor(args)
    paths = [p.strip() for p in args.paths.split(",") if p.strip()]
    if not paths:
        raise ValueError(f"--paths {args.paths!r}: give at least one path")
    result = sensitivities(rotor, paths, rpm=args.rpm, n=args.n, cutoff_hz=args.cutoff_hz)
    if args.json:
        print_json(
            {"rotor": rotor.name, "paths": result.paths, "values": result.values.tolist(), "rows": result.rows()}
        )
        return 0
    print(f"{rotor.name or args.rotor}: (p / f) d f / d p, the relative change of each frequency per relative change")
    for j, path in enumerate(result.paths):
        print(f"  p{j + 1} = {path} = {result.values[j]:.6g}")
    head = " ".join(f"{'p' + str(j + 1):>9}" for j in range(len(result.paths)))
    for s, rpm in enumerate(result.rpm):
        print(f"{rpm:g} rpm\n{'mode':>4} {'f (Hz)':>10} {head}")
        for k in range(result.shaft_view_hz.shape[1]):
            why = result.reasons[s][k]
            cells = " ".join(f"{x:9.3g}" for x in result.normalized[s, k]) if why is None else f"  ({why})"
            print(f"{k + 1:4d} {result.shaft_view_hz[s, k]:10.4f} {cells}")
    return 0
