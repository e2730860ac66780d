"""Check a surrogate against the exact solver on FRESH samples of its design space.

    python -m surrogate.check runs/surrogate/best.ckpt --samples 200 --out runs/check

Reports per mode the median, 95th percentile and max relative error (printed in %, as the
docs quote them; check.json and --json hold plain fractions), the error against speed, the
queries per second of the surrogate and of the exact solver (same run), and writes an error
histogram and a Campbell overlay (surrogate vs exact) for the base rotor.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import torch

import torchrotor as tr
from torchrotor.cli.common import json_safe, positive_int, print_json
from torchrotor.progress import Progress

from .query import Surrogate


def exact_frequencies(
    space, values: np.ndarray, rpm: np.ndarray, n: int, chunk: int = 64, progress: bool = False
) -> np.ndarray:
    """|shaft-view| frequencies of the n lowest modes, (G, S, n), by the exact solver."""
    out = []
    with Progress(len(values), "exact solves", "sample", enabled=progress) as bar:
        for i in range(0, len(values), chunk):
            rotors = [space.rotor_at(v) for v in values[i : i + chunk]]
            m = tr.solve(rotors, rpm=torch.as_tensor(rpm), cutoff_hz=space.cutoff_hz)  # as the rows are solved
            out.append(m.lowest(n).shaft_view_hz.abs().cpu().numpy())
            bar.update(len(rotors))
    return np.concatenate(out)


def check(ckpt, samples: int = 200, seed: int | None = None, out_dir=None, progress: bool = True) -> dict:
    s = Surrogate.load(ckpt)
    space = s.space
    seed = (int(s.meta.get("dataset_seed", 0)) + 7919) if seed is None else seed
    if seed == int(s.meta.get("dataset_seed", -1)):
        raise ValueError(f"seed = {seed} is the training dataset's: a check needs fresh samples")
    fresh = space.with_seed(seed)
    values = fresh.sample(samples)
    rpm = fresh.speed.rpm
    n = s.n_modes
    t0 = time.perf_counter()
    exact = exact_frequencies(space, values, rpm, n, progress=progress)
    t_exact = time.perf_counter() - t0
    x = s.inputs(torch.as_tensor(values), rpm=torch.as_tensor(rpm))
    s.predict(x)  # warm-up
    reps = 5
    t0 = time.perf_counter()
    for _ in range(reps):
        pred = s.predict(x).frequencies_hz.cpu().numpy()
    t_sur = (time.perf_counter() - t0) / reps
    rel = np.abs(pred - exact) / exact  # (G, S, n)
    rows = values.shape[0] * len(rpm)
    report = {
        "checkpoint": str(ckpt),
        "fresh_seed": seed,
        "samples": samples,
        "speeds": len(rpm),
        "queries": rows,
        "per_mode": [
            {
                "mode": k + 1,
                "median": float(np.median(rel[..., k])),
                "p95": float(np.percentile(rel[..., k], 95)),
                "max": float(rel[..., k].max()),
            }
            for k in range(n)
        ],
        "all_modes": {"median": float(np.median(rel)), "p95": float(np.percentile(rel, 95)), "max": float(rel.max())},
        "p95_by_rpm": {f"{r:g}": float(np.percentile(rel[:, j], 95)) for j, r in enumerate(rpm)},
        "queries_per_s": {"surrogate": rows / t_sur, "exact": rows / t_exact, "ratio": t_exact / t_sur},
    }
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        _figures(s, rel, exact, out)
        (out / "check.json").write_text(json.dumps(json_safe(report), indent=1, allow_nan=False) + "\n")
        report["files"] = [str(out / f) for f in ("check.json", "error_histogram.png", "campbell_overlay.png")]
    return report


def _figures(s: Surrogate, rel: np.ndarray, exact: np.ndarray, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    bins = np.logspace(np.log10(max(rel.min(), 1e-7)), np.log10(max(rel.max(), 1e-6)), 50)
    for k in range(rel.shape[-1]):
        ax[0].hist(rel[..., k].ravel(), bins=bins, histtype="step", label=f"mode {k + 1}")
    ax[0].set_xscale("log")
    ax[0].set_xlabel("relative error |f_surrogate - f_exact| / f_exact")
    ax[0].set_ylabel("count")
    ax[0].legend(fontsize=6, ncol=2)
    rpm = s.space.speed.rpm
    ax[1].plot(rpm, np.percentile(rel, 95, axis=(0, 2)), "o-", label="p95")
    ax[1].plot(rpm, np.median(rel, axis=(0, 2)), "s-", label="median")
    ax[1].set_yscale("log")
    ax[1].set_xlabel("spin speed (rpm)")
    ax[1].set_ylabel("relative error, all modes")
    ax[1].legend()
    fig.tight_layout()
    fig.savefig(out / "error_histogram.png", dpi=130)
    plt.close(fig)
    # Campbell overlay for the base rotor (the paper's, for the shipped space)
    grid = np.linspace(s.space.speed.rpm_low, s.space.speed.rpm_high, 37)
    _, f_sur = s.campbell({}, rpm=grid)
    base_values = np.array([[s.defaults[p.name] for p in s.space.parameters]])
    f_ex = exact_frequencies(s.space, base_values, grid, s.n_modes)[0]
    fig, ax = plt.subplots(figsize=(6.5, 5))
    ax.plot(grid, f_ex, color="k", lw=2.2, alpha=0.35)
    ax.plot(grid, f_sur, color="tab:red", lw=1.0, ls="--")
    ax.plot([], [], color="k", lw=2.2, alpha=0.35, label="exact solver")
    ax.plot([], [], color="tab:red", ls="--", label="surrogate")
    ax.plot(grid, grid / 60, "k:", lw=0.8, label="1X")
    ax.set_xlabel("spin speed (rpm)")
    ax.set_ylabel("|shaft-view frequency| (Hz)")
    ax.set_title(f"{s.space.base.name or 'base rotor'}: surrogate vs exact")
    ax.legend()
    fig.savefig(out / "campbell_overlay.png", dpi=130, bbox_inches="tight")
    plt.close(fig)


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


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m surrogate.check", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("checkpoint", help="a checkpoint written by train.py (e.g. runs/surrogate/best.ckpt)")
    p.add_argument("--samples", type=positive_int, default=200, help="fresh geometries to check (default 200)")
    p.add_argument("--seed", type=int, default=None, help="fresh sampling seed (default: dataset seed + 7919)")
    p.add_argument("--out", default=None, help="folder for check.json and the figures")
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress (otherwise a bar on a terminal, plain lines in a log file)",
    )
    p.add_argument("--json", action="store_true", help="machine-readable output (strict JSON on stdout)")
    args = p.parse_args(argv)
    try:
        r = check(args.checkpoint, args.samples, args.seed, args.out, progress=not args.no_progress)
    except (ValueError, OSError) as e:
        print(f"surrogate.check: {e}", file=sys.stderr)
        return 2
    if args.json:
        print_json(r)
        return 0
    print(f"{r['samples']} fresh samples (seed {r['fresh_seed']}) x {r['speeds']} speeds = {r['queries']} queries")
    print(f"{'mode':>6} {'median':>10} {'p95':>10} {'max':>10}   (relative error, %)")
    for m in r["per_mode"]:
        print(f"{m['mode']:6d} {percent(m['median']):>10} {percent(m['p95']):>10} {percent(m['max']):>10}")
    a, q = r["all_modes"], r["queries_per_s"]
    print(
        f"{'all 10' if len(r['per_mode']) == 10 else 'all':>6} {percent(a['median']):>10} {percent(a['p95']):>10}"
        f" {percent(a['max']):>10}"
    )
    print(f"queries/s: surrogate {q['surrogate']:.3g}, exact solver {q['exact']:.3g}, ratio {q['ratio']:.3g}x")
    if "files" in r:
        print("wrote", ", ".join(r["files"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
