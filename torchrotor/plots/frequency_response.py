"""The receptance's Bode plot: magnitude (m/N, log) and phase lag (deg) against the force's
frequency, forward and backward (and x, y for anisotropic supports), the spin's 1X marked."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..units import rpm_to_hz
from .figures import plt, save_figure

if TYPE_CHECKING:
    from ..analyses.frequency_response import FrequencyResponse


def plot_frf(frf: FrequencyResponse, path=None, member: int = 0, response: int = 0, force: int = 0):
    """One (response, force) pair of one member (analyses/frequency_response.FrequencyResponse.plot)."""
    fig, (ax_a, ax_p) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    hz = frf.frequencies_hz
    H = frf.receptance[member, :, response, force]
    curves = [("forward  H_ff", frf.forward[member, :, response, force], "-")]
    curves.append(("backward  H_bb", frf.backward[member, :, response, force], "-"))
    if frf.form == "stationary":
        curves += [("x  H_vv", H[:, 0, 0], "--"), ("y  H_ww", H[:, 1, 1], "--")]
        curves.append(("forward to backward  H_bf", frf.forward_to_backward[member, :, response, force], ":"))
    for label, h, style in curves:
        (line,) = ax_a.semilogy(hz, np.where(np.abs(h) > 0, np.abs(h), np.nan), style, lw=1.2, label=label)
        ax_p.plot(hz, -np.degrees(np.unwrap(np.angle(h))), style, lw=1.0, color=line.get_color())
    spin_hz = rpm_to_hz(frf.rpm)
    if hz[0] <= spin_hz <= hz[-1]:
        for ax in (ax_a, ax_p):
            ax.axvline(spin_hz, color="0.4", ls=":", lw=1.0, label="1X (spin)" if ax is ax_a else None)
    ax_a.set_xlim(hz[0], hz[-1])
    ax_a.set_ylabel("receptance (m/N)")
    ax_p.set_ylabel("phase lag (deg)")
    ax_p.set_xlabel("force frequency, stationary frame (Hz)")
    name = frf.rotor_names[member] if frf.rotor_names else "rotor"
    ax_a.set_title(
        f"{name or 'rotor'} at {frf.rpm:g} rpm: response at x = {frf.response_at_m[response]:g} m"
        f" to a force at x = {frf.force_at_m[force]:g} m"
    )
    ax_a.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    for ax in (ax_a, ax_p):
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return save_figure(fig, path)
