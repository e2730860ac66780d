"""`torchrotor whatif`: the shipped surrogate (or another) answers for one design over a speed
range in a few seconds from a fresh process (most of it importing torch), with the 95 % band
and the in-domain flag; --verify re-solves exactly where the band is wider than asked.
`register(subparsers)` adds it to the torchrotor parser."""

from __future__ import annotations

import argparse
import csv
import importlib.util
from pathlib import Path

from ..arguments import print_json
from .common import SPEEDS_HELP, default_folder, needs_extra, once, output_folder, positive, speed_list

#: the shipped surrogate's file inside the `surrogate` package (surrogate.files.SHIPPED), found
#: without importing the package (that needs the [surrogate] extra): what --help lists
SHIPPED = ("shipped", "turbine_generator.pt")


def design_numbers() -> str:
    """The shipped surrogate's design numbers, each with its range and the rotor paths it sets,
    read from the surrogate's file with torch alone (a bare install's --help lists them too)."""
    import torch

    spec = importlib.util.find_spec("surrogate")
    if spec is None or not spec.submodule_search_locations:
        return "design numbers: the shipped surrogate is not installed"
    path = Path(next(iter(spec.submodule_search_locations)), *SHIPPED)
    space = torch.load(path, map_location="cpu", weights_only=True)["meta"]["design_space"]
    rows = [(q["name"], f"{q['low']:g} to {q['high']:g}", ", ".join(q["paths"])) for q in space["parameters"]]
    rows.append(("--rpm", f"{space['speed']['rpm_low']:g} to {space['speed']['rpm_high']:g}", "spin speed, rev/min"))
    wide = [max(len(r[i]) for r in rows) for i in range(2)]
    lines = [f"  {a:<{wide[0]}}  {b:<{wide[1]}}  {c}" for a, b, c in rows]
    return "\n".join([f"design numbers of the shipped surrogate ({space['name']}; --set NAME=VALUE):", *lines])


class _Help(argparse.Action):
    """-h/--help listing the shipped surrogate's design numbers, read only when help is asked for."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        parser.epilog = design_numbers()
        parser.print_help()
        parser.exit()


def assignment(text: str) -> tuple[str, float]:
    """--set NAME=VALUE (a design number of the surrogate's space)."""
    name, eq, value = text.partition("=")
    try:
        if not eq or not name:
            raise ValueError
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--set {text!r}: expected NAME=VALUE, e.g. disk_thickness=0.22") from None


def _whatif(args) -> int:
    import numpy as np
    import torch

    with needs_extra("surrogate", "whatif"):
        from surrogate import DomainError, Surrogate

    design = once(args.set, "--set", "set each design number once", show=lambda v: f"{v:g}")
    out = output_folder(args)
    s = Surrogate.load(args.model)
    known = s.features[:-1]
    unknown = sorted(set(design) - set(known))
    if unknown:
        raise ValueError(f"--set {unknown[0]}: not a design number of this surrogate; known: {', '.join(known)}")
    rpm = np.asarray(args.rpm, dtype=np.float64)
    try:
        p = s.predict(
            design,
            rpm=torch.as_tensor(rpm),
            outside="flag" if args.outside else "raise",
            verify=args.verify is not None,
            tolerance=args.verify or 1e-3,
        )
    except DomainError as err:  # the CLI's words for outside='flag'
        raise ValueError(f"{str(err).split(';')[0]}; --outside answers anyway (flagged !)") from None
    f, band = p.frequencies_hz.numpy(), p.band.numpy()
    values = {**s.defaults, **design}
    files = []
    if out is not None:
        from surrogate.plots import plot_campbell

        files = [out / "campbell.png", out / "whatif.csv"]
        plot_campbell(s, rpm, p, files[0])
        _write_csv(files[1], rpm, s.branches, f, band, p)
    if args.json:
        print_json(
            {
                "design": values,
                "branches": list(s.branches),
                "rpm": rpm.tolist(),
                "frequencies_hz": f.tolist(),
                "band_relative_95": band.tolist(),
                "in_domain": p.in_domain.tolist(),
                "verified": p.verified.tolist(),
                "model": s.meta.get("provenance", {}).get("command", str(args.model or "shipped")),
                "files": [str(f) for f in files],
            }
        )
        return 0
    print(f"{s.space.name}: surrogate, " + ", ".join(f"{k} = {v:g}" for k, v in values.items()))
    print(
        "shaft-view frequencies (Hz), forward F > 0, backward B < 0, +- the 95 % band;"
        " * exact re-solve, ! outside the training domain"
    )
    print(f"{'rpm':>7}  " + "  ".join(f"{b:>15}" for b in s.branches))
    for j, r in enumerate(rpm):
        mark = ("*" if p.verified[j] else " ") + ("!" if not p.in_domain[j] else " ")
        cells = "  ".join(f"{f[j, k]:9.3f} +-{abs(f[j, k]) * band[j, k]:4.2f}" for k in range(f.shape[1]))
        print(f"{r:7.0f}{mark}" + cells)
    if files:
        print("wrote", ", ".join(str(f) for f in files))
    return 0


def _write_csv(path: Path, rpm, branches, f, band, p) -> None:
    """One row per speed: each branch's frequency (Hz) and 95 % band (relative), in domain, verified."""
    with open(path, "w", newline="", encoding="utf-8") as file:
        w = csv.writer(file)
        w.writerow(["rpm", *(f"{b}_hz" for b in branches), *(f"{b}_band" for b in branches), "in_domain", "verified"])
        for j, r in enumerate(rpm):
            flags = [bool(p.in_domain[j]), bool(p.verified[j])]
            w.writerow([f"{r:g}", *(f"{x:.6g}" for x in f[j]), *(f"{x:.3g}" for x in band[j]), *flags])


def register(subparsers) -> None:
    w = subparsers.add_parser(
        "whatif",
        help="the surrogate's frequencies for one design over a speed range (fast; with a 95 %% band)",
        description="Frequencies of one design of the surrogate's design space (the shipped model:\n"
        "data/design_spaces/turbine_generator.toml), forward and backward branches, each with its 95 % band.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        add_help=False,
    )
    w.add_argument(
        "-h", "--help", action=_Help, help="show this help, with the design numbers and their ranges, and exit"
    )
    w.add_argument(
        "--set",
        action="append",
        type=assignment,
        metavar="NAME=VALUE",
        help="a design number (repeatable); unset numbers take the base rotor's value",
    )
    w.add_argument("--rpm", type=speed_list, default=speed_list("0:3600:13"), help=f"{SPEEDS_HELP} (default 0:3600:13)")
    w.add_argument("--model", default=None, help="a surrogate file (default: the shipped model)")
    w.add_argument(
        "--outside", action="store_true", help="answer outside the training domain (flagged !) instead of refusing"
    )
    w.add_argument(
        "--verify",
        nargs="?",
        type=positive,
        const=1e-3,
        default=None,
        metavar="TOL",
        help="re-solve exactly where the band exceeds TOL (relative, default 1e-3)",
    )
    w.add_argument(
        "--out",
        default=None,
        help=f"output folder for campbell.png and whatif.csv (default {default_folder('whatif')}; with --json and"
        " no --out nothing is written)",
    )
    w.add_argument("--json", action="store_true", help="machine-readable output (strict JSON)")
    w.set_defaults(run=_whatif)
