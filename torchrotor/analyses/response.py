"""Unbalance response: the steady synchronous deflection of the shaft under rotating unbalances.

An unbalance m e (kg m) at x_u, at angle phi on the shaft, spins with it: in the inertial frame
it is the force m e Omega^2 e^{j (Omega t + phi)} on U = V + j W.  In the rotating frame of
eq. (17) that force is the constant m e Omega^2 e^{j phi}, so the steady response is STATIC
there (docs/response.md):

    (K0 + Omega K1 + Omega^2 K2) Z = Omega^2 sum_u m_u e_u e^{j phi_u} Phi(x_u),

Phi = [Phi1 Phi2] at x_u (the shaft's total deflection, as the bearings' virtual work).  The
shaft at a station x then whirls on a forward circle, U(x, t) = (Phi(x)^T Z) e^{j Omega t}:
amplitude |Phi^T Z| (0-peak, m) and phase arg(Phi^T Z) from the unbalance's reference mark.
This holds for isotropic supports (the complex form of eq. 17); anisotropic supports are driven
in the stationary real form instead (ResponseSolver), and the orbit is an ellipse, its forward
and backward parts reported apart.  The full assembled system is
solved (no modal truncation): one complex solve per speed, with the speed-independent
matrices built once per geometry.  Peaks, half-power amplification factors and API 684
separation margins are in analyses/response_peaks.py.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..assembly import SystemMatrices
from ..batch import RotorBatch
from ..model import Rotor
from ..modes.whirl import circles
from ..reports.tables import write_csv
from ..validation import floats, integer, real, speeds, speeds_per_member, speeds_rad_s
from .discretise import as_batch, discretise
from .response_solver import ResponseSolver, check_load_knots, major_semi_axis, with_load_knots


@dataclass(frozen=True)
class Unbalance:
    """A rotating unbalance m e (kg m) at angle `phase_deg` from the shaft's reference mark, on
    the shaft at `position` (m from its left end) or at disk `disk` (0-based: its mid-plane)."""

    magnitude: float  #: m e, kg m, > 0
    phase_deg: float = 0.0  #: angle of the heavy spot from the reference mark, degrees
    position: float | None = None  #: m along the shaft; or give `disk`
    disk: int | None = None  #: 0-based disk index; or give `position`

    def __post_init__(self) -> None:
        me = real(self.magnitude, "unbalance magnitude")
        if not (math.isfinite(me) and me > 0):
            raise ValueError(f"unbalance magnitude = {self.magnitude!r}: must be a finite m e > 0, kg m")
        if not math.isfinite(real(self.phase_deg, "unbalance phase_deg")):
            raise ValueError(f"unbalance phase_deg = {self.phase_deg!r}: must be finite, degrees")
        if (self.position is None) == (self.disk is None):
            raise ValueError(f"unbalance position = {self.position!r}, disk = {self.disk!r}: give exactly one of them")
        if self.disk is not None:
            integer(self.disk, "unbalance disk", minimum=0)
        else:
            real(self.position, "unbalance position")

    def x(self, rotor: Rotor) -> float:
        """Its axial position on `rotor`, m; refused by name where it is off the shaft."""
        if self.disk is not None:
            if self.disk >= len(rotor.disks):
                raise ValueError(f"unbalance disk = {self.disk}: this rotor has disks 0..{len(rotor.disks) - 1}")
            return float(rotor.disks[self.disk].position)
        x = float(self.position)  # type: ignore[arg-type]
        if not 0.0 <= x <= rotor.length:
            raise ValueError(f"unbalance position = {x!r} m: off the shaft, which spans [0, {rotor.length:g}] m")
        return x


def default_stations(rotor: Rotor) -> tuple[list[float], list[str]]:
    """Where a response is reported unless asked: each disk's and each bearing's position."""
    xs = [float(d.position) for d in rotor.disks] + [float(b.position) for b in rotor.bearings]
    names = [f"disk {i}" for i in range(len(rotor.disks))] + [f"bearing {i}" for i in range(len(rotor.bearings))]
    return xs, names


@dataclass
class UnbalanceResponse:
    """Steady response of B rotors at S speeds and P stations.  `xy` (B, S, P, 2) holds the
    phasors of the deflections v, w (m): v(t) = Re(xy[..., 0] e^{j Omega t}), likewise w; the
    orbit U = v + j w is `response` e^{j Omega t} + `backward` e^{-j Omega t}, a forward circle
    for isotropic supports (backward = 0) and an ellipse for anisotropic ones."""

    rpm: np.ndarray  #: (S,) rev/min
    stations_m: np.ndarray  #: (P,) axial positions, m
    station_names: list[str]
    xy: np.ndarray  #: (B, S, P, 2) complex phasors of v and w, m
    unbalances: tuple[Unbalance, ...]
    solver: ResponseSolver = field(repr=False)
    #: (S0,) the speeds asked for, where `rpm` holds more (a `refined()` response); None: `rpm` itself
    requested_rpm: np.ndarray | None = field(default=None, repr=False)
    _peaks: dict = field(default_factory=dict, repr=False, compare=False)
    _refined: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def system(self) -> SystemMatrices:
        return self.solver.system

    @property
    def response(self) -> np.ndarray:
        """(B, S, P) complex, m: the forward part of the orbit, (v + j w) / 2 of the phasors (for
        isotropic supports the whole orbit: a circle of this radius and phase)."""
        return circles(self.xy[..., 0], self.xy[..., 1])[0]

    @property
    def backward(self) -> np.ndarray:
        """(B, S, P) complex, m: the backward part, (conj v + j conj w) / 2 (zero for isotropic supports)."""
        return circles(self.xy[..., 0], self.xy[..., 1])[1]

    @property
    def amplitude_m(self) -> np.ndarray:
        """(B, S, P) 0-peak amplitude of the orbit, m: its major semi-axis |forward| + |backward|
        (a circle's radius for isotropic supports)."""
        return major_semi_axis(self.xy)

    @property
    def amplitude_xy_m(self) -> np.ndarray:
        """(B, S, P, 2) 0-peak amplitudes of v and w (what x and y probes read), m."""
        return np.abs(self.xy)

    @property
    def phase_deg(self) -> np.ndarray:
        """(B, S, P) angle of the deflection from the reference mark, degrees in (-180, 180]."""
        return np.degrees(np.angle(self.response))

    @property
    def phase_lag_deg(self) -> np.ndarray:
        """(B, S, P) the phase lag behind the unbalance's force, unwrapped along speed (0 at low speed,
        through about 90 at an isolated critical, toward 180 above it): what a Bode plot shows."""
        # angle of the force's phasor over the response's; 0 where there is no response (at rest:
        # the static limit is in phase with the force)
        q = np.where(self.response == 0, 1.0, self._force_phase() * np.conj(self.response))
        return np.degrees(np.unwrap(np.angle(q), axis=1))

    def _force_phase(self) -> complex:
        f = sum(u.magnitude * np.exp(1j * math.radians(u.phase_deg)) for u in self.unbalances)
        return complex(f) if abs(f) > 0 else 1.0 + 0j

    def at(self, rpm, member: int = 0) -> np.ndarray:
        """The phasors (S, P, 2) of v and w of one member at other speeds rpm (S,) (a fresh solve)."""
        return self.solver(speeds(rpm, "rpm").numpy().reshape(-1))[member]

    def peaks(self, member: int = 0):
        """Every resonance peak of each station's amplitude (analyses.response_peaks)."""
        from .response_peaks import find_peaks

        if member not in self._peaks:
            self._peaks[member] = find_peaks(self, member)
        return self._peaks[member]

    def refined(self, member: int = 0) -> UnbalanceResponse:
        """This response with speeds added through every resonance of `member`'s stations and
        re-solved (every member at them), until each half-power band holds BAND_INTERVALS
        intervals (analyses.response_peaks.refine_sweep): its drawn peaks are within 0.1 % of the
        refined `peaks()`, its polar loops smooth; `requested_rpm` holds this sweep's speeds.
        What the Bode and polar plots draw; remembered."""
        from .response_peaks import refine_sweep

        if member not in self._refined:
            rpm, xy = refine_sweep(self.solver, self.rpm, self.xy, lambda xy: major_semi_axis(xy[member : member + 1]))
            out = self
            if rpm.size > self.rpm.size:
                out = UnbalanceResponse(
                    rpm, self.stations_m, self.station_names, xy, self.unbalances, self.solver, requested_rpm=self.rpm
                )
                out._peaks[member] = self.peaks(member)  # the same peaks (each refined by re-solving already)
            self._refined[member] = out
        return self._refined[member]

    def peak_table(self, operating_rpm: tuple[float, float] | None = None, member: int = 0) -> list[dict]:
        """One dict per peak: station, x_m, rpm, amplitude_m, rpm_half_power, amplification_factor
        and, with an operating range (min, max) rpm, its API 684 margin (margin_percent,
        required_percent, inside_operating_range, ok)."""
        from .response_peaks import peak_rows

        return peak_rows(self.peaks(member), operating_rpm)

    def rows(self, member: int = 0) -> list[dict]:
        """One dict per (speed, station): rpm, station, x_m, amplitude_m (major semi-axis),
        phase_deg, phase_lag_deg (of the forward part), amplitude_x_m, amplitude_y_m (the probes')."""
        amp, ph, lag = self.amplitude_m[member], self.phase_deg[member], self.phase_lag_deg[member]
        xy = self.amplitude_xy_m[member]
        return [
            dict(
                rpm=float(r),
                station=name,
                x_m=float(x),
                amplitude_m=float(amp[s, p]),
                phase_deg=float(ph[s, p]),
                phase_lag_deg=float(lag[s, p]),
                amplitude_x_m=float(xy[s, p, 0]),
                amplitude_y_m=float(xy[s, p, 1]),
            )
            for s, r in enumerate(self.rpm)
            for p, (x, name) in enumerate(zip(self.stations_m, self.station_names))
        ]

    def write_csv(self, path, member: int = 0) -> Path:
        return write_csv(path, self.rows(member))

    def plot_bode(self, path=None, member: int = 0, operating_rpm=None):
        from ..plots.response import plot_bode

        return plot_bode(self, path, member, operating_rpm)

    def plot_polar(self, path=None, member: int = 0):
        from ..plots.response import plot_polar

        return plot_polar(self, path, member)


def checked_unbalances(unbalances, rotors: Sequence[Rotor]) -> tuple[Unbalance, ...]:
    """One or more Unbalance, each on every rotor's shaft (refused by name otherwise)."""
    unb = (unbalances,) if isinstance(unbalances, Unbalance) else tuple(unbalances)
    if not unb or not all(isinstance(u, Unbalance) for u in unb):
        raise ValueError(f"unbalances = {unbalances!r}: give one or more torchrotor.Unbalance")
    for each in rotors:
        for u in unb:
            u.x(each)
    return unb


def checked_stations(stations, rotors: Sequence[Rotor]) -> tuple[list[float], list[str]]:
    """(positions m, names) of the stations asked for (None: each disk and bearing), each on every
    rotor's shaft (refused by name otherwise)."""
    if stations is None:
        xs, names = default_stations(rotors[0])
    else:
        xs = floats(stations, "stations")
        names = [f"x = {x:g} m" for x in xs]
    if not xs:
        raise ValueError("stations: this rotor has no disks or bearings; give the stations (m)")
    return on_shaft(xs, "station x", rotors), names


def on_shaft(xs: list[float], name: str, rotors: Sequence[Rotor]) -> list[float]:
    """xs (m), each refused by `name` where it is off some rotor's shaft."""
    for x in xs:
        for each in rotors:
            if not 0.0 <= x <= each.length:
                raise ValueError(f"{name} = {x!r} m: off the shaft, which spans [0, {each.length:g}] m")
    return xs


def unbalance_response(
    rotors: Rotor | Sequence[Rotor] | RotorBatch | SystemMatrices,
    unbalances: Unbalance | Sequence[Unbalance],
    rpm,
    stations=None,
    device="cpu",
) -> UnbalanceResponse:
    """The steady response to `unbalances` of one rotor, rotors of one layout, or a batch, at every
    speed of rpm (S,) rev/min, at `stations` (axial positions, m; default: each disk and bearing).
    (`UnbalanceResponse.refined()`: the same with speeds added through every resonance, as drawn.)

    Isotropic supports (the complex form of eq. 17).  Everything is checked before any work:
    an unbalance off the shaft or at a disk the rotor lacks, a station off the shaft, speeds that
    are negative, not finite or not increasing."""
    if isinstance(rotors, SystemMatrices):
        system = rotors
    else:
        batch = as_batch(rotors, device)
        system = None
    rotor0 = (system.batch if system is not None else batch).rotors
    unb = checked_unbalances(unbalances, rotor0)
    r = speeds(rpm, "rpm").numpy().reshape(-1)  # refused by name there: none, NaN, infinite, negative
    if (np.diff(r) <= 0).any():
        raise ValueError(f"rpm = {r.tolist()[:8]}: must be finite, >= 0 and increasing")
    xs, names = checked_stations(stations, rotor0)
    the_batch = system.batch if system is not None else batch
    the_batch.check_bearing_speeds(speeds_per_member(speeds_rad_s(r, None), len(the_batch), the_batch.device))
    system = discretise(with_load_knots(batch, unb)) if system is None else check_load_knots(system, unb)
    solver = ResponseSolver(system, unb, xs)
    return UnbalanceResponse(r, np.asarray(xs, dtype=np.float64), names, solver(r), unb, solver)
