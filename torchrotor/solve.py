"""One solve: eq. (17) as a first-order problem, eigenvalues by torch.linalg.eig.

Full solve.  With M = L L^T (Cholesky) and Z = L^{-T} y the system becomes
y'' + C~ y' + K~ y = 0, and d/dt [y; y'] = [[0, I], [-K~, -C~]] [y; y'], whose eigenvalues
are those of eq. (17) (rotating frame) and whose eigenvectors' upper halves give Z.

Reduced solve (`cutoff_hz=`, by default for the local basis).  Project eq. (17) onto the
lowest m modes Psi of the undamped, non-rotating system (K_r Psi = M Psi diag(w^2), real
symmetric: batched eigh), m = every mode below `margin * cutoff_hz`, enriched with static
shapes under bearing forces and disk moments and with each mode's first-order change with
speed (Krylov vectors of the gyroscopic and spin-stiffening matrices), re-diagonalised.
Psi^T M Psi = I, and the small complex problem with Psi^T C(Omega) Psi and Psi^T K(Omega) Psi
is solved at every speed with the same Psi (it does not depend on speed).  Each rotor of a
batch gets its own Psi (its own m), so its result does not depend on the other rotors.
`Modes.error_estimate()` bounds the projection's error with the discretisation's, and
`Modes.residual()` says how well each mode solves the full problem.

Either way the matrices that do not depend on speed are transformed once per geometry.
"""

from __future__ import annotations

import os
import threading
import warnings
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor

import threadpoolctl
import torch

from .assembly import SystemMatrices, _speeds, assemble
from .batch import RotorBatch
from .model import Rotor
from .modes import Modes
from .plausibility import BURST_STRAIN, SpinStrainWarning

RPM = 2 * torch.pi / 60.0


class StateSpace:
    """Speed-independent pieces of the state matrix of M Z'' + C(Omega) Z' + K(Omega) Z = 0."""

    def __init__(self, mass, damping, gyroscopic, stiffness, stiffness_1, stiffness_2):
        """mass None: M = I (a reduction's M-orthonormal coordinates), so the congruence and
        Z = L^-T y are identities."""
        self.chol = None if mass is None else torch.linalg.cholesky(mass).to(torch.complex128)
        t = (lambda X: X.to(torch.complex128)) if mass is None else self._congruence
        self.C0, self.C1 = t(damping), t(gyroscopic)
        self.K0, self.K1, self.K2 = t(stiffness), t(stiffness_1), t(stiffness_2)

    @property
    def n(self) -> int:
        """Coordinates N (the state has 2N)."""
        return self.C0.shape[-1]

    @classmethod
    def of(cls, system: SystemMatrices) -> StateSpace:
        """The state space of an assembled eq. (17)."""
        return cls(
            system.mass, system.damping, system.gyroscopic, system.stiffness, system.stiffness_1, system.stiffness_2
        )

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

    def member(self, b: int) -> StateSpace:
        """The same state space for batch member b alone (a batch of one)."""
        one = StateSpace.__new__(StateSpace)
        for name in ("chol", "C0", "C1", "K0", "K1", "K2"):
            value = getattr(self, name)
            setattr(one, name, None if value is None else value[b : b + 1])
        return one

    def coordinates(self, y: torch.Tensor) -> torch.Tensor:
        """Z = L^{-T} y for the upper half y (B, S, N, m)."""
        if self.chol is None:
            return y
        L = self.chol[:, None].expand(y.shape[0], y.shape[1], -1, -1)
        return torch.linalg.solve_triangular(L.transpose(-1, -2), y, upper=True)

    def solve(self, omega: torch.Tensor):
        """Eigenvalues (B, S, 2N) and coordinates Z (B, S, N, 2N) at speeds omega (B, S), rad/s."""
        lam, vec = eig(self.matrix(omega))
        return lam, self.coordinates(vec[..., : self.n, :])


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
    """

    def __init__(
        self,
        system: SystemMatrices,
        cutoff_hz="ceiling",
        margin: float = 2.0,
        min_modes: int = 4,
        enrich: bool = True,
        members: torch.Tensor | None = None,
    ):
        M = system.mass
        Kr = system.stiffness.real
        Kr = 0.5 * (Kr + Kr.transpose(-1, -2))
        hz, all_shapes = _generalized_eigh(Kr, M)
        B, n = M.shape[0], M.shape[-1]
        counted = torch.ones(B, dtype=torch.bool) if members is None else members.cpu()
        cutoff = self._cutoffs(system, cutoff_hz, hz, counted)
        counts = (
            (hz.cpu() < margin * cutoff[:, None])
            .sum(-1)
            .clamp_min(min_modes)
            .clamp_max(n)
            .where(counted, torch.tensor(min(min_modes, n)))
        )
        # K_r + s^2 M, s the cutoff: factorised once for the enrichment and the error bound
        self.shifted = _SPDSolver(Kr + ((2 * torch.pi * cutoff.to(M.device)) ** 2)[:, None, None] * M)
        static = self._static_shapes(system, self.shifted) if enrich else None
        per_member = []
        for b in range(B):
            m = int(counts[b])
            shapes, f = all_shapes[b, :, :m], hz[b, :m]
            if enrich and bool(counted[b]) and m < n:
                low = shapes[:, : max(1, int((f < cutoff[b]).sum()))]  # the modes to be trusted
                extra = torch.cat([static[b], self._krylov(system, low, self.shifted, b)], dim=-1)
                if m + extra.shape[-1] >= n:
                    shapes, f = all_shapes[b], hz[b]  # the enriched basis would span everything
                else:
                    Q = _m_orthonormal(torch.cat([shapes, extra], dim=-1)[None], M[b : b + 1])
                    f, V = _generalized_eigh(Q.transpose(-1, -2) @ Kr[b] @ Q, Q.transpose(-1, -2) @ M[b] @ Q)
                    shapes, f = (Q @ V)[0], f[0]
            per_member.append((shapes, f))
        sizes = torch.tensor([s.shape[-1] for s, _ in per_member])
        self.groups = []
        for r in sorted(set(sizes.tolist())):
            idx = torch.nonzero(sizes == r).flatten()
            self.groups.append(
                (
                    idx.to(M.device),
                    torch.stack([per_member[i][0] for i in idx.tolist()]),
                    torch.stack([per_member[i][1] for i in idx.tolist()]),
                )
            )
        # the modes every counted member has: the batch's result keeps that many per member
        self.n_modes = int(sizes[counted].min()) if bool(counted.any()) else int(sizes.min())
        self.sizes = sizes
        self.cutoff_hz, self.margin = cutoff_hz, margin
        self.shift_hz = cutoff
        full = sizes >= n
        left_out = hz.cpu().gather(1, counts.clamp_max(n - 1)[:, None])[:, 0]
        self.excluded_hz = torch.where(full, torch.full_like(left_out, float("inf")), left_out)

    @staticmethod
    def _cutoffs(system: SystemMatrices, cutoff_hz, hz: torch.Tensor, counted: torch.Tensor) -> torch.Tensor:
        """(B,) cutoff frequencies in Hz, checked."""
        if isinstance(cutoff_hz, str):
            if cutoff_hz != "ceiling":
                raise ValueError(f"cutoff_hz = {cutoff_hz!r}: must be a positive frequency or 'ceiling'")
            from .basis.refine import ceiling_from_frequencies

            cutoff = ceiling_from_frequencies(system.batch.basis, hz.cpu())
            return torch.where(counted & (cutoff > 0), cutoff, torch.ones_like(cutoff))
        cutoff = torch.as_tensor(cutoff_hz, dtype=torch.float64).cpu().expand(hz.shape[0]).clone()
        if not bool((cutoff > 0).all()):
            raise ValueError(f"cutoff_hz = {cutoff_hz}: must be a positive frequency")
        return cutoff

    @staticmethod
    def _static_shapes(system: SystemMatrices, shifted: _SPDSolver) -> torch.Tensor:
        """(B, N, e): the (shifted) static deflections under unit bearing forces and unit disk
        moments.  Bearing damping acts at points and needs the local flexibility there; the
        disks' gyroscopic moments act on the shaft slope there."""
        M = system.mass
        n, ns = M.shape[-1], system.layout.n_shaft
        loads = []
        if system.batch.n_bearings:
            x_b = system.batch.bearing_position
            phi_b = torch.cat([system.basis.bending(x_b), system.basis.shear(x_b)], dim=1)
            loads.append(torch.nn.functional.pad(phi_b, (0, 0, 0, n - ns)))
        if system.batch.n_disks:
            slope = system.basis.bending(system.batch.disk_position, 1)
            loads.append(torch.nn.functional.pad(slope, (0, 0, 0, n - system.layout.n_bending)))
        if not loads:
            return M.new_zeros(M.shape[0], n, 0)
        return shifted(torch.cat(loads, dim=-1))

    @staticmethod
    def _krylov(system: SystemMatrices, shapes: torch.Tensor, shifted: _SPDSolver, b: int) -> torch.Tensor:
        """(N, 2m): the first-order change of each mode below the cutoff with speed, K_s^-1 X psi
        for the gyroscopic and Coriolis matrix (Im C1) and the spin-stiffening one (K2): without
        them a truncated basis misses O(Omega^2) of every frequency (3e-4 at 3600 rpm on the
        paper rotor at 2 x its ceiling, against 1e-6 with them, docs/local-basis.md)."""
        G = system.gyroscopic[b].imag
        K2 = system.stiffness_2[b].real
        return shifted(torch.cat([G @ shapes, K2 @ shapes], dim=-1), b)

    def projected(self, system: SystemMatrices) -> list[StateSpace]:
        """Each group's projected eq. (17), P^T (.) P (speed-independent: made once)."""
        if getattr(self, "_projected", None) is None:
            self._projected = []
            for idx, P, _ in self.groups:
                mats = [_real_congruence(P, getattr(system, f)[idx]) for f in _MATRIX_FIELDS[1:]]
                self._projected.append(StateSpace(None, *mats))  # P^T M P = I
        return self._projected

    @property
    def basis(self) -> torch.Tensor:
        """(B, N, r_max): every member's M-orthonormal basis, zero columns past its own size."""
        if getattr(self, "_basis", None) is None:
            (_, first, _), B = self.groups[0], int(sum(len(idx) for idx, _, _ in self.groups))
            r = int(self.sizes.max())
            self._basis = first.new_zeros(B, first.shape[1], r)
            for idx, shapes, _ in self.groups:
                self._basis[idx, :, : shapes.shape[-1]] = shapes
        return self._basis

    def solve(self, system: SystemMatrices, omega: torch.Tensor, reasons: list):
        """Eigenvalues (B, S, 2 n_modes) and reduced coordinates q (B, S, r_max, 2 n_modes) on
        `basis` (Z = basis q) of the projected problems at speeds omega (B, S): each group in
        one call, each member's modes kept by |shaft-view frequency| up to the common count."""
        from .modes import sort_order

        k = 2 * self.n_modes
        B, S, r = omega.shape[0], omega.shape[1], int(self.sizes.max())
        lam = torch.full((B, S, k), complex("nan+nanj"), dtype=torch.complex128, device=omega.device)
        q = torch.zeros((B, S, r, k), dtype=torch.complex128, device=omega.device)
        reasons = list(reasons)
        with one_thread():
            projected = self.projected(system)
        for (idx, _, _), state in zip(self.groups, projected):
            sub = [reasons[i] for i in idx.tolist()]
            lg, qg, sub = _solve_members(state, omega[idx], sub)
            for i, why in zip(idx.tolist(), sub):
                reasons[i] = why
            keep = min(k, lg.shape[-1])
            order = sort_order(lg, omega[idx])[..., :keep]
            lam[idx, :, :keep] = torch.gather(lg, -1, order)
            q[idx, :, : qg.shape[-2], :keep] = torch.gather(
                qg, -1, order[..., None, :].expand(-1, -1, qg.shape[-2], -1)
            )
        return lam, q, reasons


def _real_congruence(P: torch.Tensor, X: torch.Tensor) -> torch.Tensor:
    """P^T X P (complex) for a real P: two real products for a complex X."""
    part = lambda A: P.transpose(-1, -2) @ A @ P  # noqa: E731
    return torch.complex(part(X.real), part(X.imag)) if X.is_complex() else part(X).to(torch.complex128)


class _SPDSolver:
    """X -> A^{-1} X for a batch of symmetric positive definite A (X (B, N, k)), or for member b
    alone (X (N, k)), by one Cholesky factorisation.  (Not a batched LU, torch.linalg.solve: on
    the CPU it can hang once torch.set_num_threads has been called, pytorch/pytorch#141358.)  A
    member that is not positive definite (`not_positive_definite`, (B,) bool) is solved on its own."""

    def __init__(self, A: torch.Tensor):
        self.A = A
        self.L, info = torch.linalg.cholesky_ex(A)
        self.not_positive_definite = info != 0
        self._bad = torch.nonzero(self.not_positive_definite).flatten().tolist()

    def __call__(self, X: torch.Tensor, b: int | None = None) -> torch.Tensor:
        if b is not None:
            return torch.linalg.solve(self.A[b], X) if b in self._bad else torch.cholesky_solve(X, self.L[b])
        out = torch.cholesky_solve(X, self.L)
        for i in self._bad:
            out[i] = torch.linalg.solve(self.A[i], X[i])  # one matrix: no batched LU
        return out


def _generalized_eigh(K: torch.Tensor, M: torch.Tensor):
    """K psi = M psi w^2 for symmetric K and SPD M (batched): frequencies (Hz) and M-orthonormal psi."""
    L = torch.linalg.cholesky(M)
    Y = torch.linalg.solve_triangular(L, K, upper=False)
    Kt = torch.linalg.solve_triangular(L, Y.transpose(-1, -2), upper=False).transpose(-1, -2)
    w2, vec = torch.linalg.eigh(0.5 * (Kt + Kt.transpose(-1, -2)))
    psi = torch.linalg.solve_triangular(L.transpose(-1, -2), vec, upper=True)
    return w2.clamp_min(0).sqrt() / (2 * torch.pi), psi


def undamped_frequencies_hz(system: SystemMatrices) -> torch.Tensor:
    """Natural frequencies (B, N) in Hz, ascending, of the undamped rotor at rest with the
    direct bearing stiffness (the real part of K0): the reference problem of the reduction."""
    (M, _, _, K0, _, _), reasons = _screen(system)  # a failing member gets M = I, K = 0: NaN here
    Kr = K0.real
    with one_thread():
        hz = _generalized_eigh(0.5 * (Kr + Kr.transpose(-1, -2)), M)[0]
    bad = torch.tensor([r is not None for r in reasons], device=hz.device)
    return torch.where(bad[:, None], torch.full_like(hz, float("nan")), hz)


def _m_orthonormal(Q: torch.Tensor, M: torch.Tensor) -> torch.Tensor:
    """An M-orthonormal basis of span(Q) (B, n, k'), k' <= k: eigen-decomposition of the Gram
    matrix, dropping directions that are (numerically) dependent in any member, done twice."""
    for _ in range(2):
        # unit M-norm columns first, so that the threshold sees dependence, not scale
        Q = Q / torch.einsum("bnk,bnm,bmk->bk", Q, M, Q).sqrt()[:, None, :]
        G = Q.transpose(-1, -2) @ M @ Q
        w, V = torch.linalg.eigh(0.5 * (G + G.transpose(-1, -2)))
        keep = int((w > 1e-14 * w[..., -1:]).sum(-1).min())  # one count for the batch
        w, V = w[..., -keep:], V[..., -keep:]
        Q = Q @ (V / w.sqrt()[..., None, :])
    return Q


def one_thread():
    """A context with one OpenMP thread in this thread, for the small dense factorisations
    (eigh, Cholesky) of one or a few matrices: on a small or busy machine a multi-threaded
    LAPACK call there is many times slower than a one-thread one (issue 11: 23 ms against 7 ms
    for a 234 x 234 eigh beside one busy process; 0.17 s against 2 ms right after an eig sweep,
    whose spinning OpenMP threads it competes with)."""
    global _CONTROLLER
    if _CONTROLLER is None:  # finding the libraries reads /proc/self/maps: once
        _CONTROLLER = threadpoolctl.ThreadpoolController()
    return _CONTROLLER.limit(limits=1, user_api="openmp")


_CONTROLLER: threadpoolctl.ThreadpoolController | None = None
_POOL: ThreadPoolExecutor | None = None
_POOL_LOCK = threading.Lock()


def _workers() -> int:
    return max(1, min(os.cpu_count() or 1, torch.get_num_threads()))


def _one_openmp_thread() -> None:
    """Pool initializer: one OpenMP thread in this worker.  OpenMP's thread count is a
    per-thread setting, so LAPACK runs single-threaded here while the caller's threads keep
    theirs.  Not torch.set_num_threads: it also switches MKL's dynamic threading off for the
    whole process, after which a batched LU (torch.linalg.solve / inv on a batch of large
    matrices) can hang or fail (pytorch/pytorch#141358, #142815)."""
    threadpoolctl.threadpool_limits(1, user_api="openmp")


def eig(A: torch.Tensor, workers: int | None = None):
    """torch.linalg.eig over a batch (..., n, n), using every core on the CPU.

    LAPACK's geev is sequential per matrix and a batched call does not spread the batch over
    cores, so the batch is split into one chunk per core, each run by a worker thread with
    one OpenMP thread (about 2x on 2 cores, measured in benchmarks/).  On a GPU it is one call.
    """
    workers = workers or _workers()
    flat = A.reshape(-1, *A.shape[-2:])
    if A.device.type != "cpu":
        return torch.linalg.eig(A)
    if workers == 1 or flat.shape[0] < 2:
        with one_thread():  # geev is sequential: a thread team only spins
            return torch.linalg.eig(A)
    global _POOL
    with _POOL_LOCK:
        if _POOL is None or _POOL._max_workers < workers:
            _POOL = ThreadPoolExecutor(workers, thread_name_prefix="torchrotor-eig", initializer=_one_openmp_thread)
        parts = list(_POOL.map(torch.linalg.eig, flat.tensor_split(workers)))
    lam = torch.cat([p[0] for p in parts]).reshape(A.shape[:-1])
    vec = torch.cat([p[1] for p in parts]).reshape(A.shape)
    return lam, vec


def _as_batch(rotors, device) -> RotorBatch:
    if isinstance(rotors, RotorBatch):
        return rotors
    return RotorBatch.stack(rotors, device=device)


def speeds_rad_s(rpm=None, omega=None) -> torch.Tensor:
    """Spin speeds in rad/s from rpm= (rev/min) or omega= (rad/s), exactly one of them."""
    if (rpm is None) == (omega is None):
        raise ValueError("give exactly one of rpm= (rev/min) or omega= (rad/s)")
    if rpm is not None:
        return torch.as_tensor(rpm, dtype=torch.float64) * RPM
    return torch.as_tensor(omega, dtype=torch.float64)


def solve(
    rotors: Rotor | Sequence[Rotor] | RotorBatch | SystemMatrices,
    rpm=None,
    omega=None,
    cutoff_hz: float | str | None = "auto",
    margin: float = 2.0,
    device="cpu",
) -> Modes:
    """Natural modes of one rotor, a list of rotors of one layout, or a RotorBatch,
    at every speed given (rpm in rev/min, or omega in rad/s; shape (S,) or (B, S)).

    cutoff_hz: a frequency: the reduced problem on the undamped non-rotating modes below
    margin * cutoff_hz, enriched (ModalReduction), trusted below cutoff_hz; "ceiling": the
    same at each rotor's frequency ceiling (the frequency its basis converges to); None: the
    full problem; "auto" (default): "ceiling" for a local basis whose mesh is chosen for a
    tolerance (the default basis), None for a basis named explicitly.
    `Modes.error_estimate()` includes the reduction's error, `Modes.residual()` its backward error.
    """
    batch = rotors.batch if isinstance(rotors, SystemMatrices) else _as_batch(rotors, device)
    om = _speeds(speeds_rad_s(rpm, omega), len(batch), batch.device)  # checked before any work
    check_spin_strain(batch, om)
    if isinstance(cutoff_hz, str) and cutoff_hz == "auto":
        cutoff_hz = "ceiling" if batch.basis.chosen else None
    elif (
        isinstance(cutoff_hz, str)
        and cutoff_hz != "ceiling"
        or (not isinstance(cutoff_hz, str) and cutoff_hz is not None and not cutoff_hz > 0)
    ):
        raise ValueError(f"cutoff_hz = {cutoff_hz!r}: must be a positive frequency, 'auto', 'ceiling' or None")
    if not margin >= 1:
        raise ValueError(f"margin = {margin!r}: must be at least 1 (modes below margin x cutoff_hz)")
    system = rotors if isinstance(rotors, SystemMatrices) else assemble(batch)
    matrices, reasons = _screen(system)
    reduction = None
    if cutoff_hz is None:
        lam, Z, reasons = _solve_members(StateSpace(*matrices), om, reasons)
    else:
        work = system if not any(reasons) else _replace_matrices(system, matrices)
        reduction = _reduction(work, cutoff_hz, margin, reasons)
        lam, Z, reasons = reduction.solve(work, om, reasons)
    modes = Modes.from_eig(lam, Z, om, system, reduction)
    modes.failure_reasons = tuple(reasons)
    return modes


def _reduction(system: SystemMatrices, cutoff_hz, margin: float, reasons: list) -> ModalReduction:
    """The system's reduction, built once per (cutoff, margin, failing members): a sweep's
    chunks and a critical speed's re-solves reuse it."""
    ok = torch.tensor([r is None for r in reasons], device=system.mass.device)

    def build() -> ModalReduction:
        # one OpenMP thread: the same bits whatever the caller's thread count (a Dask worker
        # has one, this process two)
        with one_thread():
            return ModalReduction(system, cutoff_hz, margin, members=ok)

    if not isinstance(cutoff_hz, (str, int, float)):
        return build()
    cache = system.__dict__.setdefault("_reductions", {})
    key = (cutoff_hz, float(margin), tuple(ok.tolist()))
    if key not in cache:
        cache[key] = build()
    return cache[key]


MAX_SPIN_STRAIN = 1.0  # rho (Omega r)^2 / E at the largest radius: the small-strain model's hard limit


def check_spin_strain(batch: RotorBatch, om: torch.Tensor) -> None:
    """The model is linear elastic with small centrifugal strains, ~ rho (Omega r)^2 / E: refuse
    speeds at which the rim of a disk or of the shaft would strain by more than MAX_SPIN_STRAIN
    (at 1e30 rpm the solver returned 1e27 Hz with no complaint), and warn past BURST_STRAIN,
    where real rotors burst.  Both name the worst part."""
    w2 = om.abs().amax(-1) ** 2  # (B,)
    parts = [("sections", batch.section_density * batch.section_outer**2 / batch.section_youngs)]
    if batch.n_disks:
        parts.append(("disks", batch.disk_density * batch.disk_rim**2 / batch.disk_youngs))
    worst = max(
        (
            (float(s.max()), name, divmod(int(s.argmax()), s.shape[1]))
            for name, s in ((n, w2[:, None] * p) for n, p in parts)
        ),
        key=lambda t: t[0],
    )
    strain, name, (b, i) = worst
    if not strain > BURST_STRAIN:
        return
    rpm = float(om[b].abs().max()) / RPM
    where = f"speed {rpm:.6g} rpm: {name}[{i}]" + (f" of rotor {b}" if len(batch) > 1 else "")
    what = f"would strain by rho (Omega r)^2 / E = {strain:.3g} at its outer radius"
    if strain > MAX_SPIN_STRAIN:
        raise ValueError(
            f"{where} {what}, outside the small-strain model (at most {MAX_SPIN_STRAIN:g};"
            f" real rotors burst near {BURST_STRAIN:g})"
        )
    warnings.warn(
        f"{where} {what}: real rotors burst near {BURST_STRAIN:g} (the model allows up to {MAX_SPIN_STRAIN:g})",
        SpinStrainWarning,
        stacklevel=3,
    )


MAX_MASS_CONDITION = 1e13  # real rotors measured at 1e6..1e9

_MATRIX_FIELDS = ("mass", "damping", "gyroscopic", "stiffness", "stiffness_1", "stiffness_2")


def _screen(system: SystemMatrices):
    """Members whose matrices are not finite or whose mass matrix is not positive definite
    are reported (reason per member, None if fine) and replaced by a harmless placeholder
    (M = I, the rest 0), so that the rest of the batch still solves."""
    cached = system.__dict__.get("_screened")
    if cached is None:  # a sweep's chunks and a root search re-solve one system
        cached = system.__dict__["_screened"] = _screen_matrices(system)
    matrices, reasons = cached
    return matrices, list(reasons)  # the solve adds its own failures to its copy


def _screen_matrices(system: SystemMatrices):
    mats = [getattr(system, f) for f in _MATRIX_FIELDS]
    finite = torch.stack([torch.isfinite(m).flatten(1).all(1) for m in mats]).all(0)
    eye = torch.eye(system.mass.shape[-1], dtype=system.mass.dtype, device=system.mass.device)
    M = torch.where(finite[:, None, None], system.mass, eye)
    # Jacobi-scaled (units differ between shaft and disk coordinates; that scaling is
    # harmless), its condition number: past ~1e13 float64 keeps no digits of the eigenvalues
    s = M.diagonal(dim1=-2, dim2=-1).abs().clamp_min(1e-300).rsqrt()
    with one_thread():
        w = torch.linalg.eigvalsh(M * s[:, :, None] * s[:, None, :])
    info = (w[:, 0] <= 0).to(torch.int64)
    cond_bound = w[:, -1] / w[:, 0].clamp_min(1e-300)
    reasons = []
    for ok, i, c in zip(finite.tolist(), info.tolist(), cond_bound.tolist()):
        if not ok:
            reasons.append("non-finite system matrices")
        elif i != 0:
            reasons.append("mass matrix not positive definite")
        elif not c < MAX_MASS_CONDITION:
            reasons.append(f"mass matrix too ill-conditioned for float64 (condition number > {c:.1e})")
        else:
            reasons.append(None)
    if not any(reasons):
        return mats, reasons
    bad = torch.tensor([r is not None for r in reasons], device=system.mass.device)[:, None, None]
    clean = [
        torch.where(bad, eye.to(m.dtype) if f == "mass" else torch.zeros((), dtype=m.dtype, device=m.device), m)
        for f, m in zip(_MATRIX_FIELDS, mats)
    ]
    return clean, reasons


def _replace_matrices(system: SystemMatrices, matrices) -> SystemMatrices:
    from dataclasses import replace

    return replace(system, **dict(zip(_MATRIX_FIELDS, matrices)))


def _solve_members(state: StateSpace, om: torch.Tensor, reasons: list):
    """Solve all members; if LAPACK fails on the batch, solve one member at a time and report
    the failing ones.  Failed members get NaN eigenvalues and vectors."""
    try:
        lam, Z = state.solve(om)
    except (RuntimeError, torch.linalg.LinAlgError):
        lams, Zs = [], []
        for b in range(om.shape[0]):
            try:
                lb, zb = state.member(b).solve(om[b : b + 1])
            except (RuntimeError, torch.linalg.LinAlgError) as e:
                reasons[b] = reasons[b] or f"eigensolver failed: {e}"
                n = state.n
                lb = torch.full((1, om.shape[1], 2 * n), complex("nan+nanj"), dtype=torch.complex128, device=om.device)
                zb = torch.full(
                    (1, om.shape[1], n, 2 * n), complex("nan+nanj"), dtype=torch.complex128, device=om.device
                )
            lams.append(lb)
            Zs.append(zb)
        lam, Z = torch.cat(lams), torch.cat(Zs)
    bad = torch.tensor([r is not None for r in reasons], device=om.device)
    if bad.any():
        lam = torch.where(bad[:, None, None], torch.full_like(lam, complex("nan+nanj")), lam)
        Z = torch.where(bad[:, None, None, None], torch.full_like(Z, complex("nan+nanj")), Z)
    return lam, Z, reasons
