"""The run-up's integrator (docs/run-up.md; the modal model: analyses/run_up_model.py).

The stationary real form (solve/stationary.py) at the instantaneous speed Omega(t) = Omega0 + alpha t,

    M2 q'' + D2(Omega) q' + K2(Omega) q = Re([f; -j f] (Omega^2 - j alpha) e^{j phi}),   phi' = Omega,

is projected on a real, M2-orthonormal basis P (q = P eta): the lowest undamped modes of the
symmetric part of K2 at the run's lowest speed, up to a cutoff, with the static shapes of the
unbalances' two force vectors, so eta'' + D(Omega) eta' + K(Omega) eta = Re(p g(t)).  D and K are
made at an odd number of evenly spaced speeds over the run and interpolated piecewise
quadratically: exact where no bearing is tabulated (D2 is linear, K2 quadratic in Omega).  The
implicit midpoint rule (A-stable, second order, exact energy balance for the quadratic energy)
steps z = [eta; eta']: the step matrices of a chunk of steps are one batched solve (the speed
at every step is known in advance), the loop itself only batched mat-vecs.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch

from .run_up_model import ModalModel

#: steps whose step matrices are made in one batched solve
CHUNK = 256


@dataclass(frozen=True)
class Schedule:
    """The run's speed schedule: Omega(t) = omega0 + alpha t (rad/s), t in [0, duration], n_steps steps."""

    omega0: float
    alpha: float  #: rad/s^2, nonzero
    duration: float  #: s
    n_steps: int

    @property
    def h(self) -> float:
        return self.duration / self.n_steps

    def omega(self, t: torch.Tensor) -> torch.Tensor:
        return self.omega0 + self.alpha * t

    def angle(self, t: torch.Tensor) -> torch.Tensor:
        """phi(t) = omega0 t + alpha t^2 / 2, rad (the reference mark at 0 at t = 0)."""
        return self.omega0 * t + 0.5 * self.alpha * t * t

    def time_at_angle(self, phi: torch.Tensor) -> torch.Tensor:
        """The time (s) at which the shaft has turned phi (rad)."""
        w0, a = self.omega0, self.alpha
        return 2 * phi / (w0 + torch.sqrt((w0 * w0 + 2 * a * phi).clamp_min(0)))


def initial_state(model: ModalModel, schedule: Schedule) -> torch.Tensor:
    """(B, 2r) z(0): the steady synchronous response at the starting speed (ModalModel.steady),
    position Re(phasor) and velocity Re(j omega0 phasor) (phi = 0 at t = 0)."""
    q0 = model.steady(schedule.omega0, schedule.alpha)
    return torch.cat([q0.real, (1j * schedule.omega0 * q0).real], -1)


def integrate(
    model: ModalModel,
    schedule: Schedule,
    record: Callable[[int, torch.Tensor], None],
    z0: torch.Tensor | None = None,
    tick: Callable[[int], None] | None = None,
) -> torch.Tensor:
    """Implicit midpoint from z0 (default initial_state) over the schedule; record(first, states)
    gets the states (c, B, 2r) of steps first .. first + c - 1 (step 0 first, alone); tick(c)
    after each chunk.  Returns the final state (B, 2r).

    The midpoint rule for eta' = v, v' = b - D v - K eta (D, K, b at the step's midpoint time):
    eliminating eta+ gives G v+ = -h K eta + (2 I - G) v + h b with G = I + h/2 D + h^2/4 K, so
    v+ = G^-1 W z + g (W = [-h K, 2 I - G], g = h G^-1 b) and eta+ = eta + h/2 (v + v+).  Per
    chunk of steps the G^-1 are one batched inverse; the loop (recur) does mat-vecs only."""
    r, h = model.size, schedule.h
    z = initial_state(model, schedule) if z0 is None else z0
    record(0, z[None])
    eye = torch.eye(r, dtype=torch.float64, device=z.device)
    # G = I + h/2 D + h^2/4 K and K on each panel, as polynomials in u; (panels, 3, B, r, r)
    Dc, Kc = (model.coefficients(X).permute(1, 2, 0, 3, 4) for X in (model.D, model.K))
    Gc = (h / 2) * Dc + (h * h / 4) * Kc
    Gc[:, 0] += eye
    for start in range(0, schedule.n_steps, CHUNK):
        stop = min(start + CHUNK, schedule.n_steps)
        steps = torch.arange(start, stop, dtype=torch.float64, device=z.device)
        panel, u = model.panel(schedule.omega((steps + 0.5) * h))
        states: list[torch.Tensor] = []
        for p in torch.unique_consecutive(panel).tolist():  # the chunk's steps panel by panel
            sel = (panel == p).nonzero()[:, 0]
            tm = (steps[sel] + 0.5) * h
            om, x = schedule.omega(tm), u[sel][:, None, None, None]  # (s,), (s, 1, 1, 1)
            G = Gc[p, 0] + x * (Gc[p, 1] + x * Gc[p, 2])  # (s, B, r, r)
            K = Kc[p, 0] + x * (Kc[p, 1] + x * Kc[p, 2])
            b = (model.force * ((om**2 - 1j * schedule.alpha) * torch.exp(1j * schedule.angle(tm)))[:, None, None]).real
            W = torch.cat([-h * K, 2 * eye - G], -1)  # (s, B, r, 2r)
            Gi = torch.linalg.inv_ex(G)[0]
            g = h * (Gi @ b[..., None])  # (s, B, r, 1)
            z = states[-1][-1] if states else z
            states.append(recur(W, Gi, g, z[..., None], h)[..., 0])
        chunk = torch.cat(states)
        z = chunk[-1]
        record(start + 1, chunk)
        if tick is not None:
            tick(stop - start)
    return z


def recur(
    W: torch.Tensor, Gi: torch.Tensor, g: torch.Tensor, z: torch.Tensor, h: float, in_numpy: bool | None = None
) -> torch.Tensor:
    """The states z_1 .. z_n (n, B, 2r, 1) from z_0 = z (B, 2r, 1) = [eta; v] by the midpoint
    steps v+ = Gi (W z) + g, eta+ = eta + h/2 (v + v+) (integrate): the only sequential part,
    two batched mat-vecs per step.  On the CPU in numpy, whose small matmul costs about 5 us
    against torch's 10-20 us (and far more where torch's threads wait on a busy machine's
    cores); elsewhere in torch (in_numpy: which, None for this rule)."""
    r = Gi.shape[-1]
    if not (W.device.type == "cpu" if in_numpy is None else in_numpy):
        out = []
        for Wi, Gii, gi in zip(W.unbind(0), Gi.unbind(0), g.unbind(0)):
            v = torch.baddbmm(gi, Gii, Wi @ z)
            z = torch.cat([z[:, :r] + (h / 2) * (z[:, r:] + v), v], 1)
            out.append(z)
        return torch.stack(out)
    Wn, Gn, gn = W.numpy(), Gi.numpy(), g.numpy()
    states, zn = np.empty((len(Wn), *z.shape)), z.numpy()
    half = h / 2
    for i in range(len(Wn)):
        out = states[i]
        v = np.matmul(Gn[i], np.matmul(Wn[i], zn), out=out[:, r:])
        v += gn[i]
        eta = np.add(zn[:, r:], v, out=out[:, :r])
        eta *= half
        eta += zn[:, :r]
        zn = out
    return torch.from_numpy(states)


def revolutions(schedule: Schedule) -> float:
    """How many revolutions the shaft turns over the schedule."""
    t = torch.tensor(schedule.duration, dtype=torch.float64)
    return float(schedule.angle(t)) / (2 * math.pi)


class Recorder:
    """The history reduced as it comes (record of `integrate`): per station the largest radius
    sqrt(v^2 + w^2) over every step and its step; per bin of `per_bin` revolutions the largest
    radius in it; v and w at each bin's end, the reference mark's passage (phi = 2 pi k per_bin),
    interpolated linearly between the steps around it."""

    def __init__(self, model: ModalModel, schedule: Schedule, per_bin: int):
        self.model, self.schedule, self.per_bin = model, schedule, per_bin
        B, _, P, _ = model.out.shape
        self.n_bins = int(revolutions(schedule) // per_bin)
        dev = model.P.device
        phi = 2 * math.pi * per_bin * torch.arange(1, self.n_bins + 1, dtype=torch.float64, device=dev)
        self.sample_t = schedule.time_at_angle(phi).clamp_max(schedule.duration)
        self.envelope = torch.zeros(self.n_bins + 1, B, P, dtype=torch.float64, device=dev)  # r^2; last: the tail
        self.samples = torch.zeros(self.n_bins, B, 2, P, dtype=torch.float64, device=dev)
        self.peak = torch.full((B, P), -1.0, dtype=torch.float64, device=dev)
        self.peak_step = torch.zeros(B, P, dtype=torch.long, device=dev)
        #: r^2 at the peak's step and its two neighbours (NaN: not yet seen, or past the run's end)
        self.around = torch.full((B, P, 3), math.nan, dtype=torch.float64, device=dev)
        self.previous: torch.Tensor | None = None

    def __call__(self, first: int, states: torch.Tensor) -> None:
        s, r = self.schedule, self.model.size
        y = torch.einsum("bkpr,cbr->cbkp", self.model.out, states[..., :r])  # (c, B, 2, P)
        r2 = (y * y).sum(2)
        steps = torch.arange(first, first + len(states), device=y.device)
        phi = s.angle(steps.to(torch.float64) * s.h)
        bins = torch.floor(phi / (2 * math.pi * self.per_bin)).long().clamp(0, self.n_bins)
        self.envelope.scatter_reduce_(0, bins[:, None, None].expand_as(r2), r2, "amax")
        pending = (self.peak_step == first - 1) & torch.isnan(self.around[..., 2])
        self.around[..., 2] = torch.where(pending, r2[0], self.around[..., 2])
        top, at = r2.max(0)
        better = top > self.peak
        self.peak = torch.where(better, top, self.peak)
        self.peak_step = torch.where(better, at + first, self.peak_step)
        last = (self.previous * self.previous).sum(1)[None] if self.previous is not None else r2[:1] * math.nan
        ext = torch.cat([last, r2, r2[:1] * math.nan])  # steps first - 1 .. first + c
        near = torch.stack([ext.gather(0, (at + d)[None])[0] for d in range(3)], -1)
        self.around = torch.where(better[..., None], near, self.around)
        ext = y if self.previous is None else torch.cat([self.previous[None], y])
        base = first - (0 if self.previous is None else 1)
        u = self.sample_t / s.h
        n = torch.floor(u).long().clamp_max(s.n_steps - 1)
        inside = (n >= base) & (n + 1 < base + len(ext))
        if bool(inside.any()):
            j = inside.nonzero()[:, 0]
            frac = (u[j] - n[j])[:, None, None, None]
            self.samples[j] = (1 - frac) * ext[n[j] - base] + frac * ext[n[j] - base + 1]
        self.previous = y[-1]

    def refined_peak(self) -> tuple[torch.Tensor, torch.Tensor]:
        """(B, P) the peak radius and its time (s): the parabola through r^2 at the largest step and
        its neighbours (the step itself at the run's ends), so that a fast run's peak is not held to
        the step's resolution in speed."""
        left, mid, right = self.around.unbind(-1)
        a = (left + right - 2 * mid) / 2
        b = (right - left) / 2
        ok = torch.isfinite(a) & (a < 0)
        x = torch.where(ok, (-b / torch.where(ok, 2 * a, 1.0)).clamp(-1, 1), 0.0)
        top = torch.where(ok, mid + b * x + a * x * x, self.peak)
        return top.sqrt(), (self.peak_step.to(torch.float64) + x) * self.schedule.h
