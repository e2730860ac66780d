"""Check a surrogate against the exact solver where users ask: FRESH designs at FRESH speeds.

    python -m surrogate.check --samples 200 --out runs/check           # the shipped model
    python -m surrogate.check runs/surrogate/surrogate.pt --samples 200 --out runs/check

Designs are drawn from the design space with a seed the training data never used; speeds are
drawn uniformly over the whole range, afresh for every group of GROUP designs (not the training
grid).  Reports the median, 95th percentile and max relative error overall, per branch, per
speed band, at crossings and away from them, the coverage of the 95 % band, and the queries per
second of the surrogate and of the exact solver measured in the same run, with the thread
settings; figures: error by branch and speed, error against each design number, and the base
design's Campbell diagram over the exact one.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch

from torchrotor.arguments import json_safe, positive_int, print_json
from torchrotor.progress import Progress

from .query import Surrogate
from .targets import CROSSING_GAP, exact_branches

#: designs that share one draw of fresh speeds (one batched exact solve)
GROUP = 8

#: the surrogate's throughput is measured on batches of at least this many queries
BATCH = 1 << 16

#: the issue's goals on the shipped space (fractions; speed-up per query, batched)
GOALS = {"p95": 1e-3, "max": 5e-3, "speedup": 1e4}


def _stats(rel: np.ndarray) -> dict:
    if rel.size == 0:
        return {"queries": 0, "median": None, "p95": None, "max": None}
    return {
        "queries": int(rel.size),
        "median": float(np.median(rel)),
        "p95": float(np.percentile(rel, 95)),
        "max": float(rel.max()),
    }


def threads() -> dict:
    """The thread settings the timings ran with."""
    return {
        "torch_threads": torch.get_num_threads(),
        "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS"),
        "cpus": os.cpu_count(),
        "load_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
    }


def _fresh_exact(s: Surrogate, values: np.ndarray, speeds: int, rng, progress: bool):
    """(branches (Q, 2n), gaps (Q, 2n), rpm (Q,), seconds) of the exact solver at `speeds` fresh
    uniform speeds for each group of GROUP designs; Q = len(values) x speeds, design-major."""
    space, n = s.space, s.n_per_whirl
    exact, gaps, rpm = [], [], []
    seconds = 0.0
    with Progress(len(values), "exact solves", "sample", enabled=progress) as bar:
        for i in range(0, len(values), GROUP):
            r = np.sort(rng.uniform(space.speed.rpm_low, space.speed.rpm_high, speeds))
            t0 = time.perf_counter()
            y, g = exact_branches(space, values[i : i + GROUP], r, n, chunk=GROUP)
            seconds += time.perf_counter() - t0
            exact.append(y.reshape(-1, 2 * n))
            gaps.append(g.reshape(-1, 2 * n))
            rpm.append(np.tile(r, len(y)))
            bar.update(len(y))
    return np.concatenate(exact), np.concatenate(gaps), np.concatenate(rpm), seconds


def check(
    ckpt=None, samples: int = 200, speeds: int = 13, seed: int | None = None, out_dir=None, progress: bool = True
) -> dict:
    s = Surrogate.load(ckpt)
    space = s.space
    seed = (int(s.meta.get("dataset_seed", 0)) + 7919) if seed is None else seed
    if seed == int(s.meta.get("dataset_seed", -1)):
        raise ValueError(f"seed = {seed} is the training dataset's: a check needs fresh samples")
    values = space.with_seed(seed).sample(samples)
    rng = np.random.default_rng(seed)
    lo, hi = space.speed.rpm_low, space.speed.rpm_high
    exact, gaps, rpm, t_exact = _fresh_exact(s, values, speeds, rng, progress)
    designs = np.repeat(values, speeds, axis=0)
    x = torch.as_tensor(np.column_stack([designs, rpm]))
    p = s.predict(x)
    # throughput on a batch as users send them (at least BATCH queries: the check's, repeated)
    big = x.repeat(max(1, -(-BATCH // len(x))), 1)
    s.predict(big)  # warm-up
    reps = 5
    t0 = time.perf_counter()
    for _ in range(reps):
        s.predict(big)
    t_sur = (time.perf_counter() - t0) / reps / len(big) * len(x)
    pred, band = p.frequencies_hz.numpy(), p.band.numpy()
    rel = np.abs(pred - exact) / np.abs(exact)  # (Q, 2n); a wrong whirl sign counts as a 200 % error
    crossing = gaps < CROSSING_GAP
    queries = len(rpm)
    edges = np.linspace(lo, hi, 7)
    overall, coverage = _stats(rel), float((rel <= band).mean())
    speedup = t_exact / t_sur
    report: dict[str, Any] = {
        "checkpoint": str(ckpt) if ckpt is not None else "shipped",
        "fresh_seed": seed,
        "samples": samples,
        "speeds_per_design": speeds,
        "queries": queries,
        "branches": list(s.branches),
        "all": overall,
        "per_branch": [{"branch": name, **_stats(rel[:, k])} for k, name in enumerate(s.branches)],
        "by_speed": [
            {"rpm_low": float(a), "rpm_high": float(b), **_stats(rel[(rpm >= a) & (rpm <= b)])}
            for a, b in zip(edges[:-1], edges[1:])
        ],
        "at_crossings": {"gap_below": CROSSING_GAP, **_stats(rel[crossing])},
        "away_from_crossings": _stats(rel[~crossing]),
        "band_coverage": {
            "stated": 0.95,
            "all": coverage,
            "per_branch": {name: float((rel[:, k] <= band[:, k]).mean()) for k, name in enumerate(s.branches)},
        },
        "queries_per_s": {"surrogate": queries / t_sur, "exact": queries / t_exact, "speedup": speedup},
        "threads": threads(),
    }
    report["goals"] = {
        "p95": {"goal": GOALS["p95"], "met": overall["p95"] <= GOALS["p95"]},
        "max": {"goal": GOALS["max"], "met": overall["max"] <= GOALS["max"]},
        "speedup": {"goal": GOALS["speedup"], "met": speedup >= GOALS["speedup"]},
        "coverage": {"goal": [0.90, 0.99], "met": 0.90 <= coverage <= 0.99},
    }
    if out_dir is not None:
        from .plots import plot_campbell, plot_check

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        files = plot_check(s, rel, rpm, designs, crossing, out)
        grid = np.linspace(lo, hi, 49)
        base = np.array([[s.defaults[q.name] for q in space.parameters]])
        exact_base, _ = exact_branches(space, base, grid, s.n_per_whirl)
        _, p_base = s.campbell({}, rpm=grid)
        plot_campbell(s, grid, p_base, out / "campbell_overlay.png", exact=exact_base[0])
        files += [out / "campbell_overlay.png", out / "check.json"]
        report["files"] = [str(f) for f in files]
        (out / "check.json").write_text(json.dumps(json_safe(report), indent=1, allow_nan=False) + "\n")
    return report


def percent(fraction: float) -> str:
    """A relative error as a percentage with two significant digits, '0.025 %' (as the docs quote them)."""
    value = 100.0 * fraction
    if not math.isfinite(value):
        return f"{value} %"
    if value == 0:
        return "0 %"
    value = float(f"{value:.2g}")  # round first: 0.99999 -> 1.0, not 1.00
    decimals = max(0, 1 - math.floor(math.log10(abs(value))))
    return f"{value:.{decimals}f} %"


def _row(name: str, st: dict) -> str:
    if not st["queries"]:
        return f"{name:>22} {'-':>10} {'-':>10} {'-':>10} {0:>8}"
    return (
        f"{name:>22} {percent(st['median']):>10} {percent(st['p95']):>10} {percent(st['max']):>10} {st['queries']:>8}"
    )


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m surrogate.check", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument(
        "checkpoint",
        nargs="?",
        default=None,
        help="a surrogate file or train.py checkpoint (default: the shipped model)",
    )
    p.add_argument("--samples", type=positive_int, default=200, help="fresh designs to check (default 200)")
    p.add_argument("--speeds", type=positive_int, default=13, help="fresh speeds per design (default 13)")
    p.add_argument("--seed", type=int, default=None, help="fresh sampling seed (default: dataset seed + 7919)")
    p.add_argument("--out", default=None, help="folder for check.json and the figures")
    p.add_argument("--no-progress", action="store_true", help="no progress (a bar on a terminal, lines in a log)")
    p.add_argument("--json", action="store_true", help="machine-readable output (strict JSON on stdout)")
    args = p.parse_args(argv)
    try:
        r = check(args.checkpoint, args.samples, args.speeds, args.seed, args.out, progress=not args.no_progress)
    except (ValueError, OSError) as e:
        print(f"surrogate.check: {e}", file=sys.stderr)
        return 2
    if args.json:
        print_json(r)
        return 0
    print(
        f"{r['samples']} fresh designs (seed {r['fresh_seed']}) x {r['speeds_per_design']} fresh speeds"
        f" = {r['queries']} queries"
    )
    print(f"{'':>22} {'median':>10} {'p95':>10} {'max':>10} {'n':>8}   (relative error, %)")
    for b in r["per_branch"]:
        print(_row(b["branch"], b))
    for b in r["by_speed"]:
        print(_row(f"{b['rpm_low']:.0f}-{b['rpm_high']:.0f} rpm", b))
    print(_row("at crossings", r["at_crossings"]))
    print(_row("away from crossings", r["away_from_crossings"]))
    print(_row("all", r["all"]))
    c, q, t = r["band_coverage"], r["queries_per_s"], r["threads"]
    print(f"95 % band holds {100 * c['all']:.1f} % of the errors")
    print(
        f"queries/s: surrogate {q['surrogate']:.3g}, exact solver {q['exact']:.3g}, speed-up {q['speedup']:.3g}x"
        f" (torch threads {t['torch_threads']}, OMP_NUM_THREADS={t['OMP_NUM_THREADS']}, load {t['load_1min']})"
    )
    print("goals: " + ", ".join(f"{k} {'met' if g['met'] else 'NOT met'}" for k, g in r["goals"].items()))
    if "files" in r:
        print("wrote", ", ".join(r["files"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
