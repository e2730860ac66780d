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

from ..modes.base import OVERDAMPED_ZETA
from ..modes.types import MODE_TYPES
from ..units import hz_to_rpm, rpm_to_hz
from ..validation import floats, integer
from .shape_pairing import PAIR_MAC, pair_by_shape

if TYPE_CHECKING:
    from ..modes.complex import Modes

TYPE_COLORS = {0: "tab:blue", 1: "tab:orange", 2: "tab:green"}


def save_figure(fig, path):
    if path is not None:
        path = Path(path)
        fig.savefig(path, dpi=130, bbox_inches="tight")
        plt.close(fig)
    return fig


def declutter(fig, texts, pad_px: float = 2.0, tries: int = 60) -> None:
    """Move each annotation of `texts` (text placed in offset points), in order, up by the
    overlap until its box meets none placed before it (call once the axes' limits are final)."""
    renderer = fig.canvas.get_renderer()
    placed: list = []
    for t in texts:
        for _ in range(tries):
            box = t.get_window_extent(renderer).padded(pad_px)
            hit = next((p for p in placed if box.overlaps(p)), None)
            if hit is None:
                break
            x, y = t.xyann
            t.xyann = (x, y + (hit.y1 - box.y0 + 1.0) * 72.0 / fig.dpi)
        placed.append(t.get_window_extent(renderer).padded(pad_px))


#: the critical speeds' marks: a verdict's own shape and a colour no legend entry uses
CLEARS = dict(marker="o", color="black", mfc="white", mew=1.4, ms=6, ls="none", zorder=5)
FAILS = dict(marker="s", color="tab:purple", ms=6, ls="none", zorder=5)
EXCITATION = "0.35"  # dark grey: black is the marks'
DISK_VIEW_STYLES = (("-", "disk+: |\u03c9| + \u03a9 (eq. 21)"), ("--", "disk\u2212: ||\u03c9| \u2212 \u03a9|"))


def _branch(ax, rpm, f, types, unstable, mask, ls="-", split_sign=False):
    """One branch: each run of segments of one mode type a line in its colour; a segment with
    an end outside `mask`, or (split_sign) whose ends lie on either side of zero (a branch whose
    whirl flips, stationary form), is not drawn."""
    ok = mask[:-1] & mask[1:]
    if split_sign:
        ok &= np.sign(f[:-1]) == np.sign(f[1:])
    key = np.asarray(types[:-1]).astype(int) * 2 + ok
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    for a, b in zip(starts, np.r_[starts[1:], len(key)]):
        if ok[a]:
            ax.plot(rpm[a : b + 1], f[a : b + 1], color=TYPE_COLORS[int(types[a])], lw=1.3, ls=ls)
    if unstable.any():
        ax.plot(rpm[unstable], f[unstable], "x", color="red", ms=5)


def _overdamped_note(c, window_hz: float, resonant: np.ndarray) -> list:
    """A legend entry saying that the overdamped points in the window are not drawn (none if none are)."""
    from matplotlib.lines import Line2D

    inside = np.abs(c.shaft_view_hz) <= window_hz
    if not (inside & ~resonant).any():
        return []
    return [Line2D([], [], ls="none", label=f"not drawn: modes with zeta >= {OVERDAMPED_ZETA:g} (no resonance)")]


def _excitation(ax, rpm, orders, sign=1.0):
    """The lines f = n x spin of `orders` (dash-dot: dashes are the disk- branches), labelled nX."""
    for i, n in enumerate(orders):
        label = f"excitation {', '.join(f'{o:g}X' for o in orders)}" if i == 0 and sign > 0 else None
        ax.plot(rpm, sign * n * rpm_to_hz(rpm), color=EXCITATION, ls="-.", lw=0.9, label=label)
        ax.annotate(f"{n:g}X", (rpm[-1], sign * n * rpm_to_hz(rpm[-1])), fontsize=7, ha="right", va="bottom")


def _legend(ax, sweeps, extra=(), sources=None):
    """The mode types the `sweeps` have, 'unstable' if any mode of them is, `extra` (handles) and
    every labelled artist of `sources` (default: ax), once each, outside ax on the right (inside,
    it would hide branches)."""
    from matplotlib.lines import Line2D

    present = {int(t) for c in sweeps for t in np.unique(c.mode_type)}
    handles = [
        Line2D([], [], color=TYPE_COLORS[code], label=name) for code, name in MODE_TYPES.items() if code in present
    ]
    if any(c.unstable.any() for c in sweeps):
        handles.append(Line2D([], [], marker="x", ls="none", color="red", label="unstable"))
    handles += list(extra)
    for each in (ax,) if sources is None else sources:
        handles += each.get_legend_handles_labels()[0]
    unique = list({h.get_label(): h for h in reversed(handles)}.values())[::-1]
    ax.legend(handles=unique, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)


def _operating(ax, operating_rpm):
    bounds = floats(operating_rpm, "operating_rpm")
    if len(bounds) != 2 or not 0 <= bounds[0] <= bounds[1]:
        raise ValueError(f"operating_rpm = {operating_rpm!r}: must be (min, max) rpm with 0 <= min <= max")
    lo, hi = bounds
    ax.axvspan(lo, hi, color="0.85", zorder=0, label=f"operating range {lo:g}-{hi:g} rpm")


def signed_hz(c, critical) -> float:
    """A critical speed's frequency with the sign of its branch in the shaft view (forward > 0)."""
    f = np.interp(critical.rpm, c.rpm, c.shaft_view_hz[:, c.branch(critical.branch)])
    return float(np.copysign(critical.frequency_hz, f))


def _criticals(ax, marks, what):
    """Each (rpm, shaft-view Hz, clears) of `marks`: an open black circle where the critical speed
    clears `what`, a purple square where it does not."""
    for ok, style, label in ((True, CLEARS, "clears"), (False, FAILS, "does not clear")):
        pts = [(r, f) for r, f, o in marks if bool(o) == ok]
        if pts:
            r, f = zip(*pts)
            ax.plot(r, f, **style, label=f"critical speed, {label} {what}")


def plot_campbell(
    c,
    view: str = "shaft",
    orders: Sequence[float] = (1.0,),
    window_hz: float | None = None,
    path=None,
    ax=None,
    operating_rpm: Sequence[float] | None = None,
    marks: Sequence[tuple[float, float, bool]] | None = None,
    legend: bool = True,
):
    """Shaft view (Fig. 6: forward above zero, backward below) or disk view (Fig. 7: forward
    and backward panels of eq. 21, disk+ solid, disk- dashed).

    window_hz None: the window framing the crossings with `orders` (Campbell.auto_window_hz).
    operating_rpm (min, max): the band shaded and, in the shaft view, each critical speed marked
    by its API 684 verdict (or `marks`: (rpm, shaft-view Hz, clears) each)."""
    orders = floats(orders, "orders")
    window_hz = c.window(window_hz, orders)
    rpm = c.rpm
    resonant = np.asarray(c.damping_ratio) < OVERDAMPED_ZETA
    hidden = _overdamped_note(c, window_hz, resonant)
    if view == "shaft":
        fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(8.5, 6))
        for k in np.nonzero(c.in_window(window_hz))[0]:
            f = c.shaft_view_hz[:, k]
            shown = (np.abs(f) <= 1.05 * window_hz) & resonant[:, k]
            _branch(ax, rpm, f, c.mode_type[:, k], c.unstable[:, k], shown, split_sign=True)
        _excitation(ax, rpm, orders, +1)
        _excitation(ax, rpm, orders, -1)
        ax.axhline(0, color="0.5", lw=0.6)
        if operating_rpm is not None:
            _operating(ax, operating_rpm)
        if operating_rpm is not None and marks is None:
            api = [
                m
                for m in c.separation_margins(operating_rpm, orders, window_hz)
                if m.critical.damping_ratio < OVERDAMPED_ZETA
            ]
            _criticals(ax, [(m.critical.rpm, signed_hz(c, m.critical), m.ok) for m in api], "its API 684 margin")
        elif marks:
            _criticals(ax, marks, "its required margin")
        ax.set_ylim(-window_hz, window_hz)
        ax.set_xlim(rpm[0], rpm[-1])
        ax.set_ylabel("shaft-view frequency (Hz), forward > 0, backward < 0")
        ax.set_title(f"{c.rotor.name or 'rotor'}: Campbell diagram, shaft view (eq. 18)")
        ax.set_xlabel("spin speed (rpm)")
        ax.grid(alpha=0.3)
        if legend:
            _legend(ax, [c], hidden)
        return save_figure(fig, path)
    if view != "disk":
        raise ValueError(f"view = {view!r}: must be 'shaft' or 'disk'")
    from matplotlib.lines import Line2D

    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5), sharey=True)
    dv = c.disk_view_hz
    same = np.allclose(dv[..., 0], dv[..., 1])  # rigid disks: the disk view is the shaft view
    for ax, sign, name in zip(axes, (1, -1), ("forward", "backward")):
        for k in np.nonzero(c.in_window(window_hz))[0]:
            # the dominant circle's direction: a mixed branch of the stationary form is drawn where it mostly whirls
            if np.sign(np.nanmedian(np.sign(c.shaft_view_hz[:, k]))) != sign:
                continue
            for b, (ls, _) in enumerate(DISK_VIEW_STYLES[: 1 if same else 2]):
                f = dv[:, k, b]
                _branch(ax, rpm, f, c.mode_type[:, k], c.unstable[:, k], (f <= 1.05 * window_hz) & resonant[:, k], ls)
        _excitation(ax, rpm, orders)
        if operating_rpm is not None:
            _operating(ax, operating_rpm)
        ax.set_ylim(0, window_hz)
        ax.set_xlim(rpm[0], rpm[-1])
        ax.set_title(f"{name} precessional modes, disk view (eq. 21)")
        ax.set_xlabel("spin speed (rpm)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("disk-view frequency (Hz)")
    styles = DISK_VIEW_STYLES[:1] if same else DISK_VIEW_STYLES
    _legend(axes[1], [c], [Line2D([], [], color="k", ls=ls, lw=1.0, label=label) for ls, label in styles] + hidden)
    return save_figure(fig, path)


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
        phi1 = sysm.shaft_basis.bending(x_d, 1)[0, :, 0].to(modes.vectors.dtype)
        slope = ((phi1 @ modes.vectors[member, speed, sysm.layout.bending, k]) * scale).real.item()
        plate = (modes.disk_deflection(i, r)[member, speed, k] * scale).real.cpu().numpy()
        for side in (1, -1):  # theta = 0 (+y) and theta = pi (-y)
            axial = side * (plate - r * slope)
            ax.plot(x_d.item() + scale_x * axial, u_d + side * 0.35 * r / b, color="tab:red", lw=1.2)


def _supports(ax, batch, member):
    """Bearings (black triangles on the shaft axis) and disk stations (dotted red lines)."""
    for x in batch.disk_position[member].tolist():
        ax.axvline(x, color="tab:red", ls=":", lw=0.7, alpha=0.7)
    xb = batch.bearing_position[member].cpu().numpy()
    ax.plot(xb, np.zeros_like(xb), "k^", ms=6, clip_on=False, zorder=4)


def plot_mode_shapes(
    models: Sequence[tuple[str, Modes]], n_modes: int = 10, path=None, speed: int = 0, member: int = 0
):
    """The n_modes lowest forward mode shapes of each (title, Modes) side by side (Fig. 8), each row one
    shape: the models' modes paired by the MAC of the shaft deflection (`pair_by_shape`, among the
    2n lowest of each), not by index; a mode without a partner has a row of its own. Bearings and
    disk stations marked on the shaft axis, a legend above."""
    from matplotlib.lines import Line2D

    n_modes, speed, member = integer(n_modes, "n_modes", 1), integer(speed, "speed"), integer(member, "member")
    # partners are looked for among twice as many modes (all there are, if fewer), drawn where one of a row is among
    # its model's n_modes lowest
    pool = n_modes if len(models) == 1 else 2 * n_modes
    sels = [m.lowest(min(pool, max(n_modes, int((m.whirl == 1).sum(-1).min()))), "forward") for _, m in models]
    L = sels[0].system.batch.length[member].item()
    x = torch.linspace(0, L, 300, dtype=torch.float64)  # float32 (the default dtype) ends past L
    shapes, peaks, freqs = [], [], []
    for sel in sels:
        u = sel.shaft_deflection(x)[member, speed].cpu().numpy()  # (n_modes, X)
        peaks.append(u[np.arange(len(u)), np.abs(u).argmax(1)])
        shapes.append(u / peaks[-1][:, None])  # real, unit peak
        freqs.append(sel.shaft_view_hz[member, speed].cpu().numpy())
    rows = [row for row in pair_by_shape(shapes, freqs) if any(e is not None and e[0] < n_modes for e in row)]
    fig, axes = plt.subplots(len(rows), len(models), figsize=(5.5 * len(models), 1.3 * len(rows) + 0.8), squeeze=False)
    for r, row in enumerate(rows):
        for col, entry in enumerate(row):
            ax = axes[r, col]
            ax.set_xlim(-0.02 * L, 1.02 * L)
            ax.set_ylim(-1.6, 1.6)
            ax.set_yticks([])
            if r < len(rows) - 1:
                ax.set_xticklabels([])
            if entry is None:
                what = f"no forward mode of this shape among the {len(shapes[col])} lowest (MAC < {PAIR_MAC:g})"
                ax.text(0.5, 0.5, what, transform=ax.transAxes, ha="center", va="center", fontsize=8, color="0.4")
                continue
            k, alike = entry
            uk, label = shapes[col][k], f"({k + 1}) {freqs[col][k]:.2f} Hz"
            flip = 1.0
            if col and row[0] is not None:  # a partner: its MAC, turned to the reference's sign so the pair reads alike
                flip = -1.0 if np.real(np.vdot(shapes[0][row[0][0]], uk)) < 0 else 1.0
                label += f", MAC {alike:.2f}"
            ax.axhline(0, color="0.7", lw=0.5)
            _supports(ax, sels[col].system.batch, member)
            ax.plot(x.numpy(), (flip * uk).real, color="tab:blue", lw=1.2)
            # disks on the same (unit-peak) scale as the shaft, so a rigid tilt reads as a tilted line
            _disk_lines(ax, sels[col], k, member, speed, scale=complex(flip / peaks[col][k]), scale_x=0.04 * L)
            ax.text(0.01, 0.8, label, transform=ax.transAxes, fontsize=8)
    for col, (title, _) in enumerate(models):
        axes[0, col].set_title(title, fontsize=10)
        axes[-1, col].set_xlabel("x (m)")
    handles = [
        Line2D([], [], color="tab:blue", lw=1.2, label="shaft deflection (unit peak)"),
        Line2D([], [], color="tab:red", lw=1.2, label="disk: axial deflection, exaggerated"),
        Line2D([], [], color="tab:red", ls=":", lw=0.7, label="disk station"),
        Line2D([], [], color="k", marker="^", ls="none", ms=6, label="bearing"),
    ]
    rpm = hz_to_rpm(float(sels[0].spin_hz[member, speed]))
    fig.suptitle(f"forward mode shapes at {rpm:g} rpm, paired by shape (MAC of the shaft deflection)", fontsize=10)
    fig.legend(
        handles=handles, loc="upper center", ncol=4, fontsize=8, bbox_to_anchor=(0.5, 1.0 - 0.45 / fig.get_figheight())
    )
    fig.tight_layout(rect=(0, 0, 1, 1.0 - 0.7 / fig.get_figheight()))
    return save_figure(fig, path)


def plot_tune(result, path=None):
    """A tune's before and after Campbell diagrams side by side, with the operating band (grey),
    the band widened by each critical speed's required margin (dotted) and each critical speed
    (an open black circle if it clears its required margin, a purple square if not: colours no
    mode type or 'unstable' uses)."""
    from matplotlib.lines import Line2D

    lo, hi = result.operating_rpm
    fig, axes = plt.subplots(1, 2, figsize=(14, 5.5), sharey=True)
    for ax, sweep, margins, verdicts, title in zip(
        axes, result.sweeps, (result.margins_before, result.margins_after), result.verdicts, ("before", "after")
    ):
        marks = [(m.critical.rpm, signed_hz(sweep, m.critical), ok) for m, (ok, _) in zip(margins, verdicts)]
        plot_campbell(sweep, "shaft", result.orders, None, ax=ax, operating_rpm=(lo, hi), marks=marks, legend=False)
        edges = {lo * (1 - req) if m.critical.rpm < lo else hi * (1 + req) for m, (_, req) in zip(margins, verdicts)}
        for edge in sorted(edges):
            ax.axvline(edge, color="0.55", ls=":", lw=1.0)
        ax.set_title(f"{title}: {sum(ok for ok, _ in verdicts)} of {len(margins)} critical speeds clear the band")
    axes[1].set_ylabel("")  # the axes share it
    edge = Line2D([], [], color="0.55", ls=":", lw=1.0, label="band widened by a critical speed's required margin")
    _legend(axes[1], result.sweeps, [edge], sources=list(axes))
    fig.suptitle(f"{result.start.name or 'rotor'}: {result.message}")
    return save_figure(fig, path)
