"""`torchrotor static`: the static deflection under gravity (and point loads) and each bearing's
reaction: the sag at each disk and the largest, the reactions and their sum against the weight;
deflection.csv, reactions.csv and the figure in --out (default out/static)."""

from __future__ import annotations

import argparse

import numpy as np

from ..analyses.static import static
from ..arguments import print_json
from ..units import STANDARD_GRAVITY
from .common import SPEEDS_HELP, load_rotor, output_folder, speed_list

FORCE_HELP = "x=M,fx=N,fy=N: a point load on the shaft (fx, fy default 0); repeat for several"


def gravity(text: str) -> tuple[float, float]:
    """--gravity 'AX,AY' in m/s^2 (default 0,-9.80665: standard gravity along -y)."""
    try:
        ax, ay = (float(v) for v in text.split(","))
        if not np.isfinite([ax, ay]).all():
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(f"--gravity {text!r}: expected AX,AY in m/s^2, finite") from None
    return ax, ay


def force(text: str) -> tuple[float, float, float]:
    """--force 'x=3.2,fy=-1e4' (m from the left end, N)."""
    try:
        fields = dict(part.split("=", 1) for part in text.split(","))
        if set(fields) - {"x", "fx", "fy"} or "x" not in fields:
            raise ValueError
        values = (float(fields["x"]), float(fields.get("fx", 0.0)), float(fields.get("fy", 0.0)))
        if not np.isfinite(values).all():
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(f"--force {text!r}: expected {FORCE_HELP}") from None
    return values


def register(sub, rotor_command) -> None:
    p = rotor_command(
        sub,
        "static",
        "static deflection under gravity and each bearing's reaction (N), each journal bearing's equilibrium"
        " and coefficients, with a figure and CSV",
        run_static,
        one_speed=False,
        files=True,
    )
    p.add_argument(
        "--rpm",
        type=speed_list,
        default=None,
        help=f"{SPEEDS_HELP} (default 0; for a rotor on journal bearings, their table's speeds)",
    )
    p.add_argument(
        "--gravity",
        type=gravity,
        default=None,
        help=f"AX,AY: the acceleration of gravity, m/s^2 (default: the rotor file's, else 0,-{STANDARD_GRAVITY:g})",
    )
    p.add_argument("--force", type=force, action="append", default=[], help=FORCE_HELP)


def run_static(args) -> int:
    rotor = load_rotor(args)
    out = output_folder(args)
    speeds = args.rpm or (_journal_speeds(rotor) or [0.0])
    reports = []
    for rpm in speeds:
        result = static(rotor, gravity=args.gravity, forces=args.force, rpm=rpm)
        folder = None if out is None else out if len(speeds) == 1 else out / f"{rpm:g}rpm"
        reports.append((result, _files(result, folder, args.format)))
    if args.json:
        dicts = [_as_dict(rotor, result, files) for result, files in reports]
        print_json(dicts[0] if len(dicts) == 1 else {"rotor": rotor.name, "speeds": dicts})
        return 0
    for result, files in reports:
        _print(rotor.name or args.rotor, result, files)
    return 0


def _journal_speeds(rotor) -> list[float]:
    """Every speed of the rotor's journal bearings' tables, rpm (none: no journal bearings)."""
    return sorted({float(v) for b in rotor.bearings if b.journal is not None for v in b.rpm})


def _files(result, folder, fmt: str) -> list:
    if folder is None:
        return []
    folder.mkdir(parents=True, exist_ok=True)
    figure = folder / f"static.{fmt}"
    result.plot(figure)
    return [*result.write_csv(folder), figure]


def _disks(result) -> list[dict]:
    return [
        dict(disk=i, x_m=float(x), deflection_x_m=float(d[0]), deflection_y_m=float(d[1]))
        for i, (x, d) in enumerate(zip(result.disk_x_m, result.disk_deflection_m))
    ]


def _as_dict(rotor, result, files) -> dict:
    x_max, d_max = result.max_deflection()
    return {
        "rotor": rotor.name,
        "rpm": result.rpm,
        "gravity_m_s2": result.gravity_m_s2.tolist(),
        "forces": [list(f) for f in result.forces],
        "mass_kg": result.mass_kg,
        "weight_n": result.weight_n,
        "total_load_n": result.total_load_n.tolist(),
        "reactions_sum_n": result.reactions_n.sum(0).tolist(),
        "max_deflection": {"x_m": x_max, "deflection_m": d_max},
        "files": [str(f) for f in files],
        "disks": _disks(result),
        "reactions": result.reaction_rows(),
        "journals": result.journal_rows(),
        "deflection": result.rows(),
    }


def _print(name: str, result, files) -> None:
    x_max, d_max = result.max_deflection()
    total, summed = result.total_load_n, result.reactions_n.sum(0)
    g = result.gravity_m_s2
    print(f"{name}: static deflection at {result.rpm:g} rpm, gravity ({g[0]:g}, {g[1]:g}) m/s^2")
    for f in result.forces:
        print(f"  point load at x = {f[0]:g} m: ({f[1]:g}, {f[2]:g}) N")
    print(f"{'sag at':10} {'x (m)':>8} {'deflection x (um)':>18} {'deflection y (um)':>18}")
    for d in _disks(result):
        dx, dy = 1e6 * d["deflection_x_m"], 1e6 * d["deflection_y_m"]
        print(f"{'disk ' + str(d['disk']):10} {d['x_m']:8.3f} {dx:18.2f} {dy:18.2f}")
    print(f"largest deflection: {1e6 * d_max:.2f} um at x = {x_max:.3f} m")
    print(f"{'bearing':10} {'x (m)':>8} {'R_x (N)':>14} {'R_y (N)':>14}")
    for r in result.reaction_rows():
        print(f"{r['bearing']:<10} {r['x_m']:8.3f} {r['reaction_x_n']:14,.1f} {r['reaction_y_n']:14,.1f}")
    print(f"{'sum':10} {'':8} {summed[0]:14,.1f} {summed[1]:14,.1f}")
    balance = float(np.linalg.norm(summed + total)) / max(float(np.linalg.norm(total)), 1e-300)
    print(
        f"weight: {result.weight_n:,.1f} N ({result.mass_kg:,.1f} kg); total load ({total[0]:,.1f}, {total[1]:,.1f}) N,"
        f" the reactions' sum + load = {balance:.1e} of it"
    )
    if result.journals:
        print("journal bearings (k in MN/m, c in kN s/m; x horizontal, y up):")
        names = ("k_xx", "k_xy", "k_yx", "k_yy", "c_xx", "c_xy", "c_yx", "c_yy")
        head = f"{'bearing':8} {'eps':>6} {'phi deg':>8} {'h_min um':>9} {'S':>7}"
        print(head + "".join(f" {n:>8}" for n in names))
        for j in result.journal_rows():
            cells = "".join(f" {j[n] / (1e6 if n[0] == 'k' else 1e3):8.1f}" for n in names)
            print(
                f"{j['bearing']:<8} {j['eccentricity_ratio']:6.3f} {j['attitude_angle_deg']:8.2f}"
                f" {1e6 * j['min_film_thickness_m']:9.1f} {j['sommerfeld_number']:7.3f}" + cells
            )
    if files:
        print("wrote", ", ".join(str(f) for f in files))
