"""The stationary real form reduced like the complex one (issue 28; docs/theory.md, section 5).

Each member's basis P is the complex form's modal reduction (reduction.py): the undamped modes of
the isotropic part of the rotor at rest below margin x cutoff, enriched with the static shapes
under every bearing's and pedestal's unit forces (where the anisotropic and tabulated
differences act) and with the modes' first-order change with speed, M-orthonormal.  The same P
serves x and y:

    q = [x; y] = P2 y,   P2 = [[P, 0], [0, P]],   P2^T M2 P2 = I,

and because P is real, P2^T [[Xr, -Xi], [Xi, Xr]] P2 is the same blocks of P^T X P (and likewise
for the conjugate blocks): the reduced form is solve/stationary.py's, built from r x r
projections made once per geometry: P^T C(Omega) P and P^T K(Omega) P from the complex
reduction's projected state space (tabulated bearings included), P^T U_b P of each bearing and
P^T of the pedestals' anisotropic parts.  Its state is 4r real against 4N.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from ..assembly import SystemMatrices, at_speeds
from ..modes.error_estimate import SAFETY
from ..substructures.bearing import pedestal_anisotropy
from ..units import hz_to_rad_s
from .reduction import ModalReduction
from .state_space import StateSpace, companion
from .stationary import conjugate_blocks, real_blocks, stationary_real_form
from .threads import eig, solve_each

#: the left vectors' inverse iteration's shift from the eigenvalue, relative
SHIFT = 1e-12


@dataclass(frozen=True)
class ReducedGroup:
    """The members of one basis size and their speed-independent projections."""

    idx: torch.Tensor  #: (g,) the members
    P: torch.Tensor  #: (g, N, r) their M-orthonormal bases
    state: StateSpace  #: P^T (eq. 17's speed-split matrices) P, tables included
    units: torch.Tensor  #: (g, n_bearings, r, r) P^T U_b P
    pedestal_k: torch.Tensor  #: (g, r, r) P^T of the pedestals' anisotropic stiffness P
    pedestal_c: torch.Tensor  #: (g, r, r) and damping


def _units(Pa: torch.Tensor) -> torch.Tensor:
    """(g, n_bearings, r, r) P^T U_b P = (P^T a_b)(P^T a_b)^T from Pa = P^T a (g, r, n_bearings):
    never the bearings' N x N unit matrices."""
    return torch.einsum("grk,gsk->gkrs", Pa, Pa)


class StationaryReduction:
    """The stationary real form of `system` on each member's basis of `reduction` (module docstring)."""

    def __init__(self, system: SystemMatrices, reduction: ModalReduction):
        self.system, self.reduction = system, reduction
        L, batch = system.layout, system.batch
        supports = L.supports.to(system.device)
        pk, pc = pedestal_anisotropy(batch, L.n_shaft)  # (B, S, S) on the support coordinates
        a = system.bearings.connections.to(torch.float64)  # (B, S, n_bearings): U_b = a_b a_b^T
        self.groups: list[ReducedGroup] = []
        for (idx, P, _), state in zip(reduction.groups, reduction.projected):
            Ps = P[:, supports]  # (g, S, r): the basis on the support coordinates
            Pt = Ps.transpose(-1, -2)
            self.groups.append(
                ReducedGroup(
                    idx,
                    P,
                    state,
                    _units(Pt @ a[idx]).to(torch.complex128),
                    (Pt @ pk[idx] @ Ps).to(torch.complex128),
                    (Pt @ pc[idx] @ Ps).to(torch.complex128),
                )
            )

    @property
    def sizes(self) -> torch.Tensor:
        """(B,) each member's number of basis functions (the modal reduction's; per direction)."""
        return self.reduction.sizes

    def _parts(self, group: ReducedGroup, omega: torch.Tensor):
        """(Cs, Ks, Bc, Bk) (g, S, r, r) complex at omega (g, S) rad/s: the stationary frame's
        damping and stiffness on U = x + j y, and the anisotropic parts acting on conj(U)."""
        batch, idx, state = self.system.batch, group.idx, group.state
        C, K = at_speeds(state.C0, state.C1, state.K0, state.K1, state.K2, omega, state.tables)
        o = omega.to(torch.complex128)[..., None, None]
        eye = torch.eye(C.shape[-1], dtype=C.dtype, device=C.device)
        Cs = C - 2j * o * eye
        Ks = K - 1j * o * C - o**2 * eye
        d = batch.bearing_anisotropy[idx][:, None]  # (g, 1, nb, 4): dk, dk_x, dc, dc_x...
        if batch.speed_dependent_bearings:  # ...changed with speed by a table
            d = d + batch.bearing_anisotropy_changes(omega, idx.tolist())
        d = d.to(torch.complex128)
        Bk = torch.einsum("gsk,gkij->gsij", d[..., 0] + 1j * d[..., 1], group.units) + group.pedestal_k[:, None]
        Bc = torch.einsum("gsk,gkij->gsij", d[..., 2] + 1j * d[..., 3], group.units) + group.pedestal_c[:, None]
        return Cs, Ks, Bc.expand_as(Cs), Bk.expand_as(Ks)

    def matrices(self, group: ReducedGroup, omega: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(D2, K2) (g, S, 2r, 2r) real of the group's reduced stationary form at omega (g, S)
        rad/s (its M2 is the identity)."""
        Cs, Ks, Bc, Bk = self._parts(group, omega)
        return real_blocks(Cs) + conjugate_blocks(Bc), real_blocks(Ks) + conjugate_blocks(Bk)

    def _eig(self, group: ReducedGroup, omega: torch.Tensor, k: int, vectors: bool):
        """The k eigenvalues (g, S, k) of lowest frequency with Im >= 0 and their state vectors'
        upper halves (g, S, 2r, k) (None: vectors=False).  Where nothing acts on conj(U) (the
        supports isotropic at these speeds) the real form splits exactly into the complex one and
        its conjugate: y'' + Cs y' + Ks y = 0 has the eigenpairs (s, u), the real form (s, [u; -j u])
        and (conj s, [conj u; j conj u]) (real_blocks(X) [u; -j u] = [X u; -j X u]), so a 2r complex
        eig does the 4r real one's work (about half the time)."""
        Cs, Ks, Bc, Bk = self._parts(group, omega)
        if bool((Bc == 0).all()) and bool((Bk == 0).all()):
            ls, vs = eig(companion(Cs, Ks), vectors=vectors)
            up = ls.imag >= 0
            lg = torch.where(up, ls, ls.conj())
            order = torch.argsort(lg.imag, dim=-1)[..., :k]
            lam = torch.gather(lg, -1, order)
            if vs is None:
                return lam, None
            r = Cs.shape[-1]
            u = vs[..., :r, :]
            upper = torch.cat([u, -1j * u], dim=-2)  # [u; -j u] for s, its conjugate for conj(s)
            upper = torch.where(up[..., None, :], upper, upper.conj())
            return lam, torch.gather(upper, -1, order[..., None, :].expand(-1, -1, 2 * r, -1))
        D2, K2 = real_blocks(Cs) + conjugate_blocks(Bc), real_blocks(Ks) + conjugate_blocks(Bk)
        lg, vg = eig(companion(D2, K2), vectors=vectors)
        order = torch.argsort(lg.imag, dim=-1, descending=True)[..., : lg.shape[-1] // 2].flip(-1)[..., :k]
        lam = torch.gather(lg, -1, order)
        if vg is None:
            return lam, None
        r2 = D2.shape[-1]
        return lam, torch.gather(vg[..., :r2, :], -1, order[..., None, :].expand(-1, -1, r2, -1))

    def solve(self, omega: torch.Tensor, vectors: bool = True):
        """Eigenvalues (B, S, k) with Im >= 0 (one of each conjugate pair), the k = 2 n_modes of
        lowest frequency, and their full coordinates q (B, S, 2N, k) (None: vectors=False) and
        reduced ones y (B, S, 2 r_max, k) on P2, at speeds omega (B, S) rad/s."""
        k = 2 * self.reduction.n_modes
        B, S = omega.shape
        n, r_max = self.system.layout.n, int(self.reduction.sizes.max())
        lam = torch.full((B, S, k), complex("nan+nanj"), dtype=torch.complex128, device=omega.device)
        q = torch.zeros((B, S, 2 * n, k), dtype=torch.complex128, device=omega.device) if vectors else None
        y = torch.zeros((B, S, 2 * r_max, k), dtype=torch.complex128, device=omega.device) if vectors else None
        for group in self.groups:
            idx, P = group.idx, group.P
            r = P.shape[-1]
            lg, yg = self._eig(group, omega[idx], k, vectors)
            lam[idx, :, : lg.shape[-1]] = lg
            if q is None or y is None or yg is None:
                continue
            kk = yg.shape[-1]
            Pc = P.to(torch.complex128)[:, None]
            q[idx, :, :, :kk] = torch.cat([Pc @ yg[..., :r, :], Pc @ yg[..., r:, :]], dim=-2)
            y[idx, :, :r, :kk] = yg[..., :r, :]
            y[idx, :, r_max : r_max + r, :kk] = yg[..., r:, :]
        return lam, q, y

    def left_vectors(self, lam: torch.Tensor, omega: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        """(B, S, 2 r_max, m): each mode's left eigenvector w of the reduced form, T_r(lambda)^T w
        = 0 (laid out as `solve`'s y), by one step of inverse iteration from the right one's
        conjugate: T_r^T w = conj(y) at lambda (1 + SHIFT) (T_r(lambda) is singular to round-off;
        conj(y) is what the left null direction's inverse iteration starts from: conj of
        T_r^H u = y), an LU per mode where a singular value decomposition cost ten times more."""
        B, S, m = lam.shape
        r_max = int(self.reduction.sizes.max())
        out = torch.zeros((B, S, 2 * r_max, m), dtype=torch.complex128, device=lam.device)
        for group in self.groups:
            idx, r = group.idx, group.P.shape[-1]
            for s in range(S):
                D2, K2 = (X[:, 0] for X in self.matrices(group, omega[idx, s : s + 1]))
                lg = lam[idx, s].nan_to_num(0.0)[..., None, None]  # (g, m, 1, 1)
                eye = torch.eye(2 * r, dtype=torch.complex128, device=lam.device)
                lg = lg * (1 + SHIFT)
                T = lg**2 * eye + lg * D2[:, None].to(lg.dtype) + K2[:, None].to(lg.dtype)
                yg = y[idx, s]  # (g, 2 r_max, m) -> this group's (g, m, 2r)
                start = torch.cat([yg[:, :r], yg[:, r_max : r_max + r]], dim=1).transpose(-1, -2).conj()
                w = solve_each(T.transpose(-1, -2), start)
                w = w / torch.linalg.vector_norm(w, dim=-1, keepdim=True)
                out[idx, s, :r] = w[..., :r].transpose(-1, -2)
                out[idx, s, r_max : r_max + r] = w[..., r:].transpose(-1, -2)
        return out

    def errors(self, lam: torch.Tensor, y: torch.Tensor, omega: torch.Tensor) -> torch.Tensor:
        """Relative error (B, S, m) of modes (eigenvalues lam, reduced coordinates y from `solve`)
        against the full stationary form on the same basis (docs/theory.md, section 5): the
        residuals r = T(lambda) z and s = T(lambda)^T v of the right and left eigenvectors z =
        P2 y, v = P2 w lie on the undamped modes the basis left out, so to first order

            |delta| <= F sqrt(r^H Kt^-1 r) sqrt(s^H Kt^-1 s) / |v^T T'(lambda) z|,

        Kt = diag(K_r + s^2 M, K_r + s^2 M), F = (w_x^2 + s^2) / (w_x^2 - |lambda|^2) as the
        complex form's (modes/error_estimate.reduction_errors)."""
        system, red = self.system, self.reduction
        M = system.mass
        n, r_max = system.layout.n, int(red.sizes.max())
        s2 = hz_to_rad_s(red.shift_hz.to(M.device)) ** 2  # (B,)
        wx2 = (hz_to_rad_s(red.excluded_hz.to(M.device)) ** 2)[:, None]  # (B, 1)
        P = red.projection.to(torch.complex128)
        w = self.left_vectors(lam, omega, y)

        def full(v: torch.Tensor) -> torch.Tensor:  # P2 v: (B, 2 r_max, m) -> (B, 2N, m)
            return torch.cat([P @ v[:, :r_max], P @ v[:, r_max:]], dim=-2)

        def shifted(v: torch.Tensor) -> torch.Tensor:  # Kt^-1 v, x and y halves alike
            halves = [torch.complex(red.shifted(h.real), red.shifted(h.imag)) for h in (v[:, :n], v[:, n:])]
            return torch.cat(halves, dim=-2)

        B, S, m = lam.shape
        out = torch.empty(B, S, m, dtype=torch.float64, device=lam.device)
        for s in range(S):
            M2, D2, K2 = (X[:, 0].to(torch.complex128) for X in stationary_real_form(system, omega[:, s : s + 1]))
            ls = lam[:, s, None, :]  # (B, 1, m)
            z, v = full(y[:, s]), full(w[:, s])
            r = ls**2 * (M2 @ z) + ls * (D2 @ z) + K2 @ z
            t = M2.transpose(-1, -2)
            left = ls**2 * (t @ v) + ls * (D2.transpose(-1, -2) @ v) + K2.transpose(-1, -2) @ v
            er = (r.conj() * shifted(r)).sum(-2).real.clamp_min(0.0)
            es = (left.conj() * shifted(left)).sum(-2).real.clamp_min(0.0)
            slope = (v * (2 * ls * (M2 @ z) + D2 @ z)).sum(-2).abs()
            lam2 = lam[:, s].abs() ** 2
            factor = torch.where(
                lam2 < wx2, (wx2 + s2[:, None]) / (wx2 - lam2).clamp_min(1e-300), torch.full_like(lam2, float("inf"))
            )
            factor = torch.where(torch.isinf(wx2), torch.ones_like(factor), factor)  # nothing left out
            size = lam[:, s].abs()
            rel = SAFETY * factor * (er * es).sqrt() / slope.clamp_min(1e-300) / size.clamp_min(1e-300)
            rigid = size <= 1e-7 * size.nan_to_num(0.0).amax(-1, keepdim=True)
            out[:, s] = torch.where(rigid, torch.zeros_like(rel), rel)
        bad = red.shifted.not_positive_definite
        if bool(bad.any()):  # no positive definite shifted stiffness: no bound
            out[bad] = float("inf")
        return out
