"""`torchrotor static`: the static deflection under gravity (and point loads) and each bearing's
reaction: the sag at each disk and the largest, the reactions and their sum against the weight;
deflection.csv, reactions.csv and the figure in --out (default out/static)."""

from __future__ import annotations

import argparse

import numpy as np

from ..analyses.static import STANDARD_GRAVITY, static
from ..arguments import print_json
from .common import load_rotor, output_folder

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
        "static deflection under gravity and each bearing's reaction (N), with a figure and CSV",
        run_static,
        files=True,
    )
    p.add_argument(
        "--gravity",
        type=gravity,
        default=(0.0, -STANDARD_GRAVITY),
        help=f"AX,AY: the acceleration of gravity, m/s^2 (default 0,-{STANDARD_GRAVITY:g}: along -y)",
    )
    p.add_argument("--force", type=force, action="append", default=[], help=FORCE_HELP)


def run_static(args) -> int:
    rotor = load_rotor(args)
    out = output_folder(args)
    result = static(rotor, gravity=args.gravity, forces=args.force, rpm=args.rpm)
    files = []
    if out is not None:
        figure = out / f"static.{args.format}"
        result.plot(figure)
        files = [*result.write_csv(out), figure]
    x_max, d_max = result.max_deflection()
    total, summed = result.total_load_n, result.reactions_n.sum(0)
    disks = [
        dict(disk=i, x_m=float(x), deflection_x_m=float(d[0]), deflection_y_m=float(d[1]))
        for i, (x, d) in enumerate(zip(result.disk_x_m, result.disk_deflection_m))
    ]
    if args.json:
        print_json(
            {
                "rotor": rotor.name,
                "rpm": result.rpm,
                "gravity_m_s2": result.gravity_m_s2.tolist(),
                "forces": [list(f) for f in result.forces],
                "mass_kg": result.mass_kg,
                "weight_n": result.weight_n,
                "total_load_n": total.tolist(),
                "reactions_sum_n": summed.tolist(),
                "max_deflection": {"x_m": x_max, "deflection_m": d_max},
                "files": [str(f) for f in files],
                "disks": disks,
                "reactions": result.reaction_rows(),
                "deflection": result.rows(),
            }
        )
        return 0
    g = result.gravity_m_s2
    print(f"{rotor.name or args.rotor}: static deflection at {result.rpm:g} rpm, gravity ({g[0]:g}, {g[1]:g}) m/s^2")
    for f in result.forces:
        print(f"  point load at x = {f[0]:g} m: ({f[1]:g}, {f[2]:g}) N")
    print(f"{'sag at':10} {'x (m)':>8} {'deflection x (um)':>18} {'deflection y (um)':>18}")
    for d in disks:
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
    if files:
        print("wrote", ", ".join(str(f) for f in files))
    return 0
