"""The surrogate's figures: its Campbell diagram (forward and backward branches with their bands),
and the check's error figures (by branch and speed, against each design number, the overlay)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from torchrotor.units import rpm_to_hz


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _title(surrogate) -> str:
    return surrogate.space.name or "design space"


def _branches(ax, rpm, f, band=None, style=None, label=None) -> None:
    """Forward (f > 0) solid blue, backward dashed red, |f| on the axis, each branch one line."""
    n = f.shape[-1] // 2
    for k in range(f.shape[-1]):
        forward = k < n
        kw = style or {"color": "tab:blue" if forward else "tab:red", "ls": "-" if forward else "--", "lw": 1.2}
        ax.plot(rpm, np.abs(f[:, k]), **kw)
        if band is not None:
            ax.fill_between(
                rpm,
                np.abs(f[:, k]) * (1 - band[:, k]),
                np.abs(f[:, k]) * (1 + band[:, k]),
                color=kw["color"],
                alpha=0.25,
                lw=0,
            )
    if label:
        ax.plot([], [], color="tab:blue", lw=1.2, label=f"forward{label}")
        ax.plot([], [], color="tab:red", ls="--", lw=1.2, label=f"backward{label}")


def plot_campbell(surrogate, rpm: np.ndarray, prediction, path, exact: np.ndarray | None = None) -> None:
    """The surrogate's branches with their 95 % bands; with `exact` (S, 2n) the exact solver's
    branches drawn thick and grey beneath (the check's overlay)."""
    plt = _pyplot()
    f, band = prediction.frequencies_hz.cpu().numpy(), prediction.band.cpu().numpy()
    fig, ax = plt.subplots(figsize=(6.5, 5))
    if exact is not None:
        _branches(ax, rpm, exact, style={"color": "k", "lw": 2.4, "alpha": 0.3})
        ax.plot([], [], color="k", lw=2.4, alpha=0.3, label="exact solver")
    _branches(ax, rpm, f, band, label=" (surrogate, 95 % band)")
    ax.plot(rpm, rpm_to_hz(rpm), "k:", lw=0.8, label="1X")
    ax.set_xlabel("spin speed (rpm)")
    ax.set_ylabel("|shaft-view frequency| (Hz)")
    what = "surrogate Campbell diagram" if exact is None else "surrogate vs exact"
    ax.set_title(f"{_title(surrogate)}: {what}")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)


def plot_check(
    surrogate, rel: np.ndarray, rpm: np.ndarray, values: np.ndarray, crossing: np.ndarray, out: Path
) -> list[Path]:
    """rel (Q, 2n) relative errors of Q queries at rpm (Q,) of designs values (Q, P); crossing
    (Q, 2n) marks branches at a crossing.  Writes and returns the figure files."""
    plt = _pyplot()
    files = [out / "error_histogram.png", out / "error_vs_design.png"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    bins = np.logspace(np.log10(max(rel.min(), 1e-7)), np.log10(max(rel.max(), 1e-6)), 50)
    for k, name in enumerate(surrogate.branches):
        ax[0].hist(rel[:, k], bins=bins, histtype="step", label=name)
    ax[0].set_xscale("log")
    ax[0].set_xlabel("relative error |f_surrogate - f_exact| / |f_exact|")
    ax[0].set_ylabel("queries")
    ax[0].legend(fontsize=6, ncol=2)
    edges = np.linspace(surrogate.space.speed.rpm_low, surrogate.space.speed.rpm_high, 13)
    centres, p95, med, p95_cross = [], [], [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (rpm >= lo) & (rpm <= hi)
        if inside.any():
            centres.append(0.5 * (lo + hi))
            p95.append(np.percentile(rel[inside], 95))
            med.append(np.median(rel[inside]))
            at = rel[inside][crossing[inside]]
            p95_cross.append(np.percentile(at, 95) if at.size else np.nan)
    ax[1].plot(centres, p95, "o-", label="p95")
    ax[1].plot(centres, med, "s-", label="median")
    ax[1].plot(centres, p95_cross, "^:", label="p95 at crossings")
    ax[1].set_yscale("log")
    ax[1].set_xlabel("spin speed (rpm), fresh speeds in bands")
    ax[1].set_ylabel("relative error, all branches")
    ax[1].legend()
    fig.suptitle(f"{_title(surrogate)}: surrogate against the exact solver, fresh designs and speeds")
    fig.tight_layout()
    fig.savefig(files[0], dpi=130)
    plt.close(fig)

    names = surrogate.space.parameter_names
    cols = 3
    rows = -(-len(names) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(11, 2.8 * rows), squeeze=False)
    worst = rel.max(-1)
    for j, name in enumerate(names):
        a = axes[j // cols][j % cols]
        a.scatter(values[:, j], worst, s=3, alpha=0.4)
        a.set_yscale("log")
        a.set_xlabel(name)
        a.set_ylabel("worst branch error")
    for j in range(len(names), rows * cols):
        axes[j // cols][j % cols].axis("off")
    fig.suptitle(f"{_title(surrogate)}: error against each design number")
    fig.tight_layout()
    fig.savefig(files[1], dpi=110)
    plt.close(fig)
    return files
