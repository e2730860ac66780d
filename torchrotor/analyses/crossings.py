"""Where a tracked Campbell branch crosses an excitation line f = order * rpm / 60, refined.

A crossing is bracketed by two sweep points.  Its first estimate is the root of the cubic
through the branch's values at the four sweep points around the bracket (no solve); then every
crossing of the sweep is refined together by Newton's iteration with the cubic's slope
(scipy.optimize.newton on an array: one batched re-solve of all crossings' current speeds per
iteration, two or three iterations), the branch picked at the first re-solve by its shape (MAC against the bracket's
start) and the predicted frequency, at the later ones by its frequency alone where that is
unambiguous (eigenvalues without vectors: about half the eig's time).  A crossing that leaves
its bracket or does not converge falls back to Brent's method on its bracket alone
(scipy.optimize.brentq), so the answer is the same root.  Every re-solve is the sweep's own
(Campbell.resolve: its system, reduction and form, built once, kept on them).
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import brentq, newton

from ..modes.base import DAMPING_ROUND_OFF
from ..units import rpm_to_hz
from .tracking import mac

if TYPE_CHECKING:
    from .campbell import Campbell

#: a re-solve follows a branch by its frequency alone when the next mode is this many times farther
FOLLOW_RATIO = 1e3
#: the root's tolerance in rpm: absolute and relative (1e-12 x 3000 rpm is 3e-9 rpm)
XTOL_RPM, RTOL = 1e-9, 1e-12


def refine_crossings(sweep: Campbell, brackets: list[tuple[int, int, float]]) -> list[float]:
    """The speeds (rpm) at which branch k crosses the line of `order` between sweep points s
    and s + 1, for each (k, s, order) of `brackets`."""
    if not brackets:
        return []
    ks, ss, orders = (np.array(v) for v in zip(*brackets))
    rpm, f = sweep.rpm, np.abs(sweep.shaft_view_hz)
    g = f[:, ks] - orders * rpm_to_hz(rpm[:, None])  # (S, n): each crossing's function on the sweep
    lo, hi = rpm[ss], rpm[ss + 1]
    guess, slope = np.array([_interpolated_root(rpm, g[:, i], int(s)) for i, s in enumerate(ss)]).T
    branch = _Branch(sweep, ks, ss, orders)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # unconverged members are handled below
        # Newton's iteration with the interpolant's slope at its root (a chord method): each
        # step gains the digits the slope has, four to six, so two to three re-solves
        try:
            root, converged, _ = newton(
                branch, guess, fprime=lambda x: slope, tol=XTOL_RPM, rtol=RTOL, maxiter=12, full_output=True
            )
        except RuntimeError:  # scipy flags some failing members, but raises when all of them fail
            root, converged = guess, np.zeros(len(guess), dtype=bool)
    out = []
    for i in range(len(brackets)):
        if bool(converged[i]) and lo[i] <= root[i] <= hi[i]:
            out.append(float(root[i]))
        else:  # safeguard: the bracketed method on this crossing alone
            out.append(branch.bracketed(i))
    return out


def _interpolated_root(rpm: np.ndarray, g: np.ndarray, s: int) -> tuple[float, float]:
    """(root, slope d g / d rpm there) in [rpm[s], rpm[s+1]] of the cubic through g at the (up
    to) four sweep points around that bracket; of the straight line where the cubic has none."""
    a, b = rpm[s], rpm[s + 1]
    line = (a - g[s] * (b - a) / (g[s + 1] - g[s]), (g[s + 1] - g[s]) / (b - a))
    idx = np.arange(max(0, s - 1), min(len(rpm), s + 3))
    if len(idx) < 3:
        return line
    poly = np.polynomial.Polynomial.fit((rpm[idx] - a) / (b - a), g[idx], len(idx) - 1, domain=[0, 1], window=[0, 1])
    roots = poly.roots()
    real = roots[(np.abs(roots.imag) < 1e-9) & (roots.real >= 0) & (roots.real <= 1)].real
    if real.size == 0:
        return line
    t = real[np.argmin(np.abs(real - (line[0] - a) / (b - a)))]
    slope = poly.deriv()(t) / (b - a)
    return (float(a + (b - a) * t), float(slope)) if slope != 0 else line


class _Branch:
    """g_i(rpm) = |f_branch(rpm)| - order_i rpm / 60 for every crossing i at once: one solve of
    all the speeds asked for, the bracket's ends taken from the sweep (no solve)."""

    def __init__(self, sweep: Campbell, ks, ss, orders):
        self.sweep, self.ks, self.ss, self.orders = sweep, ks, ss, orders
        X, self.M = sweep.modes.mass_coordinates(0)
        self.last: dict[int, float] = {}  # crossing -> its branch's signed frequency at the last re-solve
        self.ref = [X[int(s), :, int(sweep.perm[int(s), int(k)])] for k, s in zip(ks, ss)]

    def _known(self, i: int, rpm: float) -> float | None:
        s, k = int(self.ss[i]), int(self.ks[i])
        for j in (s, s + 1):
            if rpm == self.sweep.rpm[j]:
                return float(abs(self.sweep.shaft_view_hz[j, k]) - self.orders[i] * rpm_to_hz(rpm))
        return None

    def __call__(self, rpm: np.ndarray) -> np.ndarray:
        rpm = np.asarray(rpm, dtype=np.float64)
        known = [self._known(i, float(x)) for i, x in enumerate(rpm)]
        out = np.array([np.nan if v is None else v for v in known])
        todo = np.nonzero(np.isnan(out))[0].tolist()
        if todo and all(i in self.last for i in todo):  # followed: eigenvalues alone, if they tell
            m = self.sweep.resolve(rpm[todo], vectors=False)
            f0 = m.tracking_hz[0].cpu().numpy()
            picked = np.array([self._follow(i, f0[j]) for j, i in enumerate(todo)])
            if not np.isnan(picked).any():
                out[todo] = np.abs(picked) - self.orders[todo] * rpm_to_hz(rpm[todo])
                return out
        if todo:
            m = self.sweep.resolve(rpm[todo])
            X = m.mass_coordinates(0)[0]
            f0 = m.tracking_hz[0].cpu().numpy()  # (n, modes)
            for j, i in enumerate(todo):
                out[i] = self._pick(i, float(rpm[i]), f0[j], X[j])
        return out

    def _pick(self, i: int, rpm: float, f0: np.ndarray, X) -> float:
        """This crossing's branch among the modes at rpm: shape (MAC) and predicted frequency."""
        sw, s, k = self.sweep, int(self.ss[i]), int(self.ks[i])
        t = (rpm - sw.rpm[s]) / (sw.rpm[s + 1] - sw.rpm[s])
        pred = (1 - t) * sw.tracking_hz[s, k] + t * sw.tracking_hz[s + 1, k]
        shape = 1 - mac(self.ref[i][:, None], X, self.M)[0].cpu().numpy()
        score = shape + 2 * np.abs(f0 - pred) / (abs(pred) + 1)
        self.last[i] = float(f0[int(score.argmin())])
        return float(abs(self.last[i]) - self.orders[i] * rpm_to_hz(rpm))

    def _follow(self, i: int, f0: np.ndarray) -> float:
        """The branch picked by its frequency alone (tracking_hz: whirl included in the complex form): the one
        nearest to where it was at the last re-solve, if that is unambiguous (the secant's steps
        shrink fast: the branch moves far less than the distance to any other mode), else NaN."""
        d = np.sort(np.abs(f0 - self.last[i]))
        if d.size > 1 and not d[0] * FOLLOW_RATIO < d[1]:
            return float("nan")
        self.last[i] = float(f0[int(np.argmin(np.abs(f0 - self.last[i])))])
        return self.last[i]

    def bracketed(self, i: int) -> float:
        """Brent's method on crossing i's bracket alone (the secant's safeguard)."""
        lo, hi = float(self.sweep.rpm[self.ss[i]]), float(self.sweep.rpm[self.ss[i] + 1])

        def g(x: float) -> float:
            known = self._known(i, x)
            if known is not None:
                return known
            m = self.sweep.resolve(np.array([x]))
            return self._pick(i, x, m.tracking_hz[0, 0].cpu().numpy(), m.mass_coordinates(0)[0][0])

        try:
            return float(brentq(g, lo, hi, xtol=XTOL_RPM, rtol=RTOL))
        except ValueError:  # the re-solved branch does not bracket: the linear estimate
            g0, g1 = g(lo), g(hi)
            return lo - g0 * (hi - lo) / (g1 - g0)


def refine_onset(sweep: Campbell, s: int) -> float:
    """The speed (rpm) between sweep points s - 1 (every mode decays) and s (some mode grows) at
    which the least damped mode's damping ratio crosses zero: Brent's method on the bracket, each
    value one values-only re-solve as the sweep was solved.  The bracket's end if the re-solves do
    not change sign across it (round-off at the threshold)."""

    def least_damping(rpm: float) -> float:
        zeta = sweep.resolve(np.array([rpm]), vectors=False).damping_ratio[0, 0].numpy()
        # an undamped mode's +-1e-15 is neutral, as Modes.unstable counts it: not a crossing
        return float(np.nanmin(np.where(np.abs(zeta) < DAMPING_ROUND_OFF, DAMPING_ROUND_OFF, zeta)))

    lo, hi = float(sweep.rpm[s - 1]), float(sweep.rpm[s])
    if not least_damping(lo) > 0 > least_damping(hi):
        return hi
    return float(brentq(least_damping, lo, hi, xtol=XTOL_RPM, rtol=RTOL))
