"""A-posteriori error estimate of each mode: one hierarchical refinement step, at its own speed.

The basis V a rotor is solved on is a coordinate subset of a richer one V+: the local family
with one more polynomial degree on the same mesh (bending 6, shear 5: the bubbles are
hierarchical, so V's functions are V+'s) and one more plate mode per disk (the first ND are the
same modes); the paper family with twice NS1 and NS2 (it converges like 1/NS1, so doubling
halves its error) and one more plate mode.  Split V+'s coordinates into V's (a) and the new ones
(b).  With T(lambda) = lambda^2 M + lambda C(Omega) + K(Omega) of eq. (17) on V+, an eigenvalue
of V+ solves det(T_aa - T_ab T_bb^-1 T_ba) = 0.  Every block of eq. (17) is complex symmetric
(T^T = T), so a mode's left eigenvector is its right one, z^T, and to first order the step from
V's eigenpair (lambda, z) to V+'s eigenvalue is

    delta = (z^T T_ab T_bb(lambda)^-1 T_ba z - z^T T_aa(lambda) z) / (z^T (2 lambda M_aa + C_aa) z).

(z^T T_aa z is zero for an exact eigenpair of V and measures a reduced solve's own error.)  If V+
is at least twice as accurate as V, V's relative error is below

    SAFETY |delta| / |lambda + j Omega|,   SAFETY = 2,

the estimate `Modes.error_estimate()` returns: gyroscopics, damping, spin stiffening and the
disk coupling all enter, at the mode's own speed.  tests/test_error_estimate.py checks that it
bounds the true error against much finer solves.
"""

from __future__ import annotations

import numpy as np
import torch
from scipy.sparse.linalg import splu

from ..assembly import MATRIX_FIELDS, SystemMatrices, assemble, at_speeds
from ..basis import ShaftBasis
from ..basis.local import LocalShaftBasis
from ..basis.paper import PaperShaftBasis
from ..sparse_matrix import Sparse, wants_sparse
from ..units import hz_to_rad_s

SAFETY = 2.0
ROUND_OFF = 1e-12  # below this, differences of two eigensolutions are noise


def richer_system(system: SystemMatrices) -> SystemMatrices:
    """V+: the same rotors on the next basis of the hierarchy (module docstring)."""
    batch, basis = system.batch, system.shaft_basis
    nd = system.layout.n_disk_modes
    richer: ShaftBasis
    if isinstance(basis, LocalShaftBasis):
        richer = LocalShaftBasis(batch, basis.elements_per_span, basis.bending_degree + 1, basis.shear_degree + 1)
    else:
        richer = PaperShaftBasis(2 * basis.n_bending, 2 * basis.n_shear, batch.length)
    # rigid disks (ND = 0) are a model, not a truncation: they stay rigid
    return assemble(batch, shaft_basis=richer, n_disk_modes=nd + 1 if nd else 0)


def _selection(small: torch.Tensor, big: torch.Tensor, what: str) -> torch.Tensor:
    """Indices i with big[i] == small[k] for every function k (values at sample points, rows:
    functions (n, P) of member 0): each row matched by a random projection of its values (8
    numbers per function, so matching costs n n+ 8, not a least-squares fit of n+ unknowns on P
    points), then checked point by point."""
    gen = torch.Generator(device="cpu").manual_seed(0)
    R = torch.randn(small.shape[-1], 8, dtype=small.dtype, generator=gen).to(small.device)
    index = torch.cdist(small @ R, big @ R).argmin(1)
    scale = small.abs().amax(-1, keepdim=True).clamp_min(1e-300)
    if not bool(((big[index] - small).abs() <= 1e-7 * scale).all()):
        raise RuntimeError(f"the richer basis does not contain the {what} functions as coordinates")
    return index


def embedding(system: SystemMatrices, richer: SystemMatrices) -> tuple[torch.Tensor, torch.Tensor]:
    """V's coordinates within V+ (n,), and the new ones (n+ - n,), in V+'s numbering."""
    L, Lp = system.layout, richer.layout
    length = float(system.batch.length[0])
    x = torch.linspace(0, length, 8 * Lp.n_shaft + 16, dtype=torch.float64, device=system.device)
    x = x[None].expand(len(system.batch), -1) * (system.batch.length[:, None] / length)
    bend = _selection(system.shaft_basis.bending(x)[0], richer.shaft_basis.bending(x)[0], "bending")
    shear = _selection(system.shaft_basis.shear(x)[0], richer.shaft_basis.shear(x)[0], "shear") + Lp.n_bending
    disks = [Lp.n_shaft + k * Lp.n_disk_modes + torch.arange(L.n_disk_modes) for k in range(len(L.elastic))]
    pedestals = torch.arange(Lp.pedestals.start, Lp.n)  # the same coordinates in both
    keep = torch.cat([bend, shear.to(bend.dtype)] + [d.to(bend.device) for d in [*disks, pedestals]])
    new = torch.ones(Lp.n, dtype=torch.bool, device=keep.device)
    new[keep] = False
    return keep, torch.nonzero(new).flatten()


def _blocks(richer: SystemMatrices, rows: torch.Tensor, cols: torch.Tensor, sparse: bool):
    """The (rows, cols) blocks of V+'s speed-split matrices (dense, or sparse for a long rotor),
    and of its tabulated bearings' unit matrices (or None), for combining at each speed."""
    picked = [richer.sparse(f).select(rows, cols).to(torch.complex128) for f in MATRIX_FIELDS]
    tables = richer.bearing_tables
    pick = lambda X: X[..., rows, :][..., cols].to(torch.complex128)  # noqa: E731
    mats = picked if sparse else [X.dense() for X in picked]
    return mats, None if tables is None else tables.transformed(pick)


def _at(blocks, om: torch.Tensor):
    """M, C(Omega), K(Omega) of one block at speeds om (B,)."""
    (M, C0, C1, K0, K1, K2), tables = blocks
    C, K = at_speeds(C0, C1, K0, K1, K2, om[:, None], tables)
    return M, C[:, 0], K[:, 0]


def hierarchy_blocks(system: SystemMatrices):
    """V+'s (new, V), (new, new) and (V, V) blocks: built once per geometry, by its workspace
    (solve/workspace.py), for every error estimate of its modes; sparse where V's coordinates are
    many (solve/sparse.py's rule) and no bearing is tabulated."""
    richer = richer_system(system)
    a, b = embedding(system, richer)
    sparse = wants_sparse(system) and richer.bearing_tables is None
    return [_blocks(richer, r, c, sparse) for r, c in ((b, a), (b, b), (a, a))]


def _steps_dense(lam: torch.Tensor, z: torch.Tensor, om: torch.Tensor, blocks) -> torch.Tensor:
    """The first-order steps delta (B, m) of the modes lam (B, m), z (B, N, m) at speeds om (B,)."""
    ba, bb, aa = blocks
    (Mba, Cba, Kba), (Mbb, Cbb, Kbb), (Maa, Caa, Kaa) = (_at(X, om) for X in (ba, bb, aa))
    lam_r = lam[:, None, :]  # (B, 1, m)
    Tba_z = lam_r**2 * (Mba @ z) + lam_r * (Cba @ z) + Kba @ z  # (B, nb, m)
    lam_t = lam[:, :, None, None]  # (B, m, 1, 1)
    Tbb = lam_t**2 * Mbb[:, None] + lam_t * Cbb[:, None] + Kbb[:, None]
    x = torch.linalg.solve(Tbb, Tba_z.transpose(1, 2).unsqueeze(-1)).squeeze(-1)  # (B, m, nb)
    coupled = (Tba_z.transpose(1, 2) * x).sum(-1)
    Mz, Caz = Maa @ z, Caa @ z
    own = (z * (lam_r**2 * Mz + lam_r * Caz + Kaa @ z)).sum(-2)
    slope = (z * (2 * lam_r * Mz + Caz)).sum(-2)
    return (coupled - own) / slope


def _steps_sparse(lam: torch.Tensor, z: torch.Tensor, om: torch.Tensor, blocks) -> torch.Tensor:
    """`_steps_dense` on sparse blocks, member by member: T_bb(lambda) factorised once per mode by a
    sparse LU (it is banded), never a dense (m, nb, nb) batch."""
    out = torch.empty(lam.shape, dtype=torch.complex128)
    for b in range(lam.shape[0]):
        w = float(om[b])
        at = [
            (M.csr(b), (C0 + w * C1).coalesced().csr(b), (K0 + w * K1 + w * w * K2).coalesced().csr(b))
            for (M, C0, C1, K0, K1, K2), _ in blocks
        ]
        (Mba, Cba, Kba), (Mbb, Cbb, Kbb), (Maa, Caa, Kaa) = at
        lb, zb = lam[b].cpu().numpy(), z[b].cpu().numpy()
        Tba_z = lb**2 * (Mba @ zb) + lb * (Cba @ zb) + Kba @ zb  # (nb, m)
        coupled = np.array(
            [Tba_z[:, i] @ splu((l * l * Mbb + l * Cbb + Kbb).tocsc()).solve(Tba_z[:, i]) for i, l in enumerate(lb)]
        )
        Mz, Caz = Maa @ zb, Caa @ zb
        own = (zb * (lb**2 * Mz + lb * Caz + Kaa @ zb)).sum(0)
        slope = (zb * (2 * lb * Mz + Caz)).sum(0)
        out[b] = torch.as_tensor((coupled - own) / slope)
    return out.to(lam.device)


def mode_errors(eigenvalues: torch.Tensor, vectors: torch.Tensor, omega: torch.Tensor, blocks) -> torch.Tensor:
    """Relative error estimate (B, S, m) of modes (eigenvalues (B, S, m), coordinates (B, S, N, m))
    on the system whose `hierarchy_blocks` are given."""
    B, S, N, m = vectors.shape
    out = torch.empty(B, S, m, dtype=torch.float64, device=vectors.device)
    Z = vectors / vectors.abs().amax(-2, keepdim=True).clamp_min(1e-300)
    steps = _steps_sparse if isinstance(blocks[0][0][0], Sparse) else _steps_dense
    for s in range(S):  # one speed at a time keeps memory at one speed's
        om = omega[:, s]
        delta = steps(eigenvalues[:, s], Z[:, s], om, blocks)
        stationary = (eigenvalues[:, s] + 1j * om[:, None]).abs()
        rel = SAFETY * delta.abs() / stationary.clamp_min(1e-300)
        # a free rotor's rigid-body modes (zero frequency) are exact in both bases
        rigid = stationary <= 1e-7 * stationary.nan_to_num(0.0).amax(-1, keepdim=True)
        out[:, s] = torch.where(rigid, torch.zeros_like(rel), rel)
    return out.clamp_min(ROUND_OFF)


def reduction_errors(
    eigenvalues: torch.Tensor, coordinates: torch.Tensor, omega: torch.Tensor, system: SystemMatrices, reduction
) -> torch.Tensor:
    """Relative error (B, S, m) of modes solved on a ModalReduction P, against the full V;
    coordinates: the modes' reduced coordinates y (B, S, r, m) on `reduction.projection` (any scale).

    The projected eigenpair (lambda, z = P y) leaves the residual r = T(lambda) z, with
    P^T r = 0: r lies on the undamped modes psi_k (k > m) the reduction left out, r = sum_k
    c_k M psi_k.  The first-order step to V's eigenvalue is delta = r^T T_cc^-1 r / (z^T
    T'(lambda) z) with T_cc ~ diag(w_k^2 + lambda^2) on those modes, so

        |delta| <= sum_k |c_k|^2 / (w_k^2 - |lambda|^2) / |z^T T' z|
                <= F r^H (K_r + s^2 M)^-1 r / |z^T T' z|,   F = (w_x^2 + s^2) / (w_x^2 - |lambda|^2)

    with s the reduction's shift and w_x the lowest undamped frequency left out (F is largest
    there).  A mode at or past w_x is not resolved: its estimate is infinite.
    """
    dev = system.device
    s2 = (hz_to_rad_s(reduction.shift_hz.to(dev)) ** 2)[:, None, None]
    shifted = reduction.shifted  # (K_r + s^2 M)^-1, factorised once
    wx2 = (hz_to_rad_s(reduction.excluded_hz.to(dev)) ** 2)[:, None]  # (B, 1)
    P = reduction.projection.to(torch.complex128)
    # the speed-split matrices applied to the basis once: (B, N, r) each
    MP, C0P, C1P, K0P, K1P, K2P = (system.sparse(f) @ P for f in MATRIX_FIELDS)
    tables = system.bearing_tables
    UP = None if tables is None else tables.units.to(torch.complex128) @ P[:, None]  # (B, n_bearings, N, r)
    B, S, _, m = coordinates.shape
    out = torch.empty(B, S, m, dtype=torch.float64, device=coordinates.device)
    for s in range(S):
        om = omega[:, s].to(torch.complex128)[:, None, None]
        y = coordinates[:, s]  # (B, r, m)
        lam = eigenvalues[:, s, None, :]
        Mz, Cz = MP @ y, C0P @ y + om * (C1P @ y)
        Kz = K0P @ y + om * (K1P @ y) + om**2 * (K2P @ y)
        if tables is not None:  # the tabulated bearings at this speed (at_speeds' terms, on P y)
            wC, wK = (w[:, 0] for w in tables.weights(omega[:, s : s + 1]))
            Uy = torch.einsum("bknr,brm->bknm", UP, y)
            Cz, Kz = Cz + torch.einsum("bk,bknm->bnm", wC, Uy), Kz + torch.einsum("bk,bknm->bnm", wK, Uy)
        r = lam**2 * Mz + lam * Cz + Kz
        x = torch.complex(shifted(r.real), shifted(r.imag))
        energy = (r.conj() * x).sum(-2).real  # (B, m), >= 0
        slope = ((P @ y) * (2 * lam * Mz + Cz)).sum(-2).abs()
        lam2 = eigenvalues[:, s].abs() ** 2
        factor = torch.where(
            lam2 < wx2, (wx2 + s2[:, 0]) / (wx2 - lam2).clamp_min(1e-300), torch.full_like(lam2, float("inf"))
        )
        factor = torch.where(torch.isinf(wx2), torch.ones_like(factor), factor)  # nothing left out
        stationary = (eigenvalues[:, s] + 1j * omega[:, s, None]).abs()
        rel = SAFETY * factor * energy / slope.clamp_min(1e-300) / stationary.clamp_min(1e-300)
        rigid = stationary <= 1e-7 * stationary.nan_to_num(0.0).amax(-1, keepdim=True)
        out[:, s] = torch.where(rigid, torch.zeros_like(rel), rel)
    bad = shifted.not_positive_definite
    if bool(bad.any()):  # no positive definite shifted stiffness: no bound
        out[bad] = float("inf")
    return out
