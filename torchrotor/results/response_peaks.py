"""The peaks of an unbalance response, their amplification factors by the half-power method and
their API 684 separation margins.

API 684's amplification factor of a peak at N_c is AF = N_c / (N_2 - N_1), N_1 < N_c < N_2 the
speeds where the amplitude is the peak's 1/sqrt(2) (the half-power points).  For an isolated,
lightly damped mode it equals 1 / (2 zeta) to first order in zeta (tested).  A peak is a local
maximum of a station's amplitude on the sweep, refined by re-solving (bounded Brent on the
amplitude), and its half-power points by root-finding between the sweep's points; a peak whose
amplitude never falls to 1/sqrt(2) of it on either side before the curve rises higher again
(a ripple, not a resonance) is not reported.  Where one half-power point lies outside the
sweep, the AF is NaN (sweep further).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

from scipy.optimize import brentq, minimize_scalar

from .critical_speeds import Margin, api684_margin

if TYPE_CHECKING:
    from .response import UnbalanceResponse

HALF_POWER = 1 / math.sqrt(2)


@dataclass
class ResponsePeak:
    """One resonance peak of one station's amplitude."""

    station: str
    x_m: float
    rpm: float  #: the peak's speed N_c, refined
    amplitude_m: float  #: 0-peak amplitude there, m
    rpm_half_power: tuple[float, float]  #: N_1, N_2 (NaN where outside the sweep)
    amplification_factor: float  #: N_c / (N_2 - N_1), NaN where a half-power point is outside the sweep

    def as_dict(self) -> dict:
        d = asdict(self)
        d["rpm_half_power"] = list(self.rpm_half_power)
        return d


def _side(amp, rpm, s: int, thr: float, step: int, f, lo_hi) -> float | None:
    """The half-power speed on one side of the peak at sweep index s (step -1 left, +1 right):
    NaN if the sweep ends first, None if the curve rises above the peak first (a ripple)."""
    i = s + step
    while 0 <= i < len(rpm) and amp[i] > thr:
        if amp[i] > amp[s]:
            return None
        i += step
    if not 0 <= i < len(rpm):
        return math.nan
    a, b = sorted((rpm[i], lo_hi))
    return float(brentq(lambda r: f(r) - thr, a, b, xtol=1e-9 * max(1.0, b)))


def find_peaks(resp: UnbalanceResponse, member: int = 0) -> list[ResponsePeak]:
    """Every resonance peak of every station of `member`, by station then speed."""
    peaks = []
    rpm = resp.rpm
    for p, (x, name) in enumerate(zip(resp.stations_m, resp.station_names)):
        amp = resp.amplitude_m[member, :, p]

        def f(r: float, p: int = p) -> float:
            return float(resp.solver.amplitude(r, member)[p])

        for s in range(1, len(rpm) - 1):
            if not (amp[s - 1] < amp[s] >= amp[s + 1]):
                continue
            best = minimize_scalar(
                lambda r: -f(r), bounds=(rpm[s - 1], rpm[s + 1]), method="bounded", options={"xatol": 1e-7 * rpm[s]}
            )
            nc, top = float(best.x), -float(best.fun)
            if top < amp[s]:  # the bounded search stopped short: keep the sweep's point
                nc, top = float(rpm[s]), float(amp[s])
            thr = HALF_POWER * top
            n1 = _side(amp, rpm, s, thr, -1, f, nc)
            n2 = _side(amp, rpm, s, thr, +1, f, nc)
            if n1 is None or n2 is None or (math.isnan(n1) and math.isnan(n2)):
                continue
            af = nc / (n2 - n1) if not (math.isnan(n1) or math.isnan(n2)) else math.nan
            peaks.append(ResponsePeak(name, float(x), nc, top, (n1, n2), af))
    return peaks


def peak_margins(peaks: list[ResponsePeak], operating: tuple[float, float]) -> list[Margin | None]:
    """API 684's separation margin of each peak from the operating range (lo, hi) rpm, by its
    half-power AF (None where the AF is undefined: a half-power point outside the sweep)."""
    lo, hi = operating
    return [None if math.isnan(pk.amplification_factor) else api684_margin(pk, lo, hi) for pk in peaks]


def peak_rows(peaks: list[ResponsePeak], operating: tuple[float, float] | None = None) -> list[dict]:
    """One plain dict per peak, with its margin where an operating range is given."""
    rows = [pk.as_dict() for pk in peaks]
    if operating is not None:
        for row, m in zip(rows, peak_margins(peaks, operating)):
            row.update(
                margin_percent=None if m is None else m.margin_percent,
                required_percent=None if m is None else m.required_percent,
                inside_operating_range=None if m is None else m.inside_range,
                ok=None if m is None else m.ok,
            )
    return rows
