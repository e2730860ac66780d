"""The undamped critical speed map: the critical speeds of the lowest modes against a swept bearing
stiffness, as engineers read it (log-log, with the bearings' actual stiffness drawn on it).

A forward synchronous critical speed is a speed Omega at which a mode whirls forward at Omega: in
the rotating frame of eq. (17) it stands still, so the undamped rotating-frame stiffness is
singular there (docs/response.md):

    (K0 + Omega^2 K2) Z = 0   <=>   (-K2) Z = mu K0 Z,  Omega = 1 / sqrt(mu)  (mu > 0),

a symmetric generalised eigenproblem per stiffness (K0 positive definite on supports with k > 0),
solved exactly, with the gyroscopic and spin-stiffening terms of K2 and no speed grid; a mode
with mu <= 0 (a disk-dominated tilt whose frequency rises faster than the spin) has no forward
synchronous critical.  gyroscopic=False gives the classical planar map instead: the undamped
natural frequencies at rest, K0 Z = w^2 M Z.  Every stiffness of the sweep is one member of
one batch: one assembly, one batched eigh.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from ..model import Rotor
from ..model.components import ANISOTROPIC
from ..reports.tables import write_csv
from ..solve.state_space import congruence
from ..solve.threads import one_thread
from ..units import rad_s_to_rpm
from ..validation import as_float64_numpy, floats, integer
from .discretise import discretise
from .journals import resolved


@dataclass
class CriticalSpeedMap:
    """Critical speeds (K stiffnesses, n modes) in rpm of `rotor` with the bearings `swept` all at
    each stiffness (N/m), undamped and without cross-coupling; NaN where a mode has none."""

    rotor: Rotor
    stiffness: np.ndarray  #: (K,) N/m
    critical_rpm: np.ndarray  #: (K, n_modes) rev/min, ascending per stiffness
    swept: tuple[int, ...]  #: the bearings set to each stiffness (0-based)
    gyroscopic: bool
    operating_rpm: tuple[float, float] | None = None

    @property
    def bearing_stiffness(self) -> dict[int, float]:
        """Each swept bearing's own constant direct stiffness k, N/m (where the map is read); a
        bearing tabulated against speed is in `bearing_curves` instead."""
        return {i: float(self.rotor.bearings[i].k) for i in self.swept if not self.rotor.bearings[i].tabulated}  # type: ignore[arg-type]

    @property
    def bearing_curves(self) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """Each swept bearing tabulated against speed: (rpm, k) on its table's range (interpolated,
        200 points), drawn on the map as a curve."""
        out = {}
        for i in self.swept:
            b = self.rotor.bearings[i]
            if b.tabulated:
                rpm = np.linspace(b.rpm[0], b.rpm[-1], 200)  # type: ignore[index]
                out[i] = (rpm, b.table()(rpm)[0])
        return out

    def at_stiffness(self, k: float) -> np.ndarray:
        """(n_modes,) critical speeds at stiffness k (interpolated log-log on the sweep; NaN outside it)."""
        lk, lr = np.log(self.stiffness), np.log(self.critical_rpm)
        x = math.log(k) if k > 0 else -math.inf
        if not lk[0] <= x <= lk[-1]:
            return np.full(self.critical_rpm.shape[1], np.nan)
        return np.exp([np.interp(x, lk, lr[:, m]) for m in range(lr.shape[1])])

    def actual(self) -> list[tuple[float, float]]:
        """(stiffness, rpm) where each swept bearing's own stiffness meets each mode's line: at its
        constant k, or where its k(rpm) curve crosses the line (a critical speed at the bearing's
        stiffness at that speed)."""
        points = [
            (k, float(r)) for k in sorted(set(self.bearing_stiffness.values())) for r in self.at_stiffness(k) if r == r
        ]
        for rpm, k in self.bearing_curves.values():
            lines = np.stack([self.at_stiffness(kk) for kk in k])  # (200, n_modes): each mode at k(rpm)
            gap = lines - rpm[:, None]
            for m in range(lines.shape[1]):
                g = gap[:, m]
                for s in np.nonzero(np.isfinite(g[:-1]) & np.isfinite(g[1:]) & (np.sign(g[:-1]) != np.sign(g[1:])))[0]:
                    t = g[s] / (g[s] - g[s + 1])  # linear between the curve's points
                    points.append((float(k[s] + t * (k[s + 1] - k[s])), float(rpm[s] + t * (rpm[s + 1] - rpm[s]))))
        return points

    def rows(self) -> list[dict]:
        """One dict per stiffness: stiffness_n_per_m and mode_1_rpm ... mode_n_rpm."""
        return [
            {"stiffness_n_per_m": float(k), **{f"mode_{m + 1}_rpm": float(r) for m, r in enumerate(row)}}
            for k, row in zip(self.stiffness, self.critical_rpm)
        ]

    def write_csv(self, path):
        return write_csv(path, self.rows())

    def plot(self, path=None):
        from ..plots.response import plot_ucs

        return plot_ucs(self, path)


def _default_stiffness(rotor: Rotor, swept: Sequence[int]) -> np.ndarray:
    ks = [k for i in swept for k in np.atleast_1d(rotor.bearings[i].k) if k > 0]  # type: ignore[arg-type]
    lo, hi = (min(ks) / 100, max(ks) * 100) if ks else (1e6, 1e11)
    return np.logspace(math.log10(lo), math.log10(hi), 41)


def critical_speed_map(
    rotor: Rotor,
    stiffness=None,
    n_modes: int = 4,
    bearings: Sequence[int] | None = None,
    gyroscopic: bool = True,
    operating_rpm: tuple[float, float] | None = None,
    device="cpu",
) -> CriticalSpeedMap:
    """The undamped critical speed map of `rotor`: the `n_modes` lowest forward synchronous critical
    speeds (gyroscopic=True) or natural frequencies at rest (False) with the `bearings` (default
    all) set to each stiffness of `stiffness` (N/m, increasing, > 0; default 41 log-spaced values
    from 1/100 of the swept bearings' smallest k to 100 x their largest, 1e6-1e11 where none is
    above 0), every bearing undamped and without cross-coupling."""
    if not isinstance(rotor, Rotor):
        raise ValueError(f"rotor = {rotor!r}: give one torchrotor.Rotor")
    rotor = resolved(rotor)  # journal bearings as their tables: their direct stiffness is swept like any
    n_modes = integer(n_modes, "n_modes", minimum=1)
    nb = len(rotor.bearings)
    swept = tuple(range(nb)) if bearings is None else tuple(integer(b, "bearings", minimum=0) for b in bearings)
    if not swept or any(b >= nb for b in swept):
        raise ValueError(f"bearings = {bearings!r}: this rotor has bearings 0..{nb - 1}")
    k = _default_stiffness(rotor, swept) if stiffness is None else as_float64_numpy(floats(stiffness, "stiffness"))
    if k.size == 0 or not np.isfinite(k).all() or (k <= 0).any() or (np.diff(k) <= 0).any():
        raise ValueError(f"stiffness = {k.tolist()[:8]}: must be finite, > 0 N/m and increasing")
    if operating_rpm is not None:
        lo, hi = floats(operating_rpm, "operating_rpm")
        if not 0 <= lo <= hi:
            raise ValueError(f"operating_rpm = {operating_rpm!r}: must be (min, max) rpm with 0 <= min <= max")
        operating_rpm = (lo, hi)
    held = [i for i, b in enumerate(rotor.bearings) if (b.tabulated or b.anisotropic) and i not in swept]
    if held:
        raise ValueError(
            f"bearings[{held[0]}] is tabulated against speed or anisotropic but not swept: sweep it too"
            " (bearings=...) or give it a constant, isotropic k (the map's supports are isotropic and read at no speed)"
        )
    undamped = {f"bearings[{i}].{f}": 0.0 for i in range(nb) for f in ("k_cross", "c", "c_cross")}
    # the swept ones: constant and isotropic
    constant = {f"bearings[{i}].{f}": None for i in swept for f in ("rpm", "outside", *ANISOTROPIC)}
    members = [
        rotor.with_values({**undamped, **constant, **{f"bearings[{i}].k": float(kk) for i in swept}}) for kk in k
    ]
    system = discretise(members, device)
    K0 = system.stiffness.real
    K0 = 0.5 * (K0 + K0.transpose(-1, -2))
    with one_thread():
        L, info = torch.linalg.cholesky_ex(K0)
        if bool((info != 0).any()):
            raise ValueError("the rotor is not held by its bearings at some stiffness (K0 is singular): give k > 0")
        other = -system.stiffness_2.real if gyroscopic else system.mass
        A = congruence(L, other)
        mu = torch.linalg.eigvalsh(0.5 * (A + A.transpose(-1, -2))).flip(-1)  # descending: lowest speeds first
    scale = mu.abs().amax(-1, keepdim=True)
    omega = torch.where(mu > 1e-12 * scale, mu.clamp_min(1e-300).rsqrt(), torch.full_like(mu, math.nan))
    rpm = rad_s_to_rpm(omega).cpu().numpy()[:, :n_modes]
    if rpm.shape[1] < n_modes:
        rpm = np.pad(rpm, ((0, 0), (0, n_modes - rpm.shape[1])), constant_values=np.nan)
    return CriticalSpeedMap(rotor, k, rpm, swept, bool(gyroscopic), operating_rpm)
