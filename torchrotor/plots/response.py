"""Figures of the forced response and the critical speed map, as engineers read them: the Bode
plot (amplitude, log, and phase lag against speed, peaks and their half-power bands marked), the
polar plot of the response phasor, and the undamped critical speed map (log-log)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .figures import declutter, plt, save_figure

if TYPE_CHECKING:
    from ..analyses.response import UnbalanceResponse
    from ..analyses.ucs import CriticalSpeedMap


def _af_label(group) -> str | None:
    """One resonance's AF label: its stations' AF, or their range where they differ by > 10 %."""
    afs = sorted(pk.amplification_factor for pk in group if np.isfinite(pk.amplification_factor))
    if not afs:
        return None
    return f"AF {afs[0]:.0f}" if afs[-1] <= 1.1 * afs[0] else f"AF {afs[0]:.0f}-{afs[-1]:.0f}"


def plot_bode(resp: UnbalanceResponse, path=None, member: int = 0, operating_rpm=None):
    """Amplitude (0-peak, um, log) and phase lag (deg) against rpm at every station, on the sweep
    refined through every resonance (`resp.refined`); each peak marked, each resonance labelled
    once with its AF (its stations' range), labels kept apart; the operating range shaded where given."""
    from ..analyses.response_peaks import resonances

    fig, (ax_a, ax_p) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    shown = resp.refined(member)
    amp, lag = shown.amplitude_m[member] * 1e6, shown.phase_lag_deg[member]
    for p, name in enumerate(resp.station_names):
        (line,) = ax_a.semilogy(shown.rpm, np.where(amp[:, p] > 0, amp[:, p], np.nan), lw=1.2, label=name)
        ax_p.plot(shown.rpm, lag[:, p], lw=1.0, color=line.get_color())
    peaks = resp.peaks(member)
    if peaks:
        ax_a.plot([pk.rpm for pk in peaks], [pk.amplitude_m * 1e6 for pk in peaks], "kv", ms=4, label="peak")
    if operating_rpm is not None:
        for ax in (ax_a, ax_p):
            ax.axvspan(*operating_rpm, color="0.88", zorder=0, label="operating range" if ax is ax_a else None)
    top = np.nanmax(np.where(amp > 0, amp, np.nan)) if (amp > 0).any() else 1.0
    ax_a.set_ylim(top * 1e-4, top * 20)  # four decades below the highest peak; room above it for its label
    ax_a.set_xlim(shown.rpm[0], shown.rpm[-1])
    ax_a.set_ylabel("amplitude, 0-peak (um)")
    ax_p.set_ylabel("phase lag (deg)")
    ax_p.set_xlabel("spin speed (rpm)")
    ax_a.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax_a.set_title(f"{resp.system.batch.rotors[member].name or 'rotor'}: unbalance response")
    for ax in (ax_a, ax_p):
        ax.grid(alpha=0.3, which="both")
    labels = []
    for group in resonances(peaks):
        text = _af_label(group)
        if text is not None:
            pk = group[0]
            labels.append(
                ax_a.annotate(
                    text,
                    (pk.rpm, pk.amplitude_m * 1e6),
                    xytext=(0, 4),
                    textcoords="offset points",
                    fontsize=7,
                    ha="center",
                    va="bottom",
                    annotation_clip=False,
                )
            )
    declutter(fig, labels)
    return save_figure(fig, path)


def _nice_speeds(rpm: np.ndarray) -> np.ndarray:
    """About six round speeds within the sweep (rpm)."""
    from matplotlib.ticker import MaxNLocator

    ticks = MaxNLocator(6).tick_values(rpm[0], rpm[-1])
    return ticks[(ticks > rpm[0]) & (ticks <= rpm[-1])]


def plot_polar(resp: UnbalanceResponse, path=None, member: int = 0):
    """The response phasor of each station in the plane (um) along the sweep refined through every
    resonance (`resp.refined`: smooth loops), dots at round speeds; each resonance's speed written
    at its largest loop's peak and the round speeds along the largest station's curve, where it is
    clear of the origin, labels kept apart."""
    from ..analyses.response_peaks import resonances

    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    shown = resp.refined(member)
    rpm, z = shown.rpm, shown.response[member] * 1e6
    marks = np.unique([np.abs(rpm - r).argmin() for r in _nice_speeds(rpm)])
    for p, name in enumerate(resp.station_names):
        (line,) = ax.plot(z[:, p].real, z[:, p].imag, lw=1.1, label=name)
        ax.plot(z[marks, p].real, z[marks, p].imag, ".", ms=4, color=line.get_color())
    big = int(np.abs(z).max(0).argmax()) if z.size else 0
    reach = np.abs(z).max() if z.size else 1.0
    labels = []
    for s in marks:
        if abs(z[s, big]) > 0.1 * reach:
            labels.append(
                ax.annotate(
                    f"{rpm[s]:.0f}",
                    (z[s, big].real, z[s, big].imag),
                    xytext=(3, 3),
                    textcoords="offset points",
                    fontsize=6,
                    color="0.3",
                )
            )
    names = list(resp.station_names)
    for group in resonances(resp.peaks(member)):
        pk = group[0]
        if pk.amplitude_m * 1e6 > 0.05 * reach:
            w = z[np.abs(rpm - pk.rpm).argmin(), names.index(pk.station)]  # the sweep's point at the peak
            ax.plot(w.real, w.imag, "kv", ms=4)
            labels.append(
                ax.annotate(
                    f"peak {pk.rpm:.0f} rpm", (w.real, w.imag), xytext=(4, -10), textcoords="offset points", fontsize=7
                )
            )
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("in phase with the reference mark (um)")
    ax.set_ylabel("90 deg ahead, in the direction of rotation (um)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.set_title(f"{resp.system.batch.rotors[member].name or 'rotor'}: unbalance response, polar (rpm marked)")
    fig.canvas.draw()  # the equal aspect fixes the limits on drawing: place the labels after it
    declutter(fig, labels)
    return save_figure(fig, path)


def _bearing_groups(ucs: CriticalSpeedMap) -> dict[float, list[int]]:
    """The swept bearings of constant stiffness by their stiffness: one line and label each."""
    groups: dict[float, list[int]] = {}
    for i, k in ucs.bearing_stiffness.items():
        groups.setdefault(k, []).append(i)
    return groups


def plot_ucs(ucs: CriticalSpeedMap, path=None):
    """Critical speeds (rpm) of the lowest modes against the swept bearing stiffness (N/m), log-log,
    with each bearing's actual stiffness (one line and label per stiffness, labels kept apart)
    and the critical speeds it gives marked."""
    from matplotlib.ticker import ScalarFormatter

    fig, ax = plt.subplots(figsize=(8, 5.5))
    for m in range(ucs.critical_rpm.shape[1]):
        ax.loglog(ucs.stiffness, ucs.critical_rpm[:, m], lw=1.4, label=f"mode {m + 1}")
    for rpm, curve in ucs.bearing_curves.values():
        ax.loglog(curve, rpm, "k--", lw=0.9)
    points = ucs.actual()
    if points:
        ax.plot(*zip(*points), "ko", ms=4, label="at the bearings' stiffness")
    if ucs.operating_rpm is not None:
        ax.axhspan(*ucs.operating_rpm, color="0.9", zorder=0, label="operating range")
    ax.set_xlabel("bearing stiffness (N/m)")
    ax.set_ylabel("undamped critical speed (rpm)")
    ax.yaxis.set_major_formatter(ScalarFormatter())
    ax.yaxis.set_minor_formatter(ScalarFormatter())
    ax.tick_params(axis="y", which="minor", labelsize=7)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(f"{ucs.rotor.name or 'rotor'}: undamped critical speed map")
    labels = []
    bottom = ax.get_ylim()[0]
    for k, ids in _bearing_groups(ucs).items():
        ax.axvline(k, color="k", ls="--", lw=0.8)
        name = f"bearing{'s' if len(ids) > 1 else ''} {', '.join(map(str, ids))}: {k:.3g} N/m"
        labels.append(
            ax.annotate(
                name,
                (k, bottom),
                xytext=(-2, 3),
                textcoords="offset points",
                rotation=90,
                fontsize=7,
                va="bottom",
                ha="right",
            )
        )
    for i, (rpm, curve) in ucs.bearing_curves.items():
        labels.append(
            ax.annotate(
                f"bearing {i}",
                (curve[-1], rpm[-1]),
                xytext=(3, 0),
                textcoords="offset points",
                fontsize=7,
                ha="left",
                va="center",
            )
        )
    declutter(fig, labels)
    return save_figure(fig, path)
