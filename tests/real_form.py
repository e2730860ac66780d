"""The real 2N-coordinate form of a rotor's equations of motion, written from the energies in
real coordinates independently of the complex rotating-frame reduction the solver uses
(torchrotor/assembly.py): its eigenvalues are those of eq. (17) and their conjugates
(tests/test_solver.py), and the tabulated bearings' speed dependence enters it on its own
(tests/test_bearing_tables.py).  docs/theory.md, section 4.
"""

from __future__ import annotations

import torch

from torchrotor.assembly import SystemMatrices, shaft_blocks
from torchrotor.sparse_matrix import Sparse
from torchrotor.validation import speeds_per_member


def real_form(system: SystemMatrices, omega: torch.Tensor):
    """The real 2N-coordinate form, written from the energies in real coordinates.

    q = [Q_V (NS), Q_W (NS), Q_xi (M ND), Q_eta (M ND)];  T = 1/2 q'^T M q' + q'^T N q
    + 1/2 q^T P q, so Lagrange gives M q'' + (N - N^T + C_b) q' + (K - P + K_b) q = 0.
    Independent of the complex reduction of eq. (17) (assembly.assemble), so comparing the two
    checks it; a reference for the tests, not a path of the solver.
    """
    L = system.layout
    Mt, Rd, Rp, Ks, G = (X.dense() for X in shaft_blocks(system.layout, system.shaft, system.disks, system.masses))
    br = system.bearings
    dk = system.disks
    om = speeds_per_member(omega, len(system.batch), Mt.device)[..., None, None]  # (B, S, 1, 1)
    ns, nd = L.n_shaft, L.n_disks * L.n_disk_modes
    n2 = 2 * ns + 2 * nd
    B, S = om.shape[:2]
    v, w = slice(0, ns), slice(ns, 2 * ns)
    xi, eta = slice(2 * ns, 2 * ns + nd), slice(2 * ns + nd, n2)
    ex = lambda a: a[:, None].expand(B, S, *a.shape[1:])  # noqa: E731
    Mt, Rd, Rp, Ks, G = map(ex, (Mt, Rd, Rp, Ks, G))
    MD, KDe, KDc = (ex(Sparse.block_diagonal(t).dense()) for t in (dk.mass, dk.elastic, dk.centrifugal))
    Kk, Kx, Cc, Cx = (ex(t.dense()) for t in (br.stiffness, br.cross_stiffness, br.damping, br.cross_damping))
    if system.bearing_tables is not None:  # each tabulated coefficient's difference from its mean, per speed
        d = system.batch.bearing_coefficient_changes(om[..., 0, 0])  # (B, S, n_bearings, 4)
        Kk, Kx, Cc, Cx = (
            X + torch.einsum("bsk,bkij->bsij", d[..., i], br.units) for i, X in enumerate((Kk, Kx, Cc, Cx))
        )
    z = lambda: Mt.new_zeros(B, S, n2, n2)  # noqa: E731
    M, N, P, K, C = z(), z(), z(), z(), z()
    GT = G.transpose(-1, -2)
    # kinetic: mass
    M[..., v, v] = M[..., w, w] = Mt + Rd
    M[..., xi, xi] = M[..., eta, eta] = MD
    M[..., xi, v] = M[..., eta, w] = -G
    M[..., v, xi] = M[..., w, eta] = -GT
    # kinetic: terms linear in velocity (Coriolis, gyroscopic, disk-shaft)
    N[..., v, w] = -om * (Mt + Rd)
    N[..., w, v] = om * (Mt + Rd - Rp)
    N[..., eta, v] = -om * G
    N[..., xi, w] = om * G
    N[..., v, eta] = -om * GT
    N[..., w, xi] = om * GT
    # kinetic: quadratic in displacement (centrifugal)
    P[..., v, v] = P[..., w, w] = om**2 * (Mt + Rd - Rp)
    P[..., xi, v] = P[..., eta, w] = om**2 * G
    P[..., v, xi] = P[..., w, eta] = om**2 * GT
    # potential: shaft strain, plate strain + centrifugal membrane stress
    K[..., v, v] = K[..., w, w] = Ks
    K[..., xi, xi] = K[..., eta, eta] = KDe + om**2 * KDc
    # bearings, eq. (11)
    K[..., v, v] += Kk + om * Cx
    K[..., w, w] += Kk + om * Cx
    K[..., v, w] += Kx - om * Cc
    K[..., w, v] -= Kx - om * Cc
    C[..., v, v] = C[..., w, w] = Cc
    C[..., v, w] = Cx
    C[..., w, v] = -Cx
    return M, N - N.transpose(-1, -2) + C, K - P
