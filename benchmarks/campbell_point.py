"""What one Campbell point costs against the bare eigenvalue problem, and where the time goes.

    python benchmarks/campbell_point.py [--speeds 31] [--rigid-disks] [--busy]

One rotor (the paper's, default basis, reduced solve), a sweep of `--speeds` speeds with its
branch tracking, mode types and 1X critical speeds: `tr.campbell(...).critical_speeds()`,
a fresh geometry each repeat (assembly included).  Against it, in the same run: one bare
`torch.linalg.eig` call on the same reduced state matrices (torch's default threads), and the
same through torchrotor's `eig` (the batch split over the cores, one OpenMP thread each).
Printed: seconds per point (best of the repeats), the ratio (issue 17's budget: <= 1.5x the bare
eig), and a profile of one sweep by stage (cProfile, cumulative seconds of each stage's function).
--busy: the same while another process keeps one core busy (a machine shared with other work).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import torchrotor as tr  # noqa: E402
from torchrotor.solve import eig  # noqa: E402
from torchrotor.units import RAD_S_PER_RPM  # noqa: E402

#: stage -> (file, function) whose cumulative time it is
STAGES = {
    "assembly (matrices, basis choice)": ("discretise.py", "discretise"),
    "screen (mass matrix conditioning)": ("screen.py", "screen_matrices"),
    "reduction (modes, enrichment)": ("reduction.py", "__init__"),
    "projection (P^T X P, once)": ("reduction.py", "_projected"),
    "eig (all calls)": ("threads.py", "eig"),
    "sorting (per solve)": ("complex.py", "sort_order"),
    "tracking (MAC)": ("tracking.py", "track"),
    "mode types (energy fractions)": ("types.py", "mode_types"),
    "critical speeds (refinement re-solves)": ("crossings.py", "refine_crossings"),
}


def best(fn, repeat: int = 3, warm_up: bool = True) -> float:
    """The shortest wall-clock time of `repeat` calls (after one untimed call if warm_up)."""
    if warm_up:
        fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def campbell_point(n_speeds: int = 31, rigid_disks: bool = False, repeat: int = 5) -> float:
    base = tr.Rotor.from_toml(ROOT / "data" / "turbine_generator.toml")
    base = base.rigid_disks() if rigid_disks else base
    rpm = np.linspace(0, 3000, n_speeds)
    fresh = iter([base.with_value("disks[0].rim_radius", 1.75 + 1e-9 * i) for i in range(repeat + 2)])

    def sweep():
        return tr.campbell(next(fresh), rpm).critical_speeds()

    t_sweep = best(sweep, repeat)  # its warm-up call: thread pools, first calls
    modes = tr.solve(base, rpm=rpm)
    red = modes.reduction
    A = red.projected[0].matrix(torch.as_tensor(rpm)[None] * RAD_S_PER_RPM)
    t_bare = best(lambda: torch.linalg.eig(A), repeat)
    t_split = best(lambda: eig(A), repeat)
    kind = "rigid disks" if rigid_disks else "elastic disks"
    print(
        f"[campbell point] paper rotor ({kind}), {n_speeds} speeds, complex DOF {modes.system.layout.n} reduced to"
        f" {int(red.sizes.max())} (state {A.shape[-1]}):"
    )
    per = lambda t: 1e3 * t / n_speeds  # noqa: E731
    print(f"   campbell() + 1X critical speeds       {per(t_sweep):7.2f} ms per point")
    print(f"   bare torch.linalg.eig, one call        {per(t_bare):7.2f} ms per point")
    print(f"   torchrotor eig (split over the cores)  {per(t_split):7.2f} ms per point")
    print(f"   ratio campbell point / bare eig = {t_sweep / t_bare:.2f} (budget <= 1.5)")

    profile = cProfile.Profile()
    profile.enable()
    sweep()
    profile.disable()
    stats = pstats.Stats(profile).stats  # type: ignore[attr-defined]
    total = sum(v[3] for k, v in stats.items() if k[2] == "campbell") + sum(
        v[3] for k, v in stats.items() if k[2] == "critical_speeds"
    )
    print(f"   profile of one sweep ({1e3 * total:.0f} ms under cProfile; stages overlap where nested):")
    for stage, (file, func) in STAGES.items():
        t = sum(v[3] for k, v in stats.items() if k[0].endswith(file) and k[2] == func)
        print(f"      {stage:42s} {1e3 * t:7.1f} ms  {100 * t / total:5.1f} %")
    return t_sweep / t_bare


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--speeds", type=int, default=31)
    p.add_argument("--rigid-disks", action="store_true")
    p.add_argument("--busy", action="store_true", help="with one core kept busy by another process")
    args = p.parse_args(argv)
    if not args.busy:
        campbell_point(args.speeds, args.rigid_disks)
        return
    hog = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        print("[busy] another process keeps one core busy:")
        campbell_point(args.speeds, args.rigid_disks)
    finally:
        hog.kill()


if __name__ == "__main__":
    main()
