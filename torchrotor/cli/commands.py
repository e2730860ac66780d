"""The rotor subcommands: each parses nothing, calls the library once and prints (a table or
strict JSON); files are written by the library (Campbell.write, plot_mode_shapes).
"""

from __future__ import annotations

import sys

from ..analyses.campbell import campbell
from ..analyses.compare import compare_rigid_flexible
from ..analyses.modal import solve
from ..analyses.paper import convergence_study, convergence_tables, is_paper_rotor
from ..arguments import print_json
from ..modes.base import DAMPING_ROUND_OFF
from ..reports.paper_tables import format_study, format_table
from .common import load_rotor, output_folder, progress_wanted, speed_list

WHIRL = {"forward": "F", "backward": "B", "none": "-"}


def run_modes(args) -> int:

    rotor = load_rotor(args)
    whirl = None if args.whirl == "both" else args.whirl
    # a chosen basis converges the modes listed: n of one whirl are about 2 n of both
    shown = args.n_modes if whirl is None else 2 * args.n_modes
    if rotor.basis.chosen and rotor.basis.max_frequency_hz is None and rotor.basis.modes < shown:
        rotor = rotor.with_basis(modes=shown)
    modes = solve(rotor, rpm=[args.rpm], cutoff_hz=args.cutoff_hz)
    rows = modes.table(0, 0, n_modes=args.n_modes, whirl=whirl)
    unresolved = [r["mode"] for r in rows if not r["resolved"]]
    unstable = [r["mode"] for r in rows if not r["stable"]]
    status = 1 if unresolved and not args.allow_unresolved else 0
    if args.json:
        print_json(
            {
                "rotor": rotor.name,
                "rpm": args.rpm,
                "basis": modes.basis_dict(),
                "frequencies": "damped natural frequencies, Hz",
                "stable": not unstable,
                "resolved": not unresolved,
                "modes": rows,
            }
        )
        _say_unresolved(unresolved, args)
        return status
    print(
        f"{rotor.name or args.rotor}: {args.rpm:g} rpm"
        + (f": UNSTABLE (modes {_numbers(unstable)})" if unstable else "")
    )
    finite = [r["error_estimate"] for r in rows if r["resolved"]]
    print(modes.basis_summary(max(finite) if finite else None))
    print("damped natural frequencies (Hz): shaft view eq. (18), rotating frame, disk view eq. (21)")
    print(
        f"{'mode':>4} {'shaft':>10} {'whirl':>5} {'rotating':>10} {'disk +':>10} {'disk -':>10}"
        f" {'zeta':>9} {'log dec':>9}  largest strain energy"
    )
    for r in rows:
        if not r["resolved"] and not args.allow_unresolved:
            print(f"{r['mode']:4d}  not resolved by the basis (error estimate inf): no answer")
            continue
        part, share = max(r["strain_energy"].items(), key=lambda kv: kv[1] if kv[1] == kv[1] else -1)
        largest = f"{part} {100 * share:.0f} %" if share == share else "- (no strain energy: a rigid-body mode)"
        marks = ("  UNSTABLE" if not r["stable"] else "") + ("  UNRESOLVED" if not r["resolved"] else "")
        print(
            f"{r['mode']:4d} {r['shaft_view_hz']:10.4f} {WHIRL[r['whirl']]:>5} {r['rotating_hz']:10.4f}"
            f" {r['disk_view_hz'][0]:10.4f} {r['disk_view_hz'][1]:10.4f} {_damping(r['damping_ratio'], r)}"
            f" {_damping(r['log_decrement'], r)}  {largest}{marks}"
        )
    _say_unresolved(unresolved, args)
    return status


def _numbers(modes: list[int]) -> str:
    return ", ".join(map(str, modes))


def _say_unresolved(unresolved: list[int], args) -> None:
    """Why modes without an answer were left out (stderr), and how to get them."""
    if unresolved and not args.allow_unresolved:
        print(
            f"torchrotor: modes {_numbers(unresolved)} are beyond what the basis resolves (an infinite error"
            " estimate): not answers. Refine the basis ([basis] in the rotor file, or --cutoff-hz full), check the"
            " rotor's units, or pass --allow-unresolved to print them (marked UNRESOLVED) and exit 0",
            file=sys.stderr,
        )


def _damping(value: float, row: dict) -> str:
    """A damping ratio or log decrement, 9 wide; 0 where the damping ratio is round-off (an
    undamped rotor's +-1e-15, which would read as stable and unstable modes)."""
    if abs(row["damping_ratio"]) < DAMPING_ROUND_OFF:
        return f"{0:9d}"
    return f"{value:9.2e}"


def run_tables(args) -> int:

    rotor = load_rotor(args)
    theirs = is_paper_rotor(rotor)
    if not theirs:
        print(
            f"torchrotor: note: {rotor.name or args.rotor} is not the paper's rotor (data/turbine_generator.toml):"
            " the paper's numbers are left out",
            file=sys.stderr,
        )
    tables = convergence_tables(rotor, args.paper_shear_scaling, progress=progress_wanted(args))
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


def run_campbell(args) -> int:

    rotor = load_rotor(args)
    out = output_folder(args)
    rpm = args.rpm
    if rpm is None:  # up to 1.25 x the top of the operating range, or the paper's 0-3000 rpm
        top = 1.25 * args.operating[1] if args.operating else 3000.0
        rpm = speed_list(f"0:{top:g}:31")
    c = campbell(rotor, rpm, cutoff_hz=args.cutoff_hz, progress=progress_wanted(args))
    rows = c.critical_speed_table(args.orders, args.window, args.operating)
    files = [] if out is None else c.write(out, args.orders, args.window, args.operating, args.format)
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
    seen = [label[0] for label, inside in zip(c.labels, c.in_window(args.window, args.orders)) if inside]
    mixed = f", {seen.count('M')} mixed" if "M" in seen else ""
    print(
        f"{rotor.name or args.rotor}: {len(c.rpm)} speeds {c.rpm[0]:g}-{c.rpm[-1]:g} rpm"
        f"{' (anisotropic supports: the stationary real form)' if c.form == 'stationary' else ''}; "
        f"{seen.count('F')} forward{mixed} and {seen.count('B')} backward branches"
        f" within +-{c.window(args.window, args.orders):.4g} Hz"
    )
    print(f"critical speeds (crossings with {', '.join(f'{o:g}X' for o in args.orders)}):")
    for r in rows:
        line = (
            f"  {r['rpm']:9.1f} rpm  {r['order']:g}X  {r['branch']:>4} {r['whirl']:>8}  {r['mode_type']:<19}"
            f" zeta {r['damping_ratio']:.4f}  AF {r['amplification_factor']:.1f}"
        )
        if args.operating:
            line += (
                f"  margin {r['margin_percent']:.1f} % (API 684 needs {r['required_percent']:.1f} %)"
                f" {'ok' if r['ok'] else 'FAIL'}"
            )
        print(line)
    print(f"UNSTABLE from {onset:g} rpm" if onset is not None else "no unstable mode over the sweep")
    print("wrote", ", ".join(str(f) for f in files))
    return 0


def run_shapes(args) -> int:

    rotor = load_rotor(args)
    out = output_folder(args)
    models = [("flexible shaft, rigid disks", solve(rotor.rigid_disks(), rpm=[args.rpm], cutoff_hz=args.cutoff_hz))]
    if rotor.disks and rotor.basis.n_disk_modes > 0:
        models.append(("flexible shaft, elastic disks", solve(rotor, rpm=[args.rpm], cutoff_hz=args.cutoff_hz)))
    if out is None:  # --json alone writes no files: the modes drawn, as numbers
        print_json(
            {
                "file": None,
                "models": [
                    {"model": name, "forward_hz": m.lowest(args.n_modes, "forward").shaft_view_hz[0, 0].tolist()}
                    for name, m in models
                ],
            },
            indent=None,
        )
        return 0
    path = out / f"shapes.{args.format}"
    from ..plots.figures import plot_mode_shapes  # matplotlib only when drawing

    plot_mode_shapes(models, n_modes=args.n_modes, path=path)
    if args.json:
        print_json({"file": str(path)}, indent=None)
    else:
        print("wrote", path)
    return 0


def run_converge(args) -> int:
    from ..reports.paper_tables import study_title  # here: the module's imports are other commands' too

    rotor = load_rotor(args)
    study = convergence_study(
        rotor, args.rpm, args.n_modes, args.bending, args.shear, args.disk, progress=progress_wanted(args)
    )
    if args.json:
        print_json(
            {
                t: [
                    {
                        "dof": r.dof,
                        "bending": r.sizes[0],
                        "shear": r.sizes[1],
                        "disk": r.sizes[2],
                        "basis": r.basis,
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
            print(format_study(study_title(title, rows), rows, args.digits))
            print()
    return 0


def run_compare(args) -> int:

    rotor = load_rotor(args)
    rows = compare_rigid_flexible(rotor, rpm=args.rpm, n_modes=args.n_modes, cutoff_hz=args.cutoff_hz)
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
