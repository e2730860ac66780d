"""Run-up and coast-down through critical speeds: the unbalance response while the speed changes
at a constant angular acceleration, by modal time integration (docs/run-up.md).

An unbalance m e at angle phi_u turns with the shaft, phi(t) = int Omega dt; its mass at
r = e (cos theta, sin theta), theta = phi + phi_u, pushes the shaft with -m r'':

    F = m e (Omega^2 cos theta + alpha sin theta,  Omega^2 sin theta - alpha cos theta)
      = Re / Im of  m e (Omega^2 - j alpha) e^{j theta}   on U = V + j W,

the steady response's force (docs/response.md) with the tangential part -j alpha added.  It drives
the stationary real form (any supports) at the instantaneous speed, projected on a modal basis
and stepped by the implicit midpoint rule (analyses/run_up_integrator.py).  The run starts from
the steady synchronous response at its first speed, so what differs from the steady response is
the acceleration's own transient.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from ..batch import RotorBatch
from ..model import Rotor
from ..progress import Progress
from ..solve.threads import one_thread
from ..units import rad_s_to_rpm, rpm_to_hz, rpm_to_rad_s
from ..validation import bounded, floats, integer, speeds, speeds_per_member, user_stacklevel
from .discretise import as_batch, discretise
from .response import Unbalance, UnbalanceResponse, checked_stations, checked_unbalances
from .response_solver import ResponseSolver, with_load_knots
from .run_up_integrator import Recorder, Schedule, integrate, revolutions
from .run_up_model import modal_model

#: the default cutoff of the modal basis: this many times the highest spin frequency of the run
CUTOFF_FACTOR = 3.0


@dataclass(frozen=True)
class RunUpTrace:
    """One run at one acceleration, for B rotors at P stations, sampled once per `revolutions_per_sample`
    revolutions: at each sample's end (the reference mark's passage) its time, speed and v, w; over
    the revolutions before it the largest radius sqrt(v^2 + w^2) (the orbit's envelope)."""

    acceleration_rpm_per_s: float  #: rev/min per s; < 0 for a coast-down
    time_s: np.ndarray  #: (n,) s from the start
    rpm: np.ndarray  #: (n,) rev/min
    v_m: np.ndarray  #: (B, n, P) deflection in x at the reference mark's passages, m
    w_m: np.ndarray  #: (B, n, P) deflection in y, m
    amplitude_m: np.ndarray  #: (B, n, P) the largest radius over each sample's revolutions, m (0-peak)
    peak_amplitude_m: np.ndarray  #: (B, P) the largest radius over the run (every step, refined between them), m
    peak_rpm: np.ndarray  #: (B, P) the speed at which it occurs, rev/min
    peak_time_s: np.ndarray  #: (B, P) and its time, s
    n_steps: int  #: time steps of the integration
    revolutions_per_sample: int


@dataclass(frozen=True)
class RunUp:
    """Run-ups (or coast-downs) at one or more accelerations (`runs`, in the order asked), their
    modal basis and the steady response over the same speeds for comparison (`steady`)."""

    rpm_from: float
    rpm_to: float
    stations_m: np.ndarray  #: (P,) m
    station_names: list[str]
    unbalances: tuple[Unbalance, ...]
    runs: tuple[RunUpTrace, ...]
    basis_size: int  #: r, the modal basis's functions (modes and static shapes)
    natural_hz: np.ndarray = field(repr=False)  #: (B, m) the undamped modes in the basis, Hz
    steady: UnbalanceResponse | None = field(default=None, repr=False)

    @property
    def acceleration_rpm_per_s(self) -> np.ndarray:
        """(A,) rev/min per s."""
        return np.array([r.acceleration_rpm_per_s for r in self.runs])

    @property
    def peak_amplitude_m(self) -> np.ndarray:
        """(A, B, P) the peak radius of each run, m (0-peak)."""
        return np.stack([r.peak_amplitude_m for r in self.runs])

    @property
    def peak_rpm(self) -> np.ndarray:
        """(A, B, P) the speed of each run's peak, rev/min."""
        return np.stack([r.peak_rpm for r in self.runs])

    def peaks(self, member: int = 0) -> list[dict]:
        """One dict per (acceleration, station): acceleration_rpm_per_s, station, x_m, rpm and
        amplitude_m of the run's peak; with `steady`, the steady response's largest amplitude over
        the run's speeds (steady_rpm, steady_amplitude_m, on its refined sweep) and their ratio."""
        top = None
        if self.steady is not None:
            s = self.steady.refined(member)
            k = s.amplitude_m[member].argmax(0)
            top = list(zip(s.rpm[k], s.amplitude_m[member][k, np.arange(len(k))]))
            for pk in self.steady.peaks(member):  # a resonance's peak, refined by re-solving, where higher
                p = self.station_names.index(pk.station)
                if pk.amplitude_m >= top[p][1]:
                    top[p] = (pk.rpm, pk.amplitude_m)
        rows = []
        for run in self.runs:
            for p, (x, name) in enumerate(zip(self.stations_m, self.station_names)):
                row: dict = dict(
                    acceleration_rpm_per_s=run.acceleration_rpm_per_s,
                    station=name,
                    x_m=float(x),
                    rpm=float(run.peak_rpm[member, p]),
                    amplitude_m=float(run.peak_amplitude_m[member, p]),
                )
                if top is not None:
                    row |= dict(steady_rpm=float(top[p][0]), steady_amplitude_m=float(top[p][1]))
                    row["ratio"] = row["amplitude_m"] / row["steady_amplitude_m"]
                rows.append(row)
        return rows

    def plot(self, path=None, member: int = 0):
        """Amplitude (0-peak, um) against speed at each station for each acceleration, the steady
        response drawn for comparison, the peaks marked (plots/run_up_plot.py)."""
        from ..plots.run_up_plot import plot_run_up

        return plot_run_up(self, path, member)

    def write_csv(self, path, member: int = 0) -> Path:
        """The peaks (`peaks()`) as CSV."""
        from ..reports.tables import write_csv

        return write_csv(path, self.peaks(member))


def _accelerations(values, rpm_from: float, rpm_to: float) -> list[float]:
    out = floats(values, "acceleration_rpm_per_s")
    if not out:
        raise ValueError(f"acceleration_rpm_per_s = {values!r}: give one or more accelerations, rpm/s")
    for a in out:
        if not math.isfinite(a) or a == 0:
            raise ValueError(f"acceleration_rpm_per_s = {a!r}: must be finite and nonzero, rpm/s")
        if (a > 0) != (rpm_to > rpm_from):
            kind = "a run-up needs a positive" if rpm_to > rpm_from else "a coast-down needs a negative"
            raise ValueError(f"acceleration_rpm_per_s = {a!r}: {kind} acceleration (rpm {rpm_from:g} -> {rpm_to:g})")
    return out


def run_up(
    rotors: Rotor | Sequence[Rotor] | RotorBatch,
    unbalances: Unbalance | Sequence[Unbalance],
    rpm_from,
    rpm_to,
    acceleration_rpm_per_s,
    stations=None,
    n_modes: int | None = None,
    cutoff_hz: float | None = None,
    steps_per_revolution: int = 64,
    speed_nodes: int = 33,
    max_samples: int = 2000,
    steady: bool = True,
    progress: bool = False,
    device="cpu",
) -> RunUp:
    """The response to `unbalances` of one rotor, rotors of one layout or a batch, while the speed
    goes from rpm_from to rpm_to (rev/min) at each acceleration of acceleration_rpm_per_s (rev/min
    per s; negative for a coast-down, rpm_from > rpm_to), at `stations` (m; default each disk and
    bearing), starting from the steady response at rpm_from.

    The basis: the undamped modes below cutoff_hz (default CUTOFF_FACTOR x the run's highest spin
    frequency; or the n_modes lowest of the 2N real ones, each whirl a pair), with the static
    shapes of the unbalances' force and of unit forces at the bearings.  The step:
    1 / (steps_per_revolution x the highest spin frequency).  The reduced matrices: at speed_nodes
    (odd) speeds over the run where a bearing is tabulated against speed, at 3 where none is
    (exact: D2 is linear, K2 quadratic in Omega), interpolated piecewise quadratically.  At most
    max_samples samples per run (each the envelope over whole revolutions).  steady: also the
    steady response over the run's speeds (RunUp.steady).  progress: a bar (or log lines) per
    step.  Everything is checked before any work."""
    r0 = float(speeds([rpm_from], "rpm_from")[0])
    r1 = float(speeds([rpm_to], "rpm_to")[0])
    if r0 == r1:
        raise ValueError(f"rpm_from = {rpm_from!r}, rpm_to = {rpm_to!r}: must differ (a run changes the speed)")
    accels = _accelerations(acceleration_rpm_per_s, r0, r1)
    if n_modes is not None:
        n_modes = integer(n_modes, "n_modes", minimum=1)
    top_hz = rpm_to_hz(max(r0, r1))
    cut = CUTOFF_FACTOR * top_hz if cutoff_hz is None else bounded(cutoff_hz, "cutoff_hz", 0.0, strict=True)
    steps_per_revolution = integer(steps_per_revolution, "steps_per_revolution", minimum=8)
    speed_nodes = integer(speed_nodes, "speed_nodes", minimum=3)
    if speed_nodes % 2 == 0:
        raise ValueError(f"speed_nodes = {speed_nodes}: must be odd (panels of three speeds)")
    max_samples = integer(max_samples, "max_samples", minimum=1)
    batch = as_batch(rotors, device)
    unb = checked_unbalances(unbalances, batch.rotors)
    xs, names = checked_stations(stations, batch.rotors)
    span = (rpm_to_rad_s(min(r0, r1)), rpm_to_rad_s(max(r0, r1)))
    grid = torch.linspace(*span, speed_nodes, dtype=torch.float64)
    batch.check_bearing_speeds(speeds_per_member(grid, len(batch), batch.device))

    system = discretise(with_load_knots(batch, unb))
    solver = ResponseSolver(system, unb, xs)
    nodes = speed_nodes if batch.speed_dependent_bearings else 3  # D2, K2 quadratic in Omega: 3 are exact
    with one_thread():  # eigh and solves of one geometry: threads only wait on a busy machine
        model = modal_model(system, solver.force, solver.stations.real, span, cut, n_modes, nodes)
        unstable = model.unstable_rpm()
    for b, at in enumerate(unstable):
        if at:
            warnings.warn(
                f"rotor {b} ({batch.rotors[b].name or 'unnamed'}) has a growing mode at {at[0]:.0f} rpm"
                f"{f' to {at[-1]:.0f} rpm' if len(at) > 1 else ''} of the run: its response there grows"
                " without bound (tr.campbell: instability_onset_rpm)",
                stacklevel=user_stacklevel(),
            )
    schedules = []
    for a in accels:
        alpha = rpm_to_rad_s(a)
        duration = (r1 - r0) / a  # s
        n_steps = max(1, math.ceil(duration * steps_per_revolution * top_hz))
        schedules.append(Schedule(rpm_to_rad_s(r0), alpha, duration, n_steps))
    runs = []
    with Progress(sum(s.n_steps for s in schedules), "run-up", "step", enabled=progress) as bar:
        for a, schedule in zip(accels, schedules):
            per_bin = max(1, math.ceil(revolutions(schedule) / max_samples))
            rec = Recorder(model, schedule, per_bin)
            with one_thread():  # small factorisations and a sequential loop: threads only wait
                integrate(model, schedule, rec, tick=bar.update)
            runs.append(_trace(a, schedule, rec))
    response = None
    if steady:
        r = np.linspace(min(r0, r1), max(r0, r1), 201)
        response = UnbalanceResponse(r, np.asarray(xs, dtype=np.float64), names, solver(r), unb, solver)
    return RunUp(r0, r1, np.asarray(xs, dtype=np.float64), names, unb, tuple(runs), model.size,
                 model.natural_hz.cpu().numpy(), response)  # fmt: skip


def _trace(a: float, schedule: Schedule, rec: Recorder) -> RunUpTrace:
    t = rec.sample_t
    peak, peak_t = rec.refined_peak()
    samples = rec.samples.permute(1, 2, 0, 3).cpu().numpy()  # (B, 2, n, P)
    return RunUpTrace(
        acceleration_rpm_per_s=a,
        time_s=t.cpu().numpy(),
        rpm=rad_s_to_rpm(schedule.omega(t)).cpu().numpy(),
        v_m=samples[:, 0],
        w_m=samples[:, 1],
        amplitude_m=rec.envelope[: rec.n_bins].sqrt().transpose(0, 1).cpu().numpy(),
        peak_amplitude_m=peak.cpu().numpy(),
        peak_rpm=rad_s_to_rpm(schedule.omega(peak_t)).cpu().numpy(),
        peak_time_s=peak_t.cpu().numpy(),
        n_steps=schedule.n_steps,
        revolutions_per_sample=rec.per_bin,
    )
