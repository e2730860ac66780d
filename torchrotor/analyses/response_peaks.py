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

import bisect
import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np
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


def _walk(amp, s: int, thr: float, step: int) -> int | None:
    """From the sweep's peak at index s (step -1 left, +1 right): the index of the first speed
    where the amplitude is down to thr, -1 or len(amp) if the sweep ends first, None if the curve
    rises above the peak first (a ripple, not a resonance)."""
    i = s + step
    while 0 <= i < len(amp) and amp[i] > thr:
        if amp[i] > amp[s]:
            return None
        i += step
    return i


def _side(amp, rpm, s: int, thr: float, step: int, f, lo_hi) -> float | None:
    """The half-power speed on one side of the peak at sweep index s (step -1 left, +1 right):
    NaN if the sweep ends first, None if the curve rises above the peak first (a ripple)."""
    i = _walk(amp, s, thr, step)
    if i is None:
        return None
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


#: the refined sweep holds at least this many intervals across each resonance's half-power band
#: (the drawn peak then within ~0.1 % of the true one) and across its flank, down to FLANK of the
#: peak (the polar loop drawn smoothly); a band with fewer than 2/3 of them is refined
BAND_INTERVALS = 40
FLANK = 0.25
ROUNDS = 5


def _brackets(rpm: np.ndarray, amp: np.ndarray) -> list[tuple[int, int, int]]:
    """(i, j, intervals) per resonance peak of one station's amplitude on a sweep and per level
    (half-power, FLANK): the sweep's speeds rpm[i] < rpm[j] just outside where the amplitude
    exceeds the level x the sweep's peak (they bracket the true band: the true peak is no lower),
    at the sweep's ends where it ends first; ripples and humps falling on neither side skipped."""
    out = []
    for s in map(int, np.flatnonzero((amp[1:-1] > amp[:-2]) & (amp[1:-1] >= amp[2:])) + 1):
        for level in (HALF_POWER, FLANK):
            i, j = _walk(amp, s, level * amp[s], -1), _walk(amp, s, level * amp[s], +1)
            if i is None or j is None or (i < 0 and j >= len(amp)):
                break
            i, j = max(i, 0), min(j, len(amp) - 1)
            out.append((i, j, j - i))
    return out


def _new_speeds(rpm: np.ndarray, spans: list[tuple[float, float, float]]) -> np.ndarray:
    """Speeds spaced h over each span (a, b, h), finest first, each kept only where no speed of
    the sweep or already kept lies within h / 2."""
    taken = sorted(rpm.tolist())
    new = []
    for a, b, h in sorted(spans, key=lambda span: span[2]):
        for r in np.linspace(a, b, int(math.ceil((b - a) / h)) + 1)[1:-1]:
            k = bisect.bisect_left(taken, r)
            if (
                min(abs(r - taken[k - 1]) if k else math.inf, abs(taken[k] - r) if k < len(taken) else math.inf)
                >= h / 2
            ):
                taken.insert(k, float(r))
                new.append(float(r))
    return np.array(sorted(new))


def refine_sweep(solve, rpm: np.ndarray, xy: np.ndarray, amplitude) -> tuple[np.ndarray, np.ndarray]:
    """The sweep rpm (S,), phasors xy (B, S, P, 2) with speeds added through every resonance
    (`_brackets` of each member's and station's amplitude(xy) (B, S, P)), solve(rpm) (B, s, P, 2)
    re-solving there, until each bracket holds 2/3 of BAND_INTERVALS (at most ROUNDS rounds)."""
    for _ in range(ROUNDS):
        amp = amplitude(xy)
        spans = [
            (rpm[i], rpm[j], (rpm[j] - rpm[i]) / BAND_INTERVALS)
            for b in range(amp.shape[0])
            for p in range(amp.shape[2])
            for i, j, n in _brackets(rpm, amp[b, :, p])
            if n < 2 * BAND_INTERVALS // 3
        ]
        new = _new_speeds(rpm, spans)
        if new.size == 0:
            break
        order = np.argsort(np.concatenate([rpm, new]), kind="stable")
        rpm = np.concatenate([rpm, new])[order]
        xy = np.concatenate([xy, solve(new)], axis=1)[:, order]
    return rpm, xy


def resonances(peaks: list[ResponsePeak]) -> list[list[ResponsePeak]]:
    """The peaks grouped by resonance: a peak joins the group before it (by speed) where it lies in
    that group's half-power band (or, the band open, within 1 % of its speed); each group's
    largest peak first."""
    groups: list[list[ResponsePeak]] = []
    for pk in sorted(peaks, key=lambda pk: pk.rpm):
        if groups:
            top = max(groups[-1], key=lambda q: q.amplitude_m)
            lo, hi = top.rpm_half_power
            lo, hi = (top.rpm * 0.99 if math.isnan(lo) else lo), (top.rpm * 1.01 if math.isnan(hi) else hi)
            if lo <= pk.rpm <= hi:
                groups[-1].append(pk)
                continue
        groups.append([pk])
    return [sorted(g, key=lambda q: -q.amplitude_m) for g in groups]


def peak_margins(peaks: list[ResponsePeak], operating_rpm: tuple[float, float]) -> list[Margin | None]:
    """API 684's separation margin of each peak from the operating range (lo, hi) rpm, by its
    half-power AF (None where the AF is undefined: a half-power point outside the sweep)."""
    lo, hi = operating_rpm
    return [None if math.isnan(pk.amplification_factor) else api684_margin(pk, lo, hi) for pk in peaks]


def peak_rows(peaks: list[ResponsePeak], operating_rpm: tuple[float, float] | None = None) -> list[dict]:
    """One plain dict per peak, with its margin where an operating range is given."""
    rows = [pk.as_dict() for pk in peaks]
    if operating_rpm is not None:
        for row, m in zip(rows, peak_margins(peaks, operating_rpm)):
            row.update(
                margin_percent=None if m is None else m.margin_percent,
                required_percent=None if m is None else m.required_percent,
                inside_operating_range=None if m is None else m.inside_range,
                ok=None if m is None else m.ok,
            )
    return rows
