"""Tabulated bearings' coefficients against speed: direct and cross-coupled stiffness (MN/m) and
damping (kN s/m), each bearing one colour, the operating range shaded."""

from __future__ import annotations

import numpy as np

from ..model import Rotor
from .figures import plt, save_figure

#: RAW's order (model/speed_tables.py) and how each is drawn
CURVES = {"k_xx": (0, "-"), "k_yy": (4, "--"), "k_xy": (1, ":"), "k_yx": (5, "-.")}
DAMPING = {"c_xx": (2, "-"), "c_yy": (6, "--"), "c_xy": (3, ":"), "c_yx": (7, "-.")}


def plot_bearing_coefficients(rotor: Rotor, path=None, operating_rpm=None):
    """Every tabulated bearing of `rotor` over its table's speeds (None where none is tabulated)."""
    tabulated = [(i, b) for i, b in enumerate(rotor.bearings) if b.tabulated]
    if not tabulated:
        return None
    fig, (ax_k, ax_c) = plt.subplots(1, 2, figsize=(11, 4.2))
    for n, (i, b) in enumerate(tabulated):
        rpm = np.linspace(b.rpm[0], b.rpm[-1], 200)  # type: ignore[index]
        raw = b.table().raw(rpm)
        color = f"C{n % 10}"
        for ax, curves, scale in ((ax_k, CURVES, 1e-6), (ax_c, DAMPING, 1e-3)):
            for name, (j, style) in curves.items():
                ax.plot(rpm, raw[j] * scale, style, color=color, lw=1.2, label=f"bearing {i} {name}")
    for ax, unit in ((ax_k, "stiffness (MN/m)"), (ax_c, "damping (kN s/m)")):
        if operating_rpm is not None:
            ax.axvspan(*operating_rpm, color="0.88", zorder=0)
        ax.set_xlabel("spin speed (rpm)")
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
        ax.axhline(0.0, color="0.5", lw=0.6)
    for ax in (ax_k, ax_c):
        ax.legend(fontsize=7, loc="best", ncol=1 + len(tabulated) // 3)
    fig.suptitle(f"{rotor.name or 'rotor'}: bearing coefficients against speed (operating range shaded)")
    fig.tight_layout()
    return save_figure(fig, path)
