"""The `torchrotor` command line."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .cli_common import (
    ArgumentParser,
    cutoff,
    int_list,
    orders,
    positive,
    positive_int,
    print_json,
    speed,
    speed_list,
    speed_range,
)
from .model import Rotor
from .modes import DAMPING_ROUND_OFF
from .validation import RotorValidationError

WHIRL = {"forward": "F", "backward": "B", "none": "-"}


def _load(args) -> Rotor:
    rotor = Rotor.from_toml(args.rotor)
    if getattr(args, "rigid_disks", False):
        rotor = rotor.rigid_disks()
    if getattr(args, "paper_shear_scaling", False):
        rotor = rotor.replace(paper_shear_scaling=True)
    return rotor


def _modes(args) -> int:
    from .solve import solve

    rotor = _load(args)
    whirl = None if args.whirl == "both" else args.whirl
    # a chosen basis converges the modes listed: n of one whirl are about 2 n of both
    shown = args.n if whirl is None else 2 * args.n
    if rotor.basis.chosen and rotor.basis.max_frequency_hz is None and rotor.basis.modes < shown:
        rotor = rotor.with_basis(modes=shown)
    modes = solve(rotor, rpm=[args.rpm], cutoff_hz=args.cutoff_hz)
    rows = modes.table(0, 0, n=args.n, whirl=whirl)
    if args.json:
        print_json(
            {
                "rotor": rotor.name,
                "rpm": args.rpm,
                "basis": modes.basis_dict(),
                "frequencies": "damped natural frequencies, Hz",
                "modes": rows,
            }
        )
        return 0
    print(f"{rotor.name or args.rotor}: {args.rpm:g} rpm")
    print(modes.basis_summary(max(r["error_estimate"] for r in rows) if rows else None))
    print("damped natural frequencies (Hz): shaft view eq. (18), rotating frame, disk view eq. (21)")
    print(
        f"{'mode':>4} {'shaft':>10} {'whirl':>5} {'rotating':>10} {'disk +':>10} {'disk -':>10}"
        f" {'zeta':>9} {'log dec':>9}  largest strain energy"
    )
    for r in rows:
        part, share = max(r["strain_energy"].items(), key=lambda kv: kv[1] if kv[1] == kv[1] else -1)
        largest = f"{part} {100 * share:.0f} %" if share == share else "- (no strain energy: a rigid-body mode)"
        print(
            f"{r['mode']:4d} {r['shaft_view_hz']:10.4f} {WHIRL[r['whirl']]:>5} {r['rotating_hz']:10.4f}"
            f" {r['disk_view_hz'][0]:10.4f} {r['disk_view_hz'][1]:10.4f} {_damping(r['damping_ratio'], r)}"
            f" {_damping(r['log_decrement'], r)}  {largest}"
        )
    return 0


def _damping(value: float, row: dict) -> str:
    """A damping ratio or log decrement, 9 wide; 0 where the damping ratio is round-off (an
    undamped rotor's +-1e-15, which would read as stable and unstable modes)."""
    if abs(row["damping_ratio"]) < DAMPING_ROUND_OFF:
        return f"{0:9d}"
    return f"{value:9.2e}"


def _tables(args) -> int:
    from .paper import convergence_tables, format_table, is_paper_rotor

    rotor = _load(args)
    theirs = is_paper_rotor(rotor)
    if not theirs:
        print(
            f"torchrotor: note: {rotor.name or args.rotor} is not the paper's rotor (data/turbine_generator.toml):"
            " the paper's numbers are left out",
            file=sys.stderr,
        )
    tables = convergence_tables(rotor, args.paper_shear_scaling, progress=_progress(args))
    if args.json:
        out = {
            f"table_{t}": [
                {
                    "bending": r.sizes[0],
                    "shear": r.sizes[1],
                    "disk": r.sizes[2],
                    "dof": r.dof,
                    "ours_hz": r.ours_hz.tolist(),
                    "paper_hz": r.paper_hz.tolist() if theirs else None,
                }
                for r in rows
            ]
            for t, rows in tables.items()
        }
        print_json({"rotor": rotor.name, "paper_rotor": theirs, "paper_shear_scaling": args.paper_shear_scaling, **out})
        return 0
    what = "ours above the paper's" if theirs else "ours"
    for t, rows in tables.items():
        print(
            f"Table {t} (DOF NS1 NS2 ND), {what}, Hz, at rest"
            f"{' [paper shear scaling kGA*S^2]' if args.paper_shear_scaling else ''}"
        )
        print(format_table(rows))
        print()
    return 0


def _outdir(args) -> Path | None:
    """The output folder, made before any work so that a bad --out costs nothing; None with --json
    and no --out (nothing is written)."""
    if args.json and args.out is None:
        return None
    out = Path(args.out if args.out is not None else f"{args.command}_out")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"--out {str(out)!r}: cannot make this folder ({e.strerror or e})") from None
    return out


def _campbell(args) -> int:
    from .campbell import campbell

    rotor = _load(args)
    out = _outdir(args)
    rpm = args.rpm
    if rpm is None:  # up to 1.25 x the top of the operating range, or the paper's 0-3000 rpm
        top = 1.25 * args.operating[1] if args.operating else 3000.0
        rpm = speed_list(f"0:{top:g}:31")
    c = campbell(rotor, rpm, cutoff_hz=args.cutoff_hz, progress=_progress(args))
    crit = c.critical_speeds(args.orders, window_hz=args.window)
    margins = c.separation_margins(args.operating, args.orders, args.window) if args.operating else None
    rows = [
        dict(
            rpm=m.rpm,
            order=m.order,
            branch=m.branch,
            whirl=m.whirl,
            mode_type=m.mode_type,
            frequency_hz=m.frequency_hz,
            damping_ratio=m.damping_ratio,
            amplification_factor=m.amplification_factor,
        )
        for m in crit
    ]
    if margins:
        for r, m in zip(rows, margins):
            r.update(
                margin_percent=m.margin_percent,
                required_percent=m.required_percent,
                inside_operating_range=m.inside_range,
                ok=m.ok,
            )
    files = []
    if out is not None:
        import csv

        files = [
            out / "campbell.csv",
            out / f"campbell_shaft.{args.format}",
            out / f"campbell_disk.{args.format}",
            out / "critical_speeds.csv",
        ]
        c.to_csv(files[0])
        c.plot("shaft", args.orders, args.window, files[1])
        c.plot("disk", args.orders, args.window, files[2])
        with open(files[3], "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["rpm"])
            w.writeheader()
            w.writerows(rows)
    onset = c.instability_onset_rpm()
    if args.json:
        print_json(
            {
                "rotor": rotor.name,
                "files": [str(f) for f in files],
                "rpm": [float(v) for v in c.rpm],
                "critical_speeds": rows,
                "instability_onset_rpm": onset,
            }
        )
        return 0
    n_f = sum(1 for k in range(len(c.labels)) if c.in_window(args.window)[k] and c.whirl[0, k] > 0)
    n_b = sum(1 for k in range(len(c.labels)) if c.in_window(args.window)[k] and c.whirl[0, k] < 0)
    print(
        f"{rotor.name or args.rotor}: {len(c.rpm)} speeds {c.rpm[0]:g}-{c.rpm[-1]:g} rpm; "
        f"{n_f} forward and {n_b} backward branches within +-{args.window:g} Hz"
    )
    print(f"critical speeds (crossings with {', '.join(f'{o:g}X' for o in args.orders)}):")
    for r in rows:
        line = (
            f"  {r['rpm']:9.1f} rpm  {r['order']:g}X  {r['branch']:>4} {r['whirl']:>8}  {r['mode_type']:<19}"
            f" zeta {r['damping_ratio']:.4f}  AF {r['amplification_factor']:.1f}"
        )
        if margins:
            line += (
                f"  margin {r['margin_percent']:.1f} % (API 684 needs {r['required_percent']:.1f} %)"
                f" {'ok' if r['ok'] else 'FAIL'}"
            )
        print(line)
    print(f"UNSTABLE from {onset:g} rpm" if onset is not None else "no unstable mode over the sweep")
    print("wrote", ", ".join(str(f) for f in files))
    return 0


def _shapes(args) -> int:
    from .plot import plot_mode_shapes
    from .solve import solve

    rotor = _load(args)
    out = _outdir(args)
    models = [("flexible shaft, rigid disks", solve(rotor.rigid_disks(), rpm=[args.rpm], cutoff_hz=args.cutoff_hz))]
    if rotor.disks and rotor.basis.n_disk_modes > 0:
        models.append(("flexible shaft, elastic disks", solve(rotor, rpm=[args.rpm], cutoff_hz=args.cutoff_hz)))
    if out is None:  # --json alone writes no files: the modes drawn, as numbers
        print_json(
            {
                "file": None,
                "models": [
                    {"model": name, "forward_hz": m.lowest(args.n, "forward").shaft_view_hz[0, 0].tolist()}
                    for name, m in models
                ],
            },
            indent=None,
        )
        return 0
    path = out / f"shapes.{args.format}"
    plot_mode_shapes(models, n=args.n, path=path)
    if args.json:
        print_json({"file": str(path)}, indent=None)
    else:
        print("wrote", path)
    return 0


def _converge(args) -> int:
    from .paper import convergence_study, format_study

    rotor = _load(args)
    b = rotor.basis
    study = convergence_study(rotor, args.rpm, args.n, args.bending, args.shear, args.disk, progress=_progress(args))
    if args.json:
        print_json(
            {
                t: [
                    {
                        "dof": r.dof,
                        "bending": r.sizes[0],
                        "shear": r.sizes[1],
                        "disk": r.sizes[2],
                        "frequencies_hz": r.frequencies_hz,
                    }
                    for r in rows
                ]
                for t, rows in study.items()
            }
        )
        return 0
    for title, rows in study.items():
        if rows:
            print(
                format_study(
                    f"Convergence in {title} (others as in the file: {b.bending}/{b.shear}/{b.n_disk_modes})",
                    rows,
                    args.digits,
                )
            )
            print()
    return 0


def _compare(args) -> int:
    from .compare import compare_rigid_flexible

    rotor = _load(args)
    rows = compare_rigid_flexible(rotor, rpm=args.rpm, n=args.n, cutoff_hz=args.cutoff_hz)
    if args.json:
        print_json({"rotor": rotor.name, "rpm": args.rpm, "modes": rows})
        return 0
    print(f"{rotor.name or args.rotor} at {args.rpm:g} rpm: flexible-shaft/elastic-disk modes vs the rigid-disk model")
    print(f"{'mode':>4} {'elastic Hz':>11} {'type':<19} {'rigid Hz':>9} {'MAC':>5}  note")
    for r in rows:
        rigid = f"{r['rigid_hz']:9.3f}" if r["rigid_hz"] is not None else f"{'-':>9}"
        mac = f"{r['mac']:5.2f}" if r["mac"] is not None else f"{'-':>5}"
        print(f"{r['mode']:4d} {r['elastic_hz']:11.3f} {r['mode_type']:<19} {rigid} {mac}  {r['note']}")
    return 0


def _progress(args) -> bool:
    return not args.no_progress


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
        p.add_argument("-n", "--modes", dest="n", type=positive_int, default=n, help=f"how many {n_what} (default {n})")
    p.add_argument("--paper-shear-scaling", action="store_true", help="kGA * S^2, as the paper's Table 2 behaves")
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
            help=f"output folder (default {name}_out; with --json and no --out nothing is written)",
        )
        p.add_argument("--format", choices=["png", "pdf", "svg"], default="png", help="figure format (default png)")
    p.add_argument("--json", action="store_true", help="machine-readable output (strict JSON on stdout)")
    p.set_defaults(run=run)
    return p


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    p = ArgumentParser(prog="torchrotor", description=__doc__)
    p.add_argument("--version", action="version", version=f"torchrotor {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    m = _rotor_command(
        sub,
        "modes",
        "lowest natural frequencies of a rotor at one speed (as the paper's Table 3)",
        _modes,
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
    _rotor_command(
        sub, "tables", "the paper's Tables 1-3 (convergence study) beside ours", _tables, one_speed=False, progress=True
    )

    c = _rotor_command(
        sub,
        "campbell",
        "Campbell diagram (shaft and disk views), critical speeds, margins",
        _campbell,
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
        help="START:STOP:COUNT or a list (default 31 speeds up to 1.25 x the top of --operating, else 0:3000:31)",
    )
    c.add_argument("--orders", type=orders, default=[1.0], help="excitation orders, e.g. 1,2 (default 1)")
    c.add_argument("--window", type=positive, default=300.0, help="frequency window, Hz (default 300)")
    c.add_argument("--operating", type=speed_range, default=None, help="operating range MIN:MAX rpm: API 684 margins")

    _rotor_command(
        sub,
        "shapes",
        "mode shapes, rigid-disk and elastic-disk models side by side (Fig. 8)",
        _shapes,
        n=10,
        n_what="forward modes",
        reduces=True,
        files=True,
    )

    v = _rotor_command(
        sub,
        "converge",
        "convergence study in NS1, NS2, ND (as the paper's Tables 1-3)",
        _converge,
        n=15,
        n_what="forward modes",
        progress=True,
    )
    v.add_argument("--bending", type=int_list, default=[10, 15, 20, 22, 24, 26], help="NS1 values (default 10,...,26)")
    v.add_argument("--shear", type=int_list, default=[0, 5, 10, 15], help="NS2 values (default 0,5,10,15)")
    v.add_argument("--disk", type=int_list, default=[0, 1, 2, 5], help="ND values (default 0,1,2,5)")
    v.add_argument("--digits", type=int, default=3, help="decimals compared for the '*' marks")

    _rotor_command(
        sub, "compare", "rigid-disk vs elastic-disk model side by side (Fig. 6a vs 6b)", _compare, n=15, reduces=True
    )

    from . import dataset_cli

    dataset_cli.register(sub)
    return p


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning as the CLI's other messages are: one line, no source location."""
    print(f"torchrotor: warning: {message}", file=sys.stderr)


def main(argv=None) -> int:
    import warnings

    args = build_parser().parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _one_line_warning
            return args.run(args)
    except BrokenPipeError:  # `torchrotor ... | head`: the reader left, not an error
        import os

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


if __name__ == "__main__":
    sys.exit(main())
