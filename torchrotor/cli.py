"""The `torchrotor` command line."""
from __future__ import annotations

import argparse
import json
import sys

from .rotor import Rotor, RotorValidationError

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
    modes = solve(rotor, rpm=[args.rpm])
    rows = modes.table(0, 0, n=args.n, whirl=whirl)
    if args.json:
        json.dump({"rotor": rotor.name, "rpm": args.rpm, "basis": rotor.basis.__dict__,
                   "frequencies": "damped natural frequencies, Hz", "modes": rows}, sys.stdout, indent=1)
        print()
        return 0
    b = rotor.basis
    print(f"{rotor.name or args.rotor}: {args.rpm:g} rpm, NS1 = {b.bending}, NS2 = {b.shear}, ND = {b.disk}"
          f" ({'rigid' if b.disk == 0 else 'elastic'} disks), {2 * modes.system.layout.n} real DOF")
    print("damped natural frequencies (Hz): shaft view eq. (18), rotating frame, disk view eq. (21)")
    print(f"{'mode':>4} {'shaft':>10} {'whirl':>5} {'rotating':>10} {'disk +':>10} {'disk -':>10}"
          f" {'zeta':>9} {'log dec':>9}  largest strain energy")
    for r in rows:
        part, share = max(r["strain_energy"].items(), key=lambda kv: kv[1] if kv[1] == kv[1] else -1)
        print(f"{r['mode']:4d} {r['shaft_view_hz']:10.4f} {WHIRL[r['whirl']]:>5} {r['rotating_hz']:10.4f}"
              f" {r['disk_view_hz'][0]:10.4f} {r['disk_view_hz'][1]:10.4f} {r['damping_ratio']:9.2e}"
              f" {r['log_decrement']:9.2e}  {part} {100 * share:.0f} %")
    return 0


def _tables(args) -> int:
    from .paper import TABLES, convergence_table, format_table

    rotor = _load(args)
    for t in TABLES:
        rows = convergence_table(rotor, t, args.paper_shear_scaling)
        print(f"Table {t} (DOF NS1 NS2 ND), ours above the paper's, Hz, at rest"
              f"{' [paper shear scaling kGA*S^2]' if args.paper_shear_scaling else ''}")
        print(format_table(rows))
        print()
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="torchrotor", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    m = sub.add_parser("modes", help="lowest natural frequencies of a rotor at one speed (as the paper's Table 3)")
    m.add_argument("rotor", help="rotor file (TOML)")
    m.add_argument("--rpm", type=float, default=0.0, help="spin speed, rev/min (default 0)")
    m.add_argument("--rigid-disks", action="store_true", help="ND = 0: the flexible-shaft/rigid-disk model")
    m.add_argument("--paper-shear-scaling", action="store_true", help="kGA * S^2, as the paper's Table 2 behaves")
    m.add_argument("-n", type=int, default=15, help="how many modes (default 15)")
    m.add_argument("--whirl", choices=["forward", "backward", "both"], default="forward",
                   help="which modes to list (default forward; 'both' lists by |frequency|)")
    m.add_argument("--json", action="store_true", help="machine-readable output")
    m.set_defaults(run=_modes)
    t = sub.add_parser("tables", help="the paper's Tables 1-3 (convergence study) beside ours")
    t.add_argument("rotor", help="rotor file (TOML)")
    t.add_argument("--paper-shear-scaling", action="store_true", help="kGA * S^2, as the paper's Table 2 behaves")
    t.set_defaults(run=_tables)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except RotorValidationError as e:
        print(f"torchrotor: invalid input: {e}", file=sys.stderr)
        return 2
    except (FileNotFoundError, IsADirectoryError) as e:
        print(f"torchrotor: {e}", file=sys.stderr)
        return 2
    except ValueError as e:
        print(f"torchrotor: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
