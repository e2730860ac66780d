"""`torchrotor whatif`: the shipped surrogate (or another) answers for one design over a speed
range in a few seconds from a fresh process (most of it importing torch), with the 95 % band
and the in-domain flag; --verify re-solves exactly where the band is wider than asked.
`register(subparsers)` adds it to the torchrotor parser."""

from __future__ import annotations

import argparse

from .common import positive, print_json, speed_list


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

    try:
        from surrogate import DomainError, Surrogate
    except ImportError as err:  # pyarrow (the design space's datasets side) comes with the extra
        raise ValueError(f"whatif needs the [surrogate] extra: pip install 'torchrotor[surrogate]' ({err})") from None

    s = Surrogate.load(args.model)
    design = dict(args.set or [])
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
    if args.plot:
        s.campbell(design, rpm=rpm, path=args.plot)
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
                "files": [args.plot] if args.plot else [],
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
    if args.plot:
        print("wrote", args.plot)
    return 0


def register(subparsers) -> None:
    w = subparsers.add_parser(
        "whatif",
        help="the surrogate's frequencies for one design over a speed range (fast; with a 95 % band)",
        description="Frequencies of one design of the surrogate's design space (the shipped model:"
        " data/design_spaces/turbine_generator.toml), forward and backward branches, each with its 95 % band.",
    )
    w.add_argument(
        "--set",
        action="append",
        type=assignment,
        metavar="NAME=VALUE",
        help="a design number (repeatable); unset numbers take the base rotor's value",
    )
    w.add_argument(
        "--rpm",
        type=speed_list,
        default=speed_list("0:3600:13"),
        help="speeds: START:STOP:COUNT or a comma list, rev/min (default 0:3600:13)",
    )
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
    w.add_argument("--plot", default=None, metavar="FILE", help="write the Campbell diagram (PNG) here")
    w.add_argument("--json", action="store_true", help="machine-readable output (strict JSON)")
    w.set_defaults(run=_whatif)
