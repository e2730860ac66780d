"""The reduced solve (`cutoff_hz=`, by default for the local basis).

Project eq. (17) onto the lowest m modes Psi of the undamped, non-rotating system
(K_r Psi = M Psi diag(w^2), real symmetric: batched eigh), m = every mode below
`margin * cutoff_hz`, enriched with static shapes under bearing forces and disk moments and with
each mode's first-order change with speed (Krylov vectors of the gyroscopic and spin-stiffening
matrices), re-diagonalised.  Psi^T M Psi = I, and the small complex problem with Psi^T C(Omega) Psi
and Psi^T K(Omega) Psi is solved at every speed with the same Psi (it does not depend on speed).
Each rotor of a batch gets its own Psi (its own m), so its result does not depend on the other
rotors.  `Modes.error_estimate()` bounds the projection's error with the discretisation's, and
`Modes.residual()` says how well each mode solves the full problem.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import torch

from ..assembly import MATRIX_FIELDS, SystemMatrices
from ..basis.refine import ceiling_from_frequencies
from ..modes.complex import sort_order
from ..sparse_matrix import wants_sparse
from ..units import hz_to_rad_s, rad_s_to_hz
from .dense import SPDSolver, generalized_eigh, real_congruence
from .enrichment import enriched
from .screen import screen_matrices, solve_members
from .sparse import MemberMatrices, ShiftedFactors, lowest_modes
from .state_space import StateSpace
from .threads import one_thread

#: the most memory the reduced eig's speeds take at once (state matrices, workspace, vectors)
EIG_CHUNK_BYTES = 512 * 2**20


class ModalReduction:
    """The lowest undamped, non-rotating modes of each rotor of a SystemMatrices, enriched.

    The reference problem is M psi w^2 = K_r psi with K_r the real part of K0 (shaft, disks,
    direct bearing stiffness; cross-coupling and damping are left to the projected problem).
    The modes below margin * cutoff_hz are enriched (enrich=True) with what they miss, then
    re-diagonalised on that subspace (Rayleigh-Ritz); see `_enrichment`.

    cutoff_hz: a frequency, one per member (B,), or "ceiling": each member's own frequency
    ceiling (`refine.ceiling_from_frequencies`: the basis's `max_frequency_hz`, or 1.5 x the
    frequency of its (modes / 2)-th undamped mode).

    Each member gets its own basis (its own mode count), so its result does not depend on
    which rotors share its batch; members whose bases have the same size are solved together
    (`groups`: (members, shapes (g, N, r) M-orthonormal, natural_hz (g, r))).  Members not in
    `members` (failed ones, whose results are discarded) get the min_modes lowest modes.
    `shift_hz` (B,) and `excluded_hz` (B,), the lowest undamped frequency left out (inf if
    none), bound the error of the projection (error_estimate.reduction_errors).

    sparse: the undamped modes by shift-invert Lanczos and the solves and products on sparse
    matrices, member by member (solve/sparse.py); None (default): where the rotor's coordinates
    are many (`sparse_matrix.wants_sparse`).  Both give the same basis's span, so the same modes.
    """

    def __init__(
        self,
        system: SystemMatrices,
        cutoff_hz="ceiling",
        margin: float = 2.0,
        min_modes: int = 4,
        enrich: bool = True,
        members: tuple[bool, ...] | None = None,
        sparse: bool | None = None,
    ):
        B, n, dev = len(system.batch), system.layout.n, system.device
        self._system = system
        counted = torch.ones(B, dtype=torch.bool) if members is None else torch.tensor(members, dtype=torch.bool)
        self.sparse = [MemberMatrices(system, b) for b in range(B)] if wants_sparse(system, sparse) else None
        if self.sparse is None:
            M, Kr = system.mass, system.stiffness.real
            Kr = 0.5 * (Kr + Kr.transpose(-1, -2))
            hz, all_shapes = generalized_eigh(Kr, M)
        else:
            hz, all_shapes, lowest_w2 = self._lowest_modes(system, cutoff_hz, margin, min_modes)
        cutoff = self._cutoffs(system, cutoff_hz, hz, counted)
        counts = (
            (hz.cpu() < margin * cutoff[:, None])
            .sum(-1)
            .clamp_min(min_modes)
            .clamp_max(n)
            .where(counted, torch.tensor(min(min_modes, n)))
        )
        # K_r + s^2 M, s the cutoff: factorised once for the enrichment and the error bound
        s2 = hz_to_rad_s(cutoff.to(dev)) ** 2
        self.shifted: SPDSolver | ShiftedFactors
        if self.sparse is None:
            self.shifted = SPDSolver(Kr + s2[:, None, None] * M)
        else:
            self.shifted = ShiftedFactors(self.sparse, s2, lowest_w2)
        static = self._static_shapes(system, self.shifted) if enrich else None
        per_member = []
        for b in range(B):
            m = int(counts[b])
            shapes, f = all_shapes[b][:, :m], hz[b, :m]
            if enrich and bool(counted[b]) and m < n:
                low = shapes[:, : max(1, int((f < cutoff[b]).sum()))]  # the modes to be trusted
                assert static is not None  # enrich: the static shapes were made
                extra = torch.cat([static[b], self._krylov(low, b)], dim=-1)
                if m + extra.shape[-1] >= n:
                    shapes, f = all_shapes[b], hz[b]  # the enriched basis would span everything
                else:
                    Q = enriched(
                        shapes,
                        extra,
                        lambda X: self._times(b, "mass", X),
                        lambda X: self._times(b, "stiffness_real", X) + s2[b] * self._times(b, "mass", X),
                    )
                    Kq = Q.transpose(-1, -2) @ self._times(b, "stiffness_real", Q)
                    f, V = generalized_eigh(Kq[None], (Q.transpose(-1, -2) @ self._times(b, "mass", Q))[None])
                    shapes, f = Q @ V[0], f[0]
            per_member.append((shapes, f))
        sizes = torch.tensor([s.shape[-1] for s, _ in per_member])
        self.groups = []
        for r in sorted(set(sizes.tolist())):
            idx = torch.nonzero(sizes == r).flatten()
            self.groups.append(
                (
                    idx.to(dev),
                    torch.stack([per_member[i][0] for i in idx.tolist()]),
                    torch.stack([per_member[i][1] for i in idx.tolist()]),
                )
            )
        # the modes every counted member has: the batch's result keeps that many per member
        self.n_modes = int(sizes[counted].min()) if bool(counted.any()) else int(sizes.min())
        self.sizes = sizes
        self.cutoff_hz, self.margin, self.enrich = cutoff_hz, margin, enrich
        self.shift_hz = cutoff
        full = sizes >= n
        left_out = hz.cpu().gather(1, counts.clamp_max(hz.shape[-1] - 1)[:, None])[:, 0]
        self.excluded_hz = torch.where(full, torch.full_like(left_out, float("inf")), left_out)
        with one_thread():
            self.projected = self._projected(system)
        self.projection = self._projection()

    @staticmethod
    def _cutoffs(system: SystemMatrices, cutoff_hz, hz: torch.Tensor, counted: torch.Tensor) -> torch.Tensor:
        """(B,) cutoff frequencies in Hz (cutoff_hz checked by SolveOptions.checked)."""
        if isinstance(cutoff_hz, str):  # "ceiling"
            cutoff = ceiling_from_frequencies(system.batch.basis, hz.cpu())
            return torch.where(counted & (cutoff > 0), cutoff, torch.ones_like(cutoff))
        return torch.as_tensor(cutoff_hz, dtype=torch.float64).cpu().expand(hz.shape[0]).clone()

    @staticmethod
    def _static_shapes(system: SystemMatrices, shifted: SPDSolver | ShiftedFactors) -> torch.Tensor:
        """(B, N, e): the (shifted) static deflections under unit bearing forces (on the shaft
        and its pedestal, a_b), unit pedestal forces and unit disk moments.  Bearing damping acts at
        points and needs the local flexibility there; the disks' gyroscopic moments act on the
        shaft slope there."""
        L, B, dev = system.layout, len(system.batch), system.device
        n = L.n
        loads = []
        if system.batch.n_bearings:
            a = system.bearings.connections  # (B, S, n_bearings) on the support coordinates
            full = a.new_zeros(a.shape[0], n, a.shape[-1])
            full[:, L.supports.to(a.device)] = a
            loads.append(full)
        if L.n_pedestals:
            eye = torch.eye(n, dtype=torch.float64, device=dev)[:, L.pedestals]
            loads.append(eye.expand(B, -1, -1))
        if system.batch.n_disks:
            slope = system.shaft_basis.bending(system.batch.disk_position, 1)
            loads.append(torch.nn.functional.pad(slope, (0, 0, 0, n - system.layout.n_bending)))
        if not loads:
            return torch.zeros(B, n, 0, dtype=torch.float64, device=dev)
        return shifted(torch.cat(loads, dim=-1))

    def _krylov(self, shapes: torch.Tensor, b: int) -> torch.Tensor:
        """(N, 2m): the first-order change of each mode below the cutoff with speed, K_s^-1 X psi
        for the gyroscopic and Coriolis matrix (Im C1) and the spin-stiffening one (K2): without
        them a truncated basis misses O(Omega^2) of every frequency (3e-4 at 3600 rpm on the
        paper rotor at 2 x its ceiling, against 1e-6 with them, docs/local-basis.md)."""
        moved = [self._times(b, "gyroscopic.imag", shapes), self._times(b, "stiffness_2.real", shapes)]
        return self.shifted(torch.cat(moved, dim=-1), b)

    def _times(self, b: int, matrix: str, X: torch.Tensor) -> torch.Tensor:
        """A X for member b's matrix A named `matrix` ("mass", "stiffness_real": the symmetrised
        Re K0, or a speed-split field with ".real"/".imag"), on dense or sparse matrices."""
        if self.sparse is not None:
            member = self.sparse[b]
            if matrix == "mass":
                return member.times(member.mass, X)
            if matrix == "stiffness_real":
                return member.times(member.stiffness_real, X)
            field, part = matrix.split(".")
            return member.times(member.matrix(field, part), X)
        if matrix == "mass":
            return self._system.mass[b] @ X
        if matrix == "stiffness_real":
            Kr = self._system.stiffness[b].real
            return 0.5 * (Kr + Kr.T) @ X
        field, part = matrix.split(".")
        return getattr(getattr(self._system, field)[b], part) @ X

    def _lowest_modes(self, system: SystemMatrices, cutoff_hz, margin: float, min_modes: int):
        """The sparse path's undamped modes: every member's lowest ones up to past margin x its
        cutoff (and past min_modes), by shift-invert Lanczos (sparse.lowest_modes): frequencies
        (B, k) padded with inf, shapes per member (N, k_b), and each member's lowest w^2 (B,)."""
        basis = system.batch.basis
        index = max(0, math.ceil(basis.modes / 2) - 1)

        given = None if isinstance(cutoff_hz, str) else torch.as_tensor(cutoff_hz, dtype=torch.float64).flatten()

        def enough(b: int, hz: np.ndarray) -> bool:  # the cutoff known and a mode found past margin x it
            if len(hz) <= max(min_modes, index):
                return False
            if given is None:  # "ceiling"
                ceiling = float(ceiling_from_frequencies(basis, torch.as_tensor(hz)[None])[0])
                cutoff = ceiling if ceiling > 0 else 1.0
            else:
                cutoff = float(given[b if given.numel() > 1 else 0])
            return bool(hz[-1] >= margin * cutoff)

        assert self.sparse is not None
        start = 2 * max(min_modes, index) + 2
        found = [lowest_modes(member, functools.partial(enough, b), start) for b, member in enumerate(self.sparse)]
        k = max(w2.shape[0] for w2, _ in found)
        hz = torch.full((len(found), k), float("inf"), dtype=torch.float64)
        for b, (w2, _) in enumerate(found):
            hz[b, : w2.shape[0]] = rad_s_to_hz(w2.clamp_min(0).sqrt())
        lowest = torch.stack([w2[0] for w2, _ in found])
        return hz.to(system.device), [psi.to(system.device) for _, psi in found], lowest

    def _projected(self, system: SystemMatrices) -> list[StateSpace]:
        """Each group's projected eq. (17), P^T (.) P (speed-independent: made once)."""
        out = []
        tables = system.bearing_tables
        for idx, P, _ in self.groups:
            if self.sparse is None:
                mats = [real_congruence(P, getattr(system, f)[idx]) for f in MATRIX_FIELDS[1:]]
            else:  # member by member, sparse times dense
                mats = [
                    torch.stack([self.sparse[b].congruence(f, P[i]) for i, b in enumerate(idx.tolist())])
                    for f in MATRIX_FIELDS[1:]
                ]
            projected = None
            if tables is not None:  # P^T U_b P of each bearing, for this group's members
                members = tuple(idx.tolist())
                projected = tables.transformed(lambda U: real_congruence(P[:, None], U[idx]), members)
            C0, C1, K0, K1, K2 = mats
            out.append(StateSpace(None, C0, C1, K0, K1, K2, tables=projected))  # P^T M P = I
        return out

    def _projection(self) -> torch.Tensor:
        """(B, N, r_max): every member's M-orthonormal basis P, zero columns past its own size."""
        (_, first, _), B = self.groups[0], int(sum(len(idx) for idx, _, _ in self.groups))
        P = first.new_zeros(B, first.shape[1], int(self.sizes.max()))
        for idx, shapes, _ in self.groups:
            P[idx, :, : shapes.shape[-1]] = shapes
        return P

    def solve(self, omega: torch.Tensor, reasons: list, vectors: bool = True):
        """Eigenvalues (B, S, 2 n_modes) and reduced coordinates q (B, S, r_max, 2 n_modes) on
        `projection` (Z = P q) of the projected problems at speeds omega (B, S): each group in
        one call, each member's modes kept by |shaft-view frequency| up to the common count.
        vectors=False: q is None (the eigenvalues alone)."""
        k = 2 * self.n_modes
        B, S, r = omega.shape[0], omega.shape[1], int(self.sizes.max())
        lam = torch.full((B, S, k), complex("nan+nanj"), dtype=torch.complex128, device=omega.device)
        q = torch.zeros((B, S, r, k), dtype=torch.complex128, device=omega.device) if vectors else None
        reasons = list(reasons)
        for (idx, P, _), state in zip(self.groups, self.projected):
            # the speeds in chunks: each one's state matrices, eig workspace and vectors within
            # EIG_CHUNK_BYTES (a long rotor's critical speeds re-solve 142 speeds at once)
            per_speed = 8 * len(idx) * (2 * P.shape[-1]) ** 2 * 16
            chunk = max(1, EIG_CHUNK_BYTES // per_speed)
            for start in range(0, S, chunk):
                at = slice(start, min(S, start + chunk))
                sub = [reasons[i] for i in idx.tolist()]
                lg, qg, sub = solve_members(state, omega[idx, at], sub, vectors)
                for i, why in zip(idx.tolist(), sub):
                    reasons[i] = why
                keep = min(k, lg.shape[-1])
                order = sort_order(lg, omega[idx, at])[..., :keep]
                lam[idx, at, :keep] = torch.gather(lg, -1, order)
                if q is None or qg is None:
                    continue
                q[idx, at, : qg.shape[-2], :keep] = torch.gather(
                    qg, -1, order[..., None, :].expand(-1, -1, qg.shape[-2], -1)
                )
        return lam, q, reasons


def undamped_frequencies_hz(system: SystemMatrices, count: int | None = None) -> torch.Tensor:
    """Natural frequencies (B, N) in Hz, ascending, of the undamped rotor at rest with the
    direct bearing stiffness (the real part of K0): the reference problem of the reduction.
    count: the lowest `count` alone (B, count), by shift-invert Lanczos where the coordinates
    are many (solve/sparse.py)."""
    screened, reasons = screen_matrices(system)  # a failing member gets M = I, K = 0: NaN here
    if count is not None and wants_sparse(screened):
        found = [
            lowest_modes(MemberMatrices(screened, b), lambda hz: len(hz) >= count, count)[0]
            for b in range(len(reasons))
        ]
        hz = rad_s_to_hz(torch.stack([w2[:count] for w2 in found]).clamp_min(0).sqrt()).to(system.device)
    else:
        Kr = screened.stiffness.real
        with one_thread():
            hz = generalized_eigh(0.5 * (Kr + Kr.transpose(-1, -2)), screened.mass)[0]
        hz = hz if count is None else hz[:, :count]
    bad = torch.tensor([r is not None for r in reasons], device=hz.device)
    return torch.where(bad[:, None], torch.full_like(hz, float("nan")), hz)
