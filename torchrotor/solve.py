"""One solve: eq. (17) as a first-order problem, eigenvalues by torch.linalg.eig.

With M = L L^T (Cholesky) and Z = L^{-T} y the system becomes y'' + C~ y' + K~ y = 0, and
    d/dt [y; y'] = [[0, I], [-K~, -C~]] [y; y'],
whose eigenvalues are those of eq. (17) (rotating frame) and whose eigenvectors' upper
halves give Z = L^{-T} y.  The transformed matrices are formed once per geometry.
"""
from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Sequence

import torch

from .assembly import SystemMatrices, _speeds, assemble
from .batch import RotorBatch
from .modes import Modes
from .rotor import Rotor

RPM = 2 * torch.pi / 60.0


class StateSpace:
    """Speed-independent pieces of the state matrix of one SystemMatrices."""

    def __init__(self, system: SystemMatrices):
        self.system = system
        self.chol = torch.linalg.cholesky(system.mass).to(torch.complex128)   # (B, N, N)
        t = self._congruence
        self.C0, self.C1 = t(system.damping), t(system.gyroscopic)
        self.K0, self.K1, self.K2 = t(system.stiffness), t(system.stiffness_1), t(system.stiffness_2)

    def _congruence(self, X: torch.Tensor) -> torch.Tensor:
        """L^{-1} X L^{-T}."""
        Y = torch.linalg.solve_triangular(self.chol, X, upper=False)
        return torch.linalg.solve_triangular(self.chol, Y.transpose(-1, -2), upper=False).transpose(-1, -2)

    def matrix(self, omega: torch.Tensor) -> torch.Tensor:
        """State matrices (B, S, 2N, 2N) at spin speeds omega (B, S) in rad/s."""
        om = omega.to(torch.complex128)[..., None, None]
        C = self.C0[:, None] + om * self.C1[:, None]
        K = self.K0[:, None] + om * self.K1[:, None] + om**2 * self.K2[:, None]
        B, S, N = C.shape[0], C.shape[1], C.shape[-1]
        A = C.new_zeros(B, S, 2 * N, 2 * N)
        A[..., :N, N:] = torch.eye(N, dtype=C.dtype, device=C.device)
        A[..., N:, :N] = -K
        A[..., N:, N:] = -C
        return A

    def coordinates(self, y: torch.Tensor) -> torch.Tensor:
        """Z = L^{-T} y for the upper half y (B, S, N, m)."""
        L = self.chol[:, None].expand(y.shape[0], y.shape[1], -1, -1)
        return torch.linalg.solve_triangular(L.transpose(-1, -2), y, upper=True)


_POOL: ThreadPoolExecutor | None = None
_POOL_LOCK = threading.Lock()


def _workers() -> int:
    return max(1, min(os.cpu_count() or 1, torch.get_num_threads()))


def eig(A: torch.Tensor, workers: int | None = None):
    """torch.linalg.eig over a batch (..., n, n), using every core on the CPU.

    LAPACK's geev is sequential per matrix and a batched call does not spread the batch over
    cores, so the batch is split into one chunk per core, each run by one thread with one
    intra-op thread (about 2x on 2 cores, measured in benchmarks/).  On a GPU it is one call.
    """
    workers = workers or _workers()
    flat = A.reshape(-1, *A.shape[-2:])
    if A.device.type != "cpu" or workers == 1 or flat.shape[0] < 2:
        return torch.linalg.eig(A)
    global _POOL
    with _POOL_LOCK:
        if _POOL is None or _POOL._max_workers < workers:
            _POOL = ThreadPoolExecutor(workers, thread_name_prefix="torchrotor-eig")
        threads = torch.get_num_threads()
        torch.set_num_threads(1)
        try:
            parts = list(_POOL.map(torch.linalg.eig, flat.tensor_split(workers)))
        finally:
            torch.set_num_threads(threads)
    lam = torch.cat([p[0] for p in parts]).reshape(A.shape[:-1])
    vec = torch.cat([p[1] for p in parts]).reshape(A.shape)
    return lam, vec


def _as_batch(rotors, device) -> RotorBatch:
    if isinstance(rotors, RotorBatch):
        return rotors
    return RotorBatch.stack(rotors, device=device)


def speeds_rad_s(rpm=None, omega=None) -> torch.Tensor:
    if (rpm is None) == (omega is None):
        raise ValueError("give exactly one of rpm= (rev/min) or omega= (rad/s)")
    if rpm is not None:
        return torch.as_tensor(rpm, dtype=torch.float64) * RPM
    return torch.as_tensor(omega, dtype=torch.float64)


def solve(rotors: Rotor | Sequence[Rotor] | RotorBatch | SystemMatrices, rpm=None, omega=None,
          device="cpu") -> Modes:
    """Natural modes of one rotor, a list of rotors of one layout, or a RotorBatch,
    at every speed given (rpm in rev/min, or omega in rad/s; shape (S,) or (B, S))."""
    system = rotors if isinstance(rotors, SystemMatrices) else assemble(_as_batch(rotors, device))
    om = _speeds(speeds_rad_s(rpm, omega).to(system.mass.device), len(system.batch), system.mass.device)
    state = StateSpace(system)
    A = state.matrix(om)
    lam, vec = eig(A)
    N = system.layout.n
    Z = state.coordinates(vec[..., :N, :])
    return Modes.from_eig(lam, Z, om, system)
