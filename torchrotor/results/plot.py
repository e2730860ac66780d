"""Figures: Campbell diagrams (the paper's Figs. 6-7) and mode shapes (Fig. 8)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")  # files, not windows: this runs in scripts and CI
import matplotlib.pyplot as plt
import numpy as np
import torch

from ..validation import floats, integer, real
from .mode_types import MODE_TYPES

if TYPE_CHECKING:
    from .modes import Modes

TYPE_COLORS = {0: "tab:blue", 1: "tab:orange", 2: "tab:green"}


def _save(fig, path):
    if path is not None:
        path = Path(path)
        fig.savefig(path, dpi=130, bbox_inches="tight")
        plt.close(fig)
    return fig


def _branch(ax, rpm, f, types, unstable, mask):
    """One branch: line segments coloured by the mode type at each speed."""
    for s in range(len(rpm) - 1):
        if mask[s] and mask[s + 1]:
            ax.plot(rpm[s : s + 2], f[s : s + 2], color=TYPE_COLORS[int(types[s])], lw=1.3)
    if unstable.any():
        ax.plot(rpm[unstable], f[unstable], "x", color="red", ms=5)


def _excitation(ax, rpm, orders, sign=1.0):
    for n in orders:
        ax.plot(rpm, sign * n * rpm / 60.0, "k--", lw=0.8)
        ax.annotate(f"{n:g}X", (rpm[-1], sign * n * rpm[-1] / 60.0), fontsize=7, ha="right", va="bottom")


def _legend(ax):
    for code, name in MODE_TYPES.items():
        ax.plot([], [], color=TYPE_COLORS[code], label=name)
    ax.plot([], [], "x", color="red", label="unstable")
    ax.legend(fontsize=7, loc="upper left")


def plot_campbell(
    c, view: str = "shaft", orders: Sequence[float] = (1.0,), window_hz: float = 300.0, path=None, ax=None
):
    """Shaft view (Fig. 6: forward above zero, backward below) or disk view (Fig. 7: forward
    and backward panels of eq. 21)."""
    orders, window_hz = floats(orders, "orders"), real(window_hz, "window_hz")
    rpm = c.rpm
    if view == "shaft":
        fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(7, 6))
        for k in np.nonzero(c.in_window(window_hz))[0]:
            f = c.shaft_view_hz[:, k]
            _branch(ax, rpm, f, c.mode_type[:, k], c.unstable[:, k], np.abs(f) <= 1.05 * window_hz)
        _excitation(ax, rpm, orders, +1)
        _excitation(ax, rpm, orders, -1)
        ax.axhline(0, color="0.5", lw=0.6)
        ax.set_ylim(-window_hz, window_hz)
        ax.set_ylabel("shaft-view frequency (Hz), forward > 0")
        ax.set_title(f"{c.rotor.name or 'rotor'}: Campbell diagram, shaft view (eq. 18)")
        ax.set_xlabel("spin speed (rpm)")
        _legend(ax)
        return _save(fig, path)
    if view != "disk":
        raise ValueError(f"view = {view!r}: must be 'shaft' or 'disk'")
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.5), sharey=True)
    dv = c.disk_view_hz
    for ax, sign, name in zip(axes, (1, -1), ("forward", "backward")):
        for k in np.nonzero(c.in_window(window_hz))[0]:
            if np.sign(np.median(c.whirl[:, k])) != sign:
                continue
            for b in range(2):
                f = dv[:, k, b]
                _branch(ax, rpm, f, c.mode_type[:, k], c.unstable[:, k], f <= 1.05 * window_hz)
        _excitation(ax, rpm, orders)
        ax.set_ylim(0, window_hz)
        ax.set_title(f"{name} precessional modes, disk view (eq. 21)")
        ax.set_xlabel("spin speed (rpm)")
    axes[0].set_ylabel("disk-view frequency (Hz)")
    _legend(axes[0])
    return _save(fig, path)


def _disk_lines(ax, modes, k, member, speed, scale, scale_x):
    """Each disk as a line across the shaft: its axial deflection (rigid tilt + plate mode, times
    the shape's complex `scale`) drawn horizontally, exaggerated by scale_x, against the radius
    drawn vertically."""
    sysm = modes.system
    batch = sysm.batch
    for i in range(batch.n_disks):
        x_d = batch.disk_position[member : member + 1, i : i + 1]
        b = batch.disk_rim[member, i].item()
        r = np.linspace(batch.disk_hub[member, i].item(), b, 30)
        u_d = (modes.shaft_deflection(x_d[0])[member, speed, k, 0] * scale).real.item()
        phi1 = sysm.basis.bending(x_d, 1)[0, :, 0].to(modes.vectors.dtype)
        slope = ((phi1 @ modes.vectors[member, speed, sysm.layout.bending, k]) * scale).real.item()
        plate = (modes.disk_deflection(i, r)[member, speed, k] * scale).real.cpu().numpy()
        for side in (1, -1):  # theta = 0 (+y) and theta = pi (-y)
            axial = side * (plate - r * slope)
            ax.plot(x_d.item() + scale_x * axial, u_d + side * 0.35 * r / b, color="tab:red", lw=1.2)


def plot_mode_shapes(models: Sequence[tuple[str, Modes]], n: int = 10, path=None, speed: int = 0, member: int = 0):
    """The n lowest forward mode shapes of each (title, Modes) side by side (Fig. 8)."""
    n, speed, member = integer(n, "n", 1), integer(speed, "speed"), integer(member, "member")
    fig, axes = plt.subplots(n, len(models), figsize=(5.5 * len(models), 1.45 * n), squeeze=False, sharex=True)
    for col, (title, modes) in enumerate(models):
        sel = modes.lowest(n, "forward")
        L = sel.system.batch.length[member].item()
        x = torch.linspace(0, L, 300, dtype=torch.float64)  # float32 (the default dtype) ends past L
        u = sel.shaft_deflection(x)[member, speed].cpu()
        for k in range(n):
            ax = axes[k, col]
            uk = u[k]
            phase = uk[uk.abs().argmax()]
            scale = 1.0 / phase  # real, unit peak
            ax.plot(x.numpy(), (uk * scale).real.numpy(), color="tab:blue", lw=1.2)
            ax.axhline(0, color="0.7", lw=0.5)
            # disks on the same (unit-peak) scale as the shaft, so a rigid tilt reads as a tilted line
            _disk_lines(ax, sel, k, member, speed, scale=scale, scale_x=0.04 * L)
            f = sel.shaft_view_hz[member, speed, k].item()
            ax.set_ylim(-1.6, 1.6)
            ax.set_yticks([])
            ax.text(0.01, 0.8, f"({k + 1}) {f:.2f} Hz", transform=ax.transAxes, fontsize=8)
        axes[0, col].set_title(title, fontsize=10)
        axes[-1, col].set_xlabel("x (m)")
    fig.tight_layout()
    return _save(fig, path)


def plot_tune(result, path=None):
    """A tune's before and after Campbell diagrams side by side, with the operating band (grey),
    the band widened by the margin (dashed) and each critical speed (a dot: green if it clears
    its required margin, red if not)."""
    lo, hi = result.operating_rpm
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5), sharey=True)
    for ax, sweep, margins, verdicts, title in zip(
        axes, result.sweeps, (result.margins_before, result.margins_after), result.verdicts, ("before", "after")
    ):
        top = max((abs(m.critical.frequency_hz) for m in margins), default=100.0)
        plot_campbell(sweep, view="shaft", orders=result.orders, window_hz=1.3 * top, ax=ax)
        ax.axvspan(lo, hi, color="0.8", alpha=0.6, zorder=0)
        for m, (ok, required) in zip(margins, verdicts):
            sign = 1.0 if m.critical.whirl == "forward" else -1.0
            ax.plot(m.critical.rpm, sign * m.critical.frequency_hz, "o", color="tab:green" if ok else "tab:red")
            edge = lo * (1 - required) if m.critical.rpm < lo else hi * (1 + required)
            ax.axvline(edge, color="0.4", ls="--", lw=0.6)
        ax.set_title(f"{title}: {sum(ok for ok, _ in verdicts)} of {len(margins)} critical speeds clear the band")
    fig.suptitle(f"{result.start.name or 'rotor'}: {result.message}")
    return _save(fig, path)
