"""The static deflection line as engineers read it: the sag along the shaft in each direction
(um, or mm where it reaches one), the bearings marked with their reactions (N), the disks marked."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .figures import declutter, plt, save_figure

if TYPE_CHECKING:
    from ..analyses.static import StaticDeflection

#: the directions, as the result's last axis holds them
DIRECTIONS = ("x", "y")


def _unit(result: StaticDeflection) -> tuple[float, str]:
    """(scale, unit) of the deflection axes: um below a millimetre, mm above."""
    top = float(np.abs(result.deflection_m).max(initial=0.0))
    return (1e3, "mm") if top >= 1e-3 else (1e6, "um")


def plot_static(result: StaticDeflection, path=None):
    """Two panels on one deflection scale sharing the axial axis (the deflection in y above, x
    below): the deflection line, each disk a circle, each bearing a triangle at its deflection
    with its reaction in that direction (N) in a band below the line (labels moved apart where
    they would overlap)."""
    scale, unit = _unit(result)
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True, sharey=True)
    values = result.deflection_m * scale
    lo, hi = min(float(values.min()), 0.0), max(float(values.max()), 0.0)
    span = hi - lo if hi > lo else 1.0
    labels = []
    for ax, c in zip(axes, (1, 0)):
        name = DIRECTIONS[c]
        ax.plot(result.x_m, values[:, c], color="tab:blue", lw=1.5, label="deflection")
        ax.axhline(0.0, color="0.5", lw=0.6)
        if result.disk_x_m.size:
            ax.plot(
                result.disk_x_m, result.disk_deflection_m[:, c] * scale, "o", color="tab:orange", ms=5, label="disk"
            )
        ax.plot(result.bearing_x_m, result.bearing_deflection_m[:, c] * scale, "^", color="k", ms=7, label="bearing")
        ax.set_ylabel(f"deflection {name} ({unit})")
        ax.grid(alpha=0.3)
        if result.forces:
            xf = [f[0] for f in result.forces]
            ax.plot(xf, np.interp(xf, result.x_m, values[:, c]), "v", color="tab:red", ms=7, label="point load")
        for i, (x, r) in enumerate(zip(result.bearing_x_m, result.reactions_n)):
            where = (x - result.x_m[0]) / max(result.x_m[-1] - result.x_m[0], 1e-300)
            ax.axvline(x, color="0.75", lw=0.6, ls=":", zorder=0)
            labels.append(
                ax.annotate(
                    f"B{i}: R{name} = {r[c] + 0.0:,.0f} N",
                    (x, 0.0),
                    xycoords=("data", "axes fraction"),
                    xytext=(0, 3),
                    textcoords="offset points",
                    fontsize=7,
                    ha="left" if where < 0.1 else "right" if where > 0.9 else "center",  # inside the axes
                    va="bottom",
                    annotation_clip=False,
                )
            )
    axes[0].set_ylim(lo - 0.45 * span, hi + 0.1 * span)  # the band below the line holds the labels
    axes[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    axes[1].set_xlabel("axial position x (m)")
    axes[1].set_xlim(result.x_m[0], result.x_m[-1])
    g = result.gravity_m_s2
    loads = f", {len(result.forces)} point load(s)" if result.forces else ""
    axes[0].set_title(
        f"{result.rotor_name}: static deflection, gravity ({g[0]:g}, {g[1]:g}) m/s^2{loads}, {result.rpm:g} rpm",
        fontsize=10,
    )
    fig.tight_layout()
    declutter(fig, labels)
    return save_figure(fig, path)
