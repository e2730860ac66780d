"""API 617's Level I plot: the first forward mode's log decrement against the applied
cross-coupling, with Q_A, 2 Q_A, Q_0 and the 0.1 screening line marked."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .figures import plt, save_figure

if TYPE_CHECKING:
    from ..analyses.stability import Level1Stability


def plot_level1(result: Level1Stability, path=None):
    """Log decrement against Q (kN/mm, API's unit: 1 kN/mm = 1e6 N/m), the criteria's limits as
    the result states them."""
    min_log_decrement = result.checks["log_decrement_at_qa"][1]
    min_q0_ratio = result.checks["q0_over_qa"][1]
    fig, ax = plt.subplots(figsize=(8, 5))
    q = result.q_n_per_m / 1e6
    ax.plot(q, result.log_decrement, "o-", color="tab:blue", ms=3, lw=1.4, label="first forward mode")
    ax.axhline(0.0, color="0.5", lw=0.7)
    ax.axhline(min_log_decrement, color="tab:red", ls="--", lw=1.0, label=f"log decrement {min_log_decrement:g}")
    if result.qa_n_per_m:
        qa = result.qa_n_per_m / 1e6
        ax.axvline(qa, color="tab:green", lw=1.2, label=f"Q_A = {qa:.4g} kN/mm")
        ax.axvline(min_q0_ratio * qa, color="tab:green", ls=":", lw=1.2, label=f"{min_q0_ratio:g} Q_A")
    if result.q0_n_per_m is not None:
        q0 = result.q0_n_per_m / 1e6
        ax.plot([q0], [0.0], "s", color="tab:purple", ms=7, label=f"Q_0 = {q0:.4g} kN/mm")
    verdict = {True: "passes Level I", False: "Level II required", None: ""}[result.passes]
    ax.set_title(f"{result.rotor_name}: API 617 Level I stability at {result.rpm:g} rpm  {verdict}")
    ax.set_xlabel("applied cross-coupled stiffness Q (kN/mm)")
    ax.set_ylabel("logarithmic decrement of the first forward mode")
    ax.set_xlim(0.0, float(q[-1]))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return save_figure(fig, path)
