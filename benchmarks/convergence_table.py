"""Convergence of the two shaft basis families on the paper's rotor, at rest.

    python benchmarks/convergence_table.py [--rigid-disks] [ROTOR.toml]

Prints a Markdown table: basis size, complex dofs, modes 1, 2, 5, 10, 15 of the 15 lowest
forward whirl frequencies, the largest relative error of the 15 against the finest local
solve (elements_per_span = 8), and the wall time of one solve on this machine.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import torchrotor as tr

ROTOR = Path(__file__).resolve().parents[1] / "data" / "turbine_generator.toml"
PAPER_SIZES = [(10, 10), (26, 10), (40, 20), (60, 30), (80, 40)]
LOCAL_SIZES = [1, 2, 3, 4, 6, 8]
SHOWN = [1, 2, 5, 10, 15]


def lowest_forward(rotor: tr.Rotor, n: int = 15):
    start = time.perf_counter()
    modes = tr.solve(rotor, rpm=[0.0])
    seconds = time.perf_counter() - start
    return modes.lowest(n, "forward").shaft_view_hz[0, 0].numpy(), modes.system.layout.n, seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rotor", nargs="?", default=str(ROTOR))
    parser.add_argument("--rigid-disks", action="store_true", help="basis.disk = 0")
    args = parser.parse_args()
    rotor = tr.Rotor.from_toml(args.rotor)
    if args.rigid_disks:
        rotor = rotor.rigid_disks()
    rows = [
        ("local", f"elements_per_span = {e}", rotor.with_basis(family="local", elements_per_span=e))
        for e in LOCAL_SIZES
    ]
    rows += [
        ("paper", f"NS1/NS2 = {b}/{s}", rotor.with_basis(family="paper", bending=b, shear=s)) for b, s in PAPER_SIZES
    ]
    results = [(family, size, *lowest_forward(r)) for family, size, r in rows]
    reference = results[len(LOCAL_SIZES) - 1][2]
    disks = "rigid disks" if args.rigid_disks else f"flexible disks (ND = {rotor.basis.disk})"
    print(
        f"{rotor.name or args.rotor}, {disks}, at rest; reference: local, elements_per_span = "
        f"{LOCAL_SIZES[-1]}; frequencies in Hz\n"
    )
    head = ["family", "size", "complex DOF"] + [f"mode {m}" for m in SHOWN] + ["max error (15)", "solve s"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for family, size, f, dof, seconds in results:
        err = np.abs(f / reference - 1).max()
        cells = [family, size, str(dof)] + [f"{f[m - 1]:.3f}" for m in SHOWN] + [f"{err:.1e}", f"{seconds:.2f}"]
        print("| " + " | ".join(cells) + " |")
    print("\nRelative error per mode (%), paper family:\n\n```")
    for _family, size, f, _dof, _seconds in results[len(LOCAL_SIZES) :]:
        print(f"{size:>16}: " + " ".join(f"{e:6.2f}" for e in 100 * (f / reference - 1)))
    print("```")


if __name__ == "__main__":
    main()
