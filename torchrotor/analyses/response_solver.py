"""The unbalance response's solve: the forced eq. (17) at each speed, in the form the supports
need (the complex form's static solve in the rotating frame for isotropic supports, the
stationary real form driven at Omega for anisotropic ones: DRIVEN, picked once), and the
unbalances' positions as knots of a local basis (analyses/response.py: the module docstring)."""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import torch

from ..assembly import SystemMatrices
from ..basis import deflection
from ..batch import RotorBatch
from ..model import AXIAL_TOLERANCE
from ..modes.whirl import circles
from ..solve import SolveOptions
from ..solve.stationary import stationary_real_form
from ..solve.threads import solve_each
from ..validation import speeds_per_member, speeds_rad_s, user_stacklevel
from .discretise import with_knots

if TYPE_CHECKING:
    from .response import Unbalance

#: speeds solved at once: K(Omega) for all of them is (B, chunk, N, N) complex
CHUNK = 64


def rotating_frame(system: SystemMatrices, w: torch.Tensor, rhs: torch.Tensor):
    """Isotropic supports: the orbit z of K(Omega) z = rhs, static in the rotating frame; v = z,
    w = Im(z e^{j Omega t}) = Re(-j z e^{j Omega t})."""
    _, _, K = system.at(w)  # (B, s, N, N) rotating-frame stiffness at each speed
    x = solve_each(K, rhs[..., None])[..., 0]
    return x, -1j * x


def stationary_frame(system: SystemMatrices, w: torch.Tensor, rhs: torch.Tensor):
    """Any supports: the stationary real form driven at Omega (solve/stationary.py)."""
    n = system.layout.n
    M2, D2, K2 = stationary_real_form(system, w)
    o = w.to(torch.complex128)[..., None, None]
    q = solve_each(K2 - o**2 * M2 + 1j * o * D2, torch.cat([rhs, -1j * rhs], -1)[..., None])[..., 0]
    return q[..., :n], q[..., n:]


#: form -> the forced solve (x, y phasors of every coordinate) at speeds w (B, s) for rhs (B, s, N)
DRIVEN = {"complex": rotating_frame, "stationary": stationary_frame}


def _load_positions(unbalances: Sequence[Unbalance]) -> list[float]:
    """The positions (m) of the unbalances placed by `position` (a disk's is a knot already)."""
    return [float(u.position) for u in unbalances if u.position is not None]


def with_load_knots(batch: RotorBatch, unbalances: Sequence[Unbalance]) -> RotorBatch:
    """The batch with every unbalance's position a knot of its local basis (discretise.with_knots)."""
    return with_knots(batch, _load_positions(unbalances))


def check_load_knots(system: SystemMatrices, unbalances: Sequence[Unbalance]) -> SystemMatrices:
    """An assembled system is used as it is: warn where a load falls inside an element of its
    local basis (the response there is then off by up to ~1e-4; give the rotors' basis
    `extra_knots` at the loads, as `unbalance_response` does when it assembles the system)."""
    nodes = getattr(system.shaft_basis, "nodes", None)
    if nodes is None:
        return system
    tol = AXIAL_TOLERANCE * system.batch.length
    for x in _load_positions(unbalances):
        if ((nodes - x).abs().amin(1) > tol).any():
            warnings.warn(
                f"unbalance position = {x:g} m falls inside an element of the given system's local basis: "
                f"assemble it from rotor.with_basis(extra_knots=[{x:g}]) for the response at the load",
                stacklevel=user_stacklevel(),
            )
    return system


def major_semi_axis(xy: np.ndarray) -> np.ndarray:
    """The major semi-axis |forward| + |backward| of orbits with phasors xy (..., 2) of v and w."""
    forward, backward = circles(xy[..., 0], xy[..., 1])
    return np.abs(forward) + np.abs(backward)


class ResponseSolver:
    """The response (B, S, P, 2) of a system to unbalances at stations, for any speeds: the force
    (per unit Omega^2) and the stations' shapes are built once, each call is one solve per speed.
    Isotropic supports: the static solve in the rotating frame (module docstring), v = z,
    w = -j z.  Anisotropic ones: the stationary real form (solve/stationary.py) driven at Omega,
    (-Omega^2 M2 + j Omega D2 + K2) [x; y] = Omega^2 [f; -j f], f the unbalances' force vector."""

    def __init__(self, system: SystemMatrices, unbalances: Sequence[Unbalance], stations_m, form: str = "auto"):
        """form: 'auto' (the stationary form where a bearing is anisotropic), 'complex' or 'stationary'."""
        self.system = system
        self.driven = DRIVEN[SolveOptions.checked(system.batch, form).form]  # the form, picked once
        batch, L = system.batch, system.layout
        B, dev = len(batch), system.device
        xu = torch.tensor([[u.x(r) for u in unbalances] for r in batch.rotors], dtype=torch.float64, device=dev)
        me = torch.tensor(
            [u.magnitude * np.exp(1j * math.radians(u.phase_deg)) for u in unbalances],
            dtype=torch.complex128,
            device=dev,
        )
        self.force = torch.zeros(B, L.n, dtype=torch.complex128, device=dev)
        self.force[:, : L.n_shaft] = deflection(system.shaft_basis, xu).to(torch.complex128) @ me
        xs = torch.as_tensor(np.asarray(stations_m, dtype=np.float64), device=dev).expand(B, -1)
        self.stations = deflection(system.shaft_basis, xs).to(torch.complex128)  # (B, NS, P)
        self._memo: dict[tuple[int, float], np.ndarray] = {}

    def __call__(self, rpm: np.ndarray) -> np.ndarray:
        """(B, S, P, 2) complex phasors of v and w at rpm (S,)."""
        om = speeds_per_member(speeds_rad_s(rpm, None), len(self.system.batch), self.force.device)
        ns = self.system.layout.n_shaft
        out = []
        for start in range(0, om.shape[1], CHUNK):
            w = om[:, start : start + CHUNK]
            rhs = (w.to(torch.complex128) ** 2)[..., None] * self.force[:, None, :]  # (B, s, N)
            x, y = self.driven(self.system, w, rhs)
            v = torch.einsum("bip,bsi->bsp", self.stations, x[..., :ns])
            out.append(torch.stack([v, torch.einsum("bip,bsi->bsp", self.stations, y[..., :ns])], -1))
        return torch.cat(out, dim=1).cpu().numpy()

    def amplitude(self, rpm: float, member: int) -> np.ndarray:
        """(P,) the major semi-axis at one speed of one member, remembered (a peak's refinement
        asks for the same speeds at every station: bounded Brent starts from the same points)."""
        key = (member, float(rpm))
        if key not in self._memo:
            self._memo[key] = major_semi_axis(self(np.array([rpm]))[member, 0])
        return self._memo[key]
