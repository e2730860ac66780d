"""Where each solved mode keeps its strain energy, and whether the disks' moments on the shaft
cancel: what the mode types are read from (a part of every form's modes, modes/base.py).

A reduced solve's modes are Z = P q on its basis P (M-orthonormal, the same at every speed), so
each part's energy z^H K z is q^H (P^T K P) q: the part matrices are projected once and the
modes are never expanded to the full coordinates (both quantities are ratios, free of each
mode's scale).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from ..sparse_matrix import Sparse

if TYPE_CHECKING:
    from .base import SolvedModes


def part_names(modes: SolvedModes) -> list[str]:
    """Names of the last axis of strain_energy_fractions(); disks count from 0, as everywhere (disk_0 is disks[0])."""
    return ["shaft_bending", "shaft_shear", "bearings"] + [f"disk_{i}" for i in range(modes.system.layout.n_disks)]


def _on_rows(modes: SolvedModes, rows: slice | torch.Tensor) -> tuple[torch.Tensor | None, torch.Tensor]:
    """(P_rows (B, n_rows, r), q (B, S, r, m)) for a reduced solve (Z[rows] = P_rows q), or
    (None, Z[..., rows, :]) for a full one (`basis_coordinates`)."""
    P, X = modes.basis_coordinates()
    return (None, X[..., rows, :]) if P is None else (P[:, rows, :], X)


def _energy(K: torch.Tensor | Sparse, P: torch.Tensor | None, z: torch.Tensor) -> torch.Tensor:
    """z^H K' z per mode (B, S, m), K' = K (B, n, n) on z = Z's rows, or with z = q on the basis
    rows P (B, n, r): a part with few rows (a disk's plate modes) expands them, P q (n (r + n)
    products per mode), a larger one is projected, P^T K P (r^2 per mode)."""
    if P is not None:
        n, r = P.shape[-2], P.shape[-1]
        if n * (r + n) < r * r:
            z, P = P.to(z.dtype)[:, None] @ z, None  # a batched product: no copy of z (einsum made one)
        else:
            P = P.to(K.values.dtype if isinstance(K, Sparse) else K.dtype)
            K = P.transpose(-1, -2) @ (K @ P)  # a sparse K times P: never dense
    if isinstance(K, Sparse):
        K = K.dense()
    Kz = K.to(z.dtype)[:, None] @ z
    return (z.conj() * Kz).sum(-2).real


def strain_energy_fractions(modes: SolvedModes) -> torch.Tensor:
    """Share of each mode's potential energy per part (B, S, m, parts), rows sum to 1: shaft
    bending (E I), shaft shear (k G A), bearings (direct k), and each disk's plate strain +
    centrifugal membrane energy.  Rigid-body modes of a free rotor have none and give NaN."""
    sysm, L = modes.system, modes.system.layout
    parts = [
        _energy(sysm.shaft.bending_stiffness, *_on_rows(modes, L.bending)),
        _energy(sysm.shaft.shear_stiffness, *_on_rows(modes, L.shear)),
        # the bearings' springs on their relative deflections, and the pedestals' to the ground
        _energy(sysm.bearings.stiffness + sysm.bearings.pedestal_stiffness, *_on_rows(modes, L.supports)),
    ]
    om2 = modes.omega[..., None] ** 2  # (B, S, 1)
    for i in range(L.n_disks):
        slot = L.elastic_slot(i)
        if slot is None:  # a rigid disk holds no strain energy
            parts.append(torch.zeros_like(parts[0]))
            continue
        rows = _on_rows(modes, L.disk(i))
        parts.append(
            _energy(sysm.disks.elastic[:, slot], *rows) + om2 * _energy(sysm.disks.centrifugal[:, slot], *rows)
        )
    E = torch.stack(parts, dim=-1)
    return E / E.sum(-1, keepdim=True)


def disk_moment_balance(modes: SolvedModes) -> torch.Tensor:
    """|sum_i m_i| / sum_i |m_i| (B, S, m): how far the disks' inertia moments on the shaft,
    m_i = g_i . Z_Di, cancel (0: they cancel, 1: all in phase), over the elastic disks (needs one)."""
    L = modes.system.layout
    g = modes.system.disks.moment  # (B, M_e, ND)
    moments = []
    for slot, i in enumerate(L.elastic):
        P, z = _on_rows(modes, L.disk(i))
        gi = g[:, slot] if P is None else torch.einsum("bk,bkr->br", g[:, slot], P)
        moments.append((gi.to(z.dtype)[:, None, None, :] @ z)[..., 0, :])
    m = torch.stack(moments, dim=-1)  # (B, S, m, M)
    return m.sum(-1).abs() / m.abs().sum(-1).clamp_min(1e-300)
