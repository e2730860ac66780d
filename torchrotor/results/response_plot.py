"""Figures of the forced response and the critical speed map, as engineers read them: the Bode
plot (amplitude, log, and phase lag against speed, peaks and their half-power bands marked), the
polar plot of the response phasor, and the undamped critical speed map (log-log)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .plot import _save, plt

if TYPE_CHECKING:
    from .response import UnbalanceResponse
    from .ucs import CriticalSpeedMap


def plot_bode(resp: UnbalanceResponse, path=None, member: int = 0, operating=None):
    """Amplitude (0-peak, um, log) and phase lag (deg) against rpm at every station; each peak
    with its half-power band and AF; the operating range shaded where given."""
    fig, (ax_a, ax_p) = plt.subplots(2, 1, figsize=(7.5, 6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    amp, lag = resp.amplitude_m[member] * 1e6, resp.phase_lag_deg[member]
    for p, name in enumerate(resp.station_names):
        (line,) = ax_a.semilogy(resp.rpm, np.where(amp[:, p] > 0, amp[:, p], np.nan), lw=1.2, label=name)
        ax_p.plot(resp.rpm, lag[:, p], lw=1.0, color=line.get_color())
    for pk in resp.peaks(member):
        ax_a.plot(pk.rpm, pk.amplitude_m * 1e6, "kv", ms=4)
        if np.isfinite(pk.amplification_factor):
            ax_a.annotate(
                f"AF {pk.amplification_factor:.1f}",
                (pk.rpm, pk.amplitude_m * 1e6),
                fontsize=7,
                ha="center",
                va="bottom",
            )
    if operating is not None:
        for ax in (ax_a, ax_p):
            ax.axvspan(*operating, color="0.9", zorder=0)
    ax_a.set_ylabel("amplitude, 0-peak (um)")
    ax_p.set_ylabel("phase lag (deg)")
    ax_p.set_xlabel("spin speed (rpm)")
    ax_a.legend(fontsize=7, ncol=2)
    ax_a.set_title(f"{resp.system.batch.rotors[member].name or 'rotor'}: unbalance response")
    for ax in (ax_a, ax_p):
        ax.grid(alpha=0.3, which="both")
    return _save(fig, path)


def plot_polar(resp: UnbalanceResponse, path=None, member: int = 0):
    """The response phasor of each station in the plane (um), along the sweep, with speed marks."""
    fig, ax = plt.subplots(figsize=(6, 6))
    z = resp.response[member] * 1e6
    for p, name in enumerate(resp.station_names):
        (line,) = ax.plot(z[:, p].real, z[:, p].imag, lw=1.1, label=name)
        marks = np.linspace(0, len(resp.rpm) - 1, 6).round().astype(int)
        ax.plot(z[marks, p].real, z[marks, p].imag, ".", color=line.get_color())
        for s in marks[1:]:
            ax.annotate(f"{resp.rpm[s]:.0f}", (z[s, p].real, z[s, p].imag), fontsize=6)
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("in phase with the reference mark (um)")
    ax.set_ylabel("90 deg ahead (um)")
    ax.legend(fontsize=7)
    ax.set_title("unbalance response, polar (rpm marked)")
    return _save(fig, path)


def plot_ucs(ucs: CriticalSpeedMap, path=None):
    """Critical speeds (rpm) of the lowest modes against the swept bearing stiffness (N/m), log-log,
    with each bearing's actual stiffness and the critical speeds it gives marked."""
    fig, ax = plt.subplots(figsize=(7, 5.5))
    for m in range(ucs.critical_rpm.shape[1]):
        ax.loglog(ucs.stiffness, ucs.critical_rpm[:, m], lw=1.4, label=f"mode {m + 1}")
    for i, k in ucs.bearing_stiffness.items():
        ax.axvline(k, color="k", ls="--", lw=0.8)
        ax.annotate(f"bearing {i}", (k, ax.get_ylim()[0]), rotation=90, fontsize=7, va="bottom", ha="right")
    for i, (rpm, curve) in ucs.bearing_curves.items():
        ax.loglog(curve, rpm, "k--", lw=0.9)
        ax.annotate(f"bearing {i}", (curve[-1], rpm[-1]), fontsize=7, ha="left", va="center")
    for k_at, r in ucs.actual():
        ax.plot(k_at, r, "ko", ms=4)
    if ucs.operating is not None:
        ax.axhspan(*ucs.operating, color="0.9", zorder=0)
    ax.set_xlabel("bearing stiffness (N/m)")
    ax.set_ylabel("undamped critical speed (rpm)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    ax.set_title(f"{ucs.rotor.name or 'rotor'}: undamped critical speed map")
    return _save(fig, path)
