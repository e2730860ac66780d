"""The run-up's modal model (docs/run-up.md): the stationary real form (solve/stationary.py)
projected on a real, M2-orthonormal basis P (q = P eta), the lowest undamped modes of the
symmetric part of K2 at the run's lowest speed, up to a cutoff, with the static shapes of the
unbalances' two force vectors and of unit forces at the bearings and pedestals, so that
eta'' + D(Omega) eta' + K(Omega) eta = Re(p g(t)).  D and K are made at an odd number of evenly
spaced speeds over the run and interpolated piecewise quadratically: exact where no bearing is
tabulated (D2 is linear, K2 quadratic in Omega).  The integrator: analyses/run_up_integrator.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from ..assembly import SystemMatrices
from ..solve.dense import generalized_eigh
from ..solve.stationary import real_blocks, stationary_real_form

#: speeds of the full form evaluated at once (each (B, s, 2N, 2N))
SPEED_CHUNK = 4


@dataclass(frozen=True)
class ModalModel:
    """The run-up's reduced equations for B rotors (module docstring); r = the basis size."""

    P: torch.Tensor  #: (B, 2N, r) real, P^T M2 P = I
    natural_hz: torch.Tensor  #: (B, m) the undamped modes kept, Hz
    nodes: torch.Tensor  #: (n,) rad/s, odd n >= 3, evenly spaced over the run's speeds
    D: torch.Tensor  #: (B, n, r, r) P^T D2 P at the nodes
    K: torch.Tensor  #: (B, n, r, r) P^T K2 P at the nodes
    force: torch.Tensor  #: (B, r) complex P^T [f; -j f]: the force is Re(force (Omega^2 - j alpha) e^{j phi})
    out: torch.Tensor  #: (B, 2, P, r) v and w at the stations, from eta

    @property
    def size(self) -> int:
        return int(self.P.shape[-1])

    def panel(self, omega: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The panel (three nodes 2p, 2p + 1, 2p + 2) of each speed omega (s,) rad/s, and u in
        [0, 2], the speed from the panel's first node in node spacings."""
        u = (omega - self.nodes[0]) / (self.nodes[1] - self.nodes[0])
        p = torch.floor(u / 2).clamp(0, (len(self.nodes) - 3) // 2).long()
        return p, u - 2 * p

    def coefficients(self, X: torch.Tensor) -> torch.Tensor:
        """(B, panels, 3, r, r): X (B, n, r, r) at the nodes as c0 + c1 u + c2 u^2 on each panel
        (the Lagrange polynomial through its three nodes)."""
        x0, x1, x2 = X[:, 0:-2:2], X[:, 1:-1:2], X[:, 2::2]
        return torch.stack([x0, -1.5 * x0 + 2 * x1 - 0.5 * x2, 0.5 * x0 - x1 + 0.5 * x2], 2)

    def matrices(self, omega: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(D, K) (B, s, r, r) at speeds omega (s,) rad/s: piecewise-quadratic interpolation."""
        p, u = self.panel(omega)
        powers = torch.stack([torch.ones_like(u), u, u * u], -1)  # (s, 3)
        return tuple(torch.einsum("sk,bskij->bsij", powers, self.coefficients(X)[:, p]) for X in (self.D, self.K))  # type: ignore[return-value]

    def unstable_rpm(self, count: int = 17) -> list[list[float]]:
        """Per member, the speeds (rpm) of `count` evenly spaced over the run at which the reduced
        rotor has a growing mode (an eigenvalue of [[0, I], [-K, -D]] with Re > 1e-9 |lambda|)."""
        om = torch.linspace(float(self.nodes[0]), float(self.nodes[-1]), count, dtype=torch.float64)
        D, K = self.matrices(om.to(self.P.device))
        eye = torch.eye(self.size, dtype=torch.float64, device=self.P.device).expand_as(K)
        A = torch.cat([torch.cat([torch.zeros_like(K), eye], -1), torch.cat([-K, -D], -1)], -2)
        lam = torch.linalg.eigvals(A)
        growing = (lam.real > 1e-9 * lam.abs().amax(-1, keepdim=True)).any(-1).cpu()  # (B, count)
        rpm = (om * 30 / math.pi).tolist()
        return [[rpm[i] for i in range(count) if row[i]] for row in growing.tolist()]

    def steady(self, omega0: float, alpha: float) -> torch.Tensor:
        """(B, r) complex phasor of the synchronous particular solution at the frozen speed omega0,
        for the force there (its tangential part -j alpha included): eta = Re(phasor e^{j phi})."""
        D, K = self.matrices(torch.tensor([omega0], dtype=torch.float64, device=self.P.device))
        eye = torch.eye(self.size, dtype=torch.float64, device=self.P.device)
        A = (K[:, 0] - omega0**2 * eye).to(torch.complex128) + 1j * omega0 * D[:, 0]
        return torch.linalg.solve(A, self.force * (omega0**2 - 1j * alpha))


def modal_model(
    system: SystemMatrices,
    force: torch.Tensor,
    stations: torch.Tensor,
    omega_range: tuple[float, float],
    cutoff_hz: float,
    n_modes: int | None,
    speed_nodes: int,
) -> ModalModel:
    """The ModalModel of `system` for the unbalance force vector force (B, N) complex (per unit
    m e Omega^2, ResponseSolver.force) with the stations' shapes stations (B, N_shaft, P), over
    speeds omega_range (lo, hi) rad/s: the modes below cutoff_hz (or the n_modes lowest)."""
    n, ns = force.shape[1], stations.shape[1]
    lo, hi = omega_range
    nodes = torch.linspace(lo, hi, speed_nodes, dtype=torch.float64, device=force.device)
    M2 = real_blocks(system.mass.to(torch.complex128))
    _, _, K_ref = stationary_real_form(system, nodes[:1])
    K_ref = 0.5 * (K_ref[:, 0] + K_ref[:, 0].transpose(-1, -2))
    hz, shapes = generalized_eigh(K_ref, M2)
    m = n_modes if n_modes is not None else int((hz < cutoff_hz).sum(-1).max())
    m = max(1, min(m, 2 * n))
    static = torch.linalg.solve(K_ref, point_loads(system, force))
    P = m_orthonormal(torch.cat([shapes[..., :m], static], -1), M2)
    D, K = [], []
    for start in range(0, speed_nodes, SPEED_CHUNK):
        _, D2, K2 = stationary_real_form(system, nodes[start : start + SPEED_CHUNK])
        D.append(torch.einsum("bir,bsij,bjq->bsrq", P, D2, P))
        K.append(torch.einsum("bir,bsij,bjq->bsrq", P, K2, P))
    Pc = P.to(torch.complex128)
    f2 = torch.cat([force, -1j * force], -1)  # [f; -j f]
    out = torch.stack([P[:, :ns], P[:, n : n + ns]], 1)  # (B, 2, N_shaft, r): x and y of the shaft
    out = torch.einsum("bip,bkir->bkpr", stations, out)
    return ModalModel(P, hz[:, :m], nodes, torch.cat(D, 1), torch.cat(K, 1), torch.einsum("bir,bi->br", Pc, f2), out)


def point_loads(system: SystemMatrices, force: torch.Tensor) -> torch.Tensor:
    """(B, 2N, e) the loads whose static shapes enrich the basis, in x and in y: the unbalances'
    two force vectors ([Re f; Im f] and [Im f; -Re f]: the force at phi = 0 and 90 degrees), unit
    forces at the bearings and pedestals (their damping and cross-coupling act at points and need the local
    flexibility there: without them the paper rotor's steady peaks are off by 2e-3, with them by
    4e-5; unit moments at the disks, as the eigen-solve's reduction adds, gain little here)."""
    L = system.layout
    n = L.n
    loads = torch.stack([torch.cat([force.real, force.imag], -1), torch.cat([force.imag, -force.real], -1)], -1)
    local = []
    if system.batch.n_bearings:  # each bearing's unit force on the shaft (and its pedestal)
        a = system.bearings.connections.to(torch.float64)  # (B, S, n_bearings) on the support coordinates
        local.append(a.new_zeros(a.shape[0], n, a.shape[-1]))
        local[-1][:, L.supports.to(a.device)] = a
    if L.n_pedestals:  # unit forces on the pedestals' own coordinates
        local.append(torch.eye(n, dtype=torch.float64, device=force.device)[:, L.pedestals].expand(len(force), -1, -1))
    for X in local:  # in x and in y
        zero = torch.zeros_like(X)
        loads = torch.cat([loads, torch.cat([X, zero], -2), torch.cat([zero, X], -2)], -1)
    return loads


def m_orthonormal(Q: torch.Tensor, M: torch.Tensor) -> torch.Tensor:
    """An M-orthonormal basis (B, n, k') of span(Q) (B, n, k), one k' for the batch: the Gram
    matrix's eigenvectors, directions that are numerically dependent in any member dropped, twice."""
    for _ in range(2):
        Q = Q / torch.einsum("bnk,bnm,bmk->bk", Q, M, Q).sqrt()[:, None, :]
        G = Q.transpose(-1, -2) @ M @ Q
        w, V = torch.linalg.eigh(0.5 * (G + G.transpose(-1, -2)))
        keep = int((w > 1e-12 * w[..., -1:]).sum(-1).min())
        Q = Q @ (V[..., -keep:] / w[..., -keep:].sqrt()[..., None, :])
    return Q
