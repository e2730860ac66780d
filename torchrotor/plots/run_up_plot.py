"""The run-up figure: at each station the orbit's envelope (its largest radius per revolution,
0-peak, um) against the speed for each acceleration, the steady unbalance response drawn for
comparison and each run's peak marked."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from .figures import plt, save_figure

if TYPE_CHECKING:
    from ..analyses.run_up import RunUp


def plot_run_up(result: RunUp, path=None, member: int = 0):
    """One panel per station (two columns), amplitude in um against rpm; the steady response
    (`result.steady`, refined through its resonances) dashed, one line per acceleration."""
    P = len(result.station_names)
    cols = 1 if P == 1 else 2
    rows = math.ceil(P / cols)
    size = (8.0, 4.5) if P == 1 else (5.2 * cols, 2.6 * rows + 0.6)
    fig, axes = plt.subplots(rows, cols, figsize=size, sharex=True, squeeze=False)
    steady = result.steady.refined(member) if result.steady is not None else None
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for p, name in enumerate(result.station_names):
        ax = axes[p // cols, p % cols]
        if steady is not None:
            ax.plot(steady.rpm, steady.amplitude_m[member, :, p] * 1e6, "k--", lw=0.9, label="steady")
        for i, run in enumerate(result.runs):
            color = colors[i % len(colors)]
            label = f"{run.acceleration_rpm_per_s:g} rpm/s"
            ax.plot(run.rpm, run.amplitude_m[member, :, p] * 1e6, lw=1.1, color=color, label=label)
            ax.plot(run.peak_rpm[member, p], run.peak_amplitude_m[member, p] * 1e6, "v", ms=4, color=color)
        ax.set_title(name, fontsize=9)
        ax.set_ylabel("amplitude, 0-peak (um)", fontsize=8)
        ax.grid(alpha=0.3)
        ax.set_ylim(bottom=0)
    for ax in axes[-1]:
        ax.set_xlabel("spin speed (rpm)")
    for p in range(P, rows * cols):
        axes[p // cols, p % cols].set_visible(False)
    lo, hi = sorted((result.rpm_from, result.rpm_to))
    axes[0, 0].set_xlim(lo, hi)
    kind = "run-up" if result.rpm_to > result.rpm_from else "coast-down"
    title = result.steady.system.batch.rotors[member].name if result.steady is not None else None
    fig.suptitle(f"{title or 'rotor'}: {kind} {result.rpm_from:g} -> {result.rpm_to:g} rpm, envelope per revolution")
    if P == 1:  # one panel: its own legend, inside
        axes[0, 0].legend(fontsize=8, loc="upper right")
        fig.tight_layout()
        return save_figure(fig, path)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / fig.get_figheight()))
    top = 1 - 0.36 / fig.get_figheight()  # under the title
    fig.legend(handles, labels, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, top), ncol=min(len(labels), 6))
    return save_figure(fig, path)
