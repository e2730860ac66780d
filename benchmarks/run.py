"""Solver benchmarks, measured side by side in one run: `python benchmarks/run.py`.

Prints ratios (not absolute goals): end-to-end solve vs bare torch.linalg.eig on the same
state matrices, 2-core vs 1-core eig throughput, reduced vs full solve per speed point,
paper basis vs local basis at equal accuracy, a 31-speed sweep of one geometry vs 31 separate
solves, and one Campbell point (tracked, typed, with its critical speeds) against the bare eig
of its reduced system, with a profile by stage (campbell_point.py).  Each timing is the best of
a few repeats (wall clock, this machine).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import threadpoolctl
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from campbell_point import best, campbell_point  # noqa: E402

import torchrotor as tr  # noqa: E402
from torchrotor.solve import StateSpace, eig  # noqa: E402
from torchrotor.units import RAD_S_PER_RPM  # noqa: E402


def rotor(paper: bool = False):
    """The paper's rotor: converged default basis, or the paper's 26/10/2 (a small full solve)."""
    r = tr.Rotor.from_toml(ROOT / "data" / "turbine_generator.toml")
    return r.with_basis(**tr.PAPER_BASIS) if paper else r


def end_to_end_vs_bare_eig(n_geometries=16, n_speeds=8):
    base = rotor(paper=True)
    rotors = [base.with_value("disks[0].rim_radius", 1.70 + 0.005 * i) for i in range(n_geometries)]
    rpm = torch.linspace(0, 3000, n_speeds)
    t_full = best(lambda: tr.solve(rotors, rpm=rpm, cutoff_hz=None))
    system = tr.discretise(rotors)
    A = StateSpace.of(system).matrix(rpm[None].expand(n_geometries, -1) * RAD_S_PER_RPM)
    t_bare = best(lambda: torch.linalg.eig(A))
    t_ours_eig = best(lambda: eig(A))
    n = A.shape[-1]
    print(f"[end-to-end] {n_geometries} geometries x {n_speeds} speeds, state size {n}:")
    print(f"   tr.solve (assembly + eig + modes)     {t_full:8.3f} s")
    print(f"   bare torch.linalg.eig, one call       {t_bare:8.3f} s   ratio solve/bare = {t_full / t_bare:.2f}")
    print(f"   torchrotor eig (batch split on cores) {t_ours_eig:8.3f} s   ratio = {t_ours_eig / t_bare:.2f}")
    return t_full / t_bare


def cores(n=128):
    A = StateSpace.of(tr.discretise(rotor(paper=True))).matrix(torch.linspace(0, 314, n)[None])
    w = os.cpu_count() or 1
    with threadpoolctl.threadpool_limits(1, user_api="openmp"):  # one thread (not torch.set_num_threads: see solve.py)
        t1 = best(lambda: torch.linalg.eig(A))
    tw = best(lambda: eig(A, workers=w))
    print(
        f"[cores] {n} state matrices {tuple(A.shape[-2:])}: 1 core {t1:.3f} s, {w} cores {tw:.3f} s,"
        f" throughput ratio {t1 / tw:.2f} (goal >= 1.8 on 2 cores)"
    )
    return t1 / tw


def reduced_vs_full(family="paper", n_speeds=31, cutoff_hz=150.0):
    r = rotor(paper=True) if family == "paper" else rotor().with_basis(family="local", elements_per_span=2)
    system = tr.discretise(r)
    rpm = torch.linspace(0, 3000, n_speeds)
    t_full = best(lambda: tr.solve(system, rpm=rpm, cutoff_hz=None))
    t_red = best(lambda: tr.solve(system, rpm=rpm, cutoff_hz=cutoff_hz))
    full = tr.solve(system, rpm=rpm, cutoff_hz=None)
    red = tr.solve(system, rpm=rpm, cutoff_hz=cutoff_hz)
    k = int((full.shaft_view_hz.abs() < cutoff_hz).sum(-1).min())
    err = (
        (full.lowest(k).eigenvalues - red.lowest(k).eigenvalues).abs() / full.lowest(k).stationary_eigenvalues.abs()
    ).max()
    print(
        f"[reduced] {family} basis, N = {system.layout.n}, m = {red.n_modes // 2}, {n_speeds} speeds,"
        f" cutoff {cutoff_hz:g} Hz:"
        f" full {1e3 * t_full / n_speeds:.2f} ms/speed, reduced {1e3 * t_red / n_speeds:.2f} ms/speed,"
        f" speed-up {t_full / t_red:.1f}x, max rel. error below cutoff {err:.1e}"
    )
    return t_full / t_red


def sweep_vs_separate(n_speeds=31):
    r = rotor()
    rpm = torch.linspace(0, 3000, n_speeds)
    t_sweep = best(lambda: tr.solve(r, rpm=rpm), repeat=2)
    t_sep = best(lambda: [tr.solve(r, rpm=[float(v)]) for v in rpm], repeat=1)
    print(
        f"[sweep] one geometry, {n_speeds} speeds: one sweep {t_sweep:.3f} s, {n_speeds} separate solves"
        f" {t_sep:.3f} s, ratio {t_sep / t_sweep:.1f}x"
    )
    return t_sep / t_sweep


def paper_vs_local(tol=1e-3):
    """Time to the 15 lowest forward frequencies at rest within tol of the converged answer."""
    base = rotor()
    ref = (
        tr.solve(base.with_basis(family="local", elements_per_span=8), rpm=[0.0])
        .lowest(15, "forward")
        .shaft_view_hz[0, 0]
    )

    def err(r):
        f = tr.solve(r, rpm=[0.0]).lowest(15, "forward").shaft_view_hz[0, 0]
        return float(((f - ref) / ref).abs().max())

    rows = []
    for ns1, ns2 in ((26, 10), (40, 20), (60, 30), (80, 40)):
        r = base.with_basis(family="paper", bending=ns1, shear=ns2, disk=2)
        rows.append(
            (
                "paper",
                f"{ns1}/{ns2}",
                r.basis.bending + r.basis.shear + 8,
                err(r),
                best(lambda: tr.solve(r, rpm=[0.0]), 1),
            )
        )
    for e in (1, 2, 3, 4):
        r = base.with_basis(family="local", elements_per_span=e)
        n = tr.discretise(r).layout.n
        rows.append(("local", f"{e}/span", n, err(r), best(lambda: tr.solve(r, rpm=[0.0]), 1)))
    n = tr.discretise(base).layout.n
    rows.append(("default", "chosen", n, err(base), best(lambda: tr.solve(base, rpm=[0.0]), 1)))  # reduced
    print("[bases] 15 lowest forward at rest vs local 8/span; complex DOF, max rel. error, time:")
    for fam, size, n, e, t in rows:
        print(f"   {fam:7} {size:>7}  N = {n:4d}  error {e:.1e}  {1e3 * t:7.1f} ms")
    paper_best = min((r for r in rows if r[0] == "paper"), key=lambda r: r[3])
    local_ok = [r for r in rows if r[0] != "paper" and r[3] <= max(tol, paper_best[3])]
    if local_ok:
        lr = local_ok[0]
        print(
            f"   at the paper basis' best accuracy ({paper_best[3]:.1e}, {paper_best[1]}): local {lr[1]} is"
            f" {paper_best[4] / lr[4]:.1f}x faster with error {lr[3]:.1e}"
        )


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--quick", action="store_true", help="smaller problems")
    args = p.parse_args(argv)
    print(f"torch {torch.__version__}, {os.cpu_count()} cores, {torch.get_num_threads()} threads")
    end_to_end_vs_bare_eig(8 if args.quick else 16)
    cores(64 if args.quick else 128)
    sweep_vs_separate()
    campbell_point()
    reduced_vs_full("paper")
    try:
        reduced_vs_full("local")
        paper_vs_local()
    except NotImplementedError as e:
        print(f"[local] skipped: {e}")


if __name__ == "__main__":
    main()
