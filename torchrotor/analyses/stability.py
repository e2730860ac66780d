"""API 617's Level I stability analysis: the first forward mode's logarithmic decrement against an
applied cross-coupled stiffness, the anticipated cross-coupling Q_A of the stages, the
cross-coupling Q_0 that brings the decrement to zero, and the screening criteria.

The cross-coupling is a pure cross-coupled stiffness, k_xy = Q, k_yx = -Q (no direct stiffness,
no damping): in eq. (17) a bearing with k = 0 and k_cross = Q, whose force -(k - j k_x) U drives
forward whirl.  It acts at the stages, each its share q_i / Q_A of the total (API 617 places
each stage's q_i at it), or where `at` says (default for a rotor without stages and on two
bearings: midspan between them).  The rotor with a bearing of no coefficients at each station
is assembled once (each station a knot of its mesh); the cross-coupling Q adds Q times its unit
matrix to K0 and nothing else (a cross-coupling adds nothing to the undamped reference
problem), so each point of the curve, and each step of Q_0's root-finding, is one eigenvalue
solve on those matrices.

API 617 (Level I screening): a Level II analysis is required where Q_0 / Q_A < 2 or where the log
decrement at Q_A is below 0.1; the third criterion (2 <= Q_0 / Q_A < 10 inside region B of the
standard's figure of the critical speed ratio against the average gas density) needs that figure
and is not checked here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from scipy.optimize import brentq

from ..assembly import SystemMatrices, on_supports
from ..model import Bearing, Rotor
from ..modes.base import OVERDAMPED_ZETA
from ..reports.tables import write_csv
from ..units import rpm_to_rad_s
from ..validation import bounded, integer, real_values
from .discretise import discretise
from .journals import resolved
from .modal import solve_form

#: API 617's Level I screening limits
MIN_LOG_DECREMENT = 0.1
MIN_Q0_RATIO = 2.0
#: the lowest modes of either whirl among which the first forward one is found
MODES = 12


@dataclass(frozen=True)
class Level1Stability:
    """The curve, Q_A, Q_0 and the verdict of one rotor at one speed."""

    rotor_name: str
    rpm: float
    stations_m: tuple[float, ...]  #: where the cross-coupling acts
    shares: tuple[float, ...]  #: the share of Q at each station (sum 1)
    q_n_per_m: np.ndarray  #: (P,) the applied cross-coupling, increasing, from 0
    log_decrement: np.ndarray  #: (P,) the first forward mode's
    frequency_hz: np.ndarray  #: (P,) its damped natural frequency
    qa_n_per_m: float | None  #: API 617's anticipated cross-coupling (None: no stages and none given)
    q0_n_per_m: float | None  #: where the decrement reaches zero (None: not within the sweep)
    log_decrement_at_qa: float | None
    checks: dict = field(default_factory=dict)  #: criterion -> (value, limit, passes)

    @property
    def passes(self) -> bool | None:
        """True where every checked criterion passes (Level II not required), None without Q_A."""
        return None if not self.checks else all(ok for _, _, ok in self.checks.values())

    def rows(self) -> list[dict]:
        return [
            dict(q_n_per_m=float(q), log_decrement=float(d), frequency_hz=float(f))
            for q, d, f in zip(self.q_n_per_m, self.log_decrement, self.frequency_hz)
        ]

    def write_csv(self, path) -> Path:
        """The curve: q_n_per_m, log_decrement, frequency_hz per row."""
        return write_csv(Path(path), self.rows())

    def plot(self, path=None):
        from ..plots.stability import plot_level1

        return plot_level1(self, path)

    def to_dict(self) -> dict:
        return {
            "rotor": self.rotor_name,
            "rpm": self.rpm,
            "stations_m": list(self.stations_m),
            "shares": list(self.shares),
            "qa_n_per_m": self.qa_n_per_m,
            "q0_n_per_m": self.q0_n_per_m,
            "log_decrement_at_qa": self.log_decrement_at_qa,
            "checks": {k: {"value": v, "limit": lim, "passes": ok} for k, (v, lim, ok) in self.checks.items()},
            "passes": self.passes,
            "curve": self.rows(),
        }


def anticipated_cross_coupling(rotor: Rotor, rpm: float) -> tuple[float, tuple[float, ...], tuple[float, ...]]:
    """(Q_A N/m, stations, shares) of the rotor's stages at the rated speed rpm (Q_A 0 without stages)."""
    speed = rpm_to_rad_s(bounded(rpm, "rpm", 0.0, strict=True))
    q = [s.anticipated_cross_coupling(speed) for s in rotor.stages]
    total = float(sum(q))
    return total, tuple(s.position for s in rotor.stages), tuple(v / total for v in q) if total else ()


def _stations(rotor: Rotor, at) -> tuple[tuple[float, ...], tuple[float, ...]]:
    if at is not None:
        xs = tuple(float(x) for x in real_values(at, "at").reshape(-1).tolist())
        for x in xs:
            if not (math.isfinite(x) and 0.0 <= x <= rotor.length):
                raise ValueError(f"at = {x!r} m: off the shaft, which spans [0, {rotor.length:g}] m")
        if not xs:
            raise ValueError("at = []: give at least one station (m)")
        return xs, tuple(1.0 / len(xs) for _ in xs)
    if len(rotor.bearings) != 2:
        raise ValueError(
            f"at = None: this rotor has no [[stages]] and {len(rotor.bearings)} bearings; midspan is defined"
            " between two: give the stations, at=[x, ...] (m)"
        )
    a, b = sorted(bg.position for bg in rotor.bearings)
    return ((a + b) / 2,), (1.0,)


def _with_cross_coupling(rotor: Rotor, stations, shares, q: float) -> Rotor:
    extra = tuple(Bearing(position=x, k=0.0, k_cross=q * w) for x, w in zip(stations, shares))
    return rotor.replace(bearings=(*rotor.bearings, *extra))


def cross_coupled_systems(rotor: Rotor, stations, shares) -> Callable[[float], SystemMatrices]:
    """Q -> eq. (17) of the rotor with the cross-coupling Q at the stations, assembled once: the
    rotor with a bearing of no coefficients at each station (a knot of its mesh), and K0 plus Q
    times the unit cross-coupling, -j sum_i share_i a_i a_i^T (assembly: a bearing adds
    k - j k_cross on its a_b a_b^T).  Nothing else of eq. (17) depends on Q."""
    base = discretise(_with_cross_coupling(rotor, stations, shares, 0.0))
    extra = base.bearings.units[:, len(rotor.bearings) :].to(torch.complex128)  # (1, n_stations, S, S)
    w = torch.tensor(shares, dtype=torch.complex128, device=extra.device)
    unit = on_supports(base.layout, -1j * torch.einsum("k,bkij->bij", w, extra))
    return lambda q: base.with_matrices(stiffness=base.stiffness + q * unit)


def _first_forward(systems: Sequence[SystemMatrices], rpm: float) -> tuple[np.ndarray, np.ndarray]:
    """(log decrement, frequency Hz) (B,) of each system's first forward mode: the lowest whose
    orbit whirls mostly forward (shaft view > 0) and that oscillates (damping ratio below
    OVERDAMPED_ZETA), as API 617's practice and ROSS's run_level1 read it (a higher, lightly
    damped shaft mode far above the running speed is not the question).  One solve per system,
    each an eigenvalue problem on the matrices given."""
    dec, hz = np.empty(len(systems)), np.empty(len(systems))
    for i, system in enumerate(systems):
        modes = solve_form(system, rpm=[rpm]).lowest(MODES)
        f = modes.shaft_view_hz[0, 0].numpy()
        oscillating = modes.damping_ratio[0, 0].numpy() < OVERDAMPED_ZETA
        forward = np.where((f > 0) & oscillating, f, np.inf)
        pick = int(np.argmin(forward))
        if not np.isfinite(forward[pick]):
            raise ValueError(f"rpm = {rpm:g}: no forward mode among the {MODES} lowest")
        dec[i], hz[i] = float(modes.log_decrement[0, 0, pick]), float(f[pick])
    return dec, hz


def level1_stability(
    rotor: Rotor,
    rpm: float,
    at: Sequence[float] | None = None,
    qa_n_per_m: float | None = None,
    up_to: float = 10.0,
    points: int = 21,
) -> Level1Stability:
    """API 617's Level I analysis of `rotor` at its rated speed rpm (module docstring): the least
    damped mode's log decrement for a cross-coupling Q from 0 to `up_to` x Q_A at `points`
    values, Q_A among them, and Q_0 refined.  Q_A: the stages' (rotor.stages), unless
    qa_n_per_m (N/m) is given; the stations: the stages, or `at` (m), or midspan between two
    bearings.  Anisotropic supports (journal bearings included) are solved in the stationary form."""
    if not isinstance(rotor, Rotor):
        raise ValueError(f"rotor = {rotor!r}: give one torchrotor.Rotor")
    rotor = resolved(rotor)  # journal bearings tabulated once, not for every Q
    rpm = bounded(rpm, "rpm", 0.0, strict=True)
    points = integer(points, "points", minimum=3)
    up_to = bounded(up_to, "up_to", 1.0, strict=True)
    qa, stations, shares = anticipated_cross_coupling(rotor, rpm)
    if qa_n_per_m is not None:
        qa = bounded(qa_n_per_m, "qa_n_per_m", 0.0, strict=True)
    if at is not None or not rotor.stages:
        stations, shares = _stations(rotor, at)
    if not qa:
        raise ValueError(
            "qa_n_per_m = None: this rotor has no [[stages]] to compute API 617's Q_A from; give their data in"
            " the rotor file or the anticipated cross-coupling itself, qa_n_per_m (N/m)"
        )
    q = np.unique(np.concatenate([np.linspace(0.0, up_to * qa, points), [qa]]))
    with_q = cross_coupled_systems(rotor, stations, shares)
    dec, hz = _first_forward([with_q(float(v)) for v in q], rpm)
    q0 = _zero_crossing(with_q, rpm, q, dec)
    at_qa = float(dec[np.searchsorted(q, qa)])
    checks = {
        "log_decrement_at_qa": (at_qa, MIN_LOG_DECREMENT, at_qa >= MIN_LOG_DECREMENT),
        "q0_over_qa": (float("inf") if q0 is None else q0 / qa, MIN_Q0_RATIO, q0 is None or q0 / qa >= MIN_Q0_RATIO),
    }
    return Level1Stability(rotor.name or "rotor", rpm, stations, shares, q, dec, hz, qa, q0, at_qa, checks)


def _zero_crossing(with_q, rpm, q, dec) -> float | None:
    """Q_0: where the first forward mode's decrement crosses zero, refined by brentq on solves
    (0 where the rotor is already unstable without cross-coupling; None: stable over the sweep)."""
    if dec[0] <= 0:
        return 0.0
    below = np.nonzero(dec <= 0)[0]
    if not len(below):
        return None
    i = int(below[0])

    def decrement(v: float) -> float:
        return float(_first_forward([with_q(v)], rpm)[0][0])

    return float(brentq(decrement, float(q[i - 1]), float(q[i]), xtol=1e-12 * q[-1], rtol=1e-12))
