"""Modes: the solved natural modes of a batch of rotors at a list of speeds.

Every per-mode quantity has shape (B, S, n_modes): B rotors, S speeds.  Frequencies are the
DAMPED natural frequencies (imaginary parts of the eigenvalues), in Hz:

  rotating_hz   Im(lambda) / 2 pi in the rotating frame of eq. (17), signed (the paper's omega)
  shaft_view_hz rotating_hz + Omega / 2 pi, eq. (18): the whirl seen by a stationary observer;
                forward whirl > 0, backward < 0 (this is the sign `whirl` reports)
  disk_view_hz  (..., 2): |omega| + Omega and ||omega| - Omega|, eq. (21)

Modes are ordered by |shaft_view_hz|, backward before forward at equal magnitude.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import torch

from ..units import TWO_PI
from ..validation import is_integer, to_int
from . import energies, mode_shapes, modes_report
from .error_estimate import mode_errors, reduction_errors

if TYPE_CHECKING:
    from ..assembly import SystemMatrices
    from ..solve.reduction import ModalReduction

ZERO_TOL = 1e-7  # relative to the largest |frequency| of a member at a speed: round-off level
#: |Re lambda| / |lambda| (a damping ratio) below this is round-off: an undamped rotor shows +-1e-15
DAMPING_ROUND_OFF = 1e-9


def _whirl(f0: torch.Tensor) -> torch.Tensor:
    scale = f0.abs().nan_to_num(0.0).amax(-1, keepdim=True)
    return torch.sign(torch.where(f0.abs() <= ZERO_TOL * scale, 0.0, f0))


def disk_view(rotating_hz: torch.Tensor, spin_hz: torch.Tensor, rigid_disks: bool) -> torch.Tensor:
    """Eq. (21) (..., 2): |omega| + Omega and ||omega| - Omega| from the rotating-frame frequency
    omega (..., m) and the spin (..., 1), Hz; rigid disks: |omega + Omega| twice (the shaft view)."""
    if rigid_disks:
        f = (rotating_hz + spin_hz).abs()
        return torch.stack([f, f], dim=-1)
    w = rotating_hz.abs()
    return torch.stack([w + spin_hz, (w - spin_hz).abs()], dim=-1)


def damping_ratio(lam: torch.Tensor) -> torch.Tensor:
    """-Re(lambda) / |lambda| of stationary-frame eigenvalues."""
    return -lam.real / lam.abs().clamp_min(torch.finfo(torch.float64).tiny)


def growing(lam: torch.Tensor) -> torch.Tensor:
    """Re(lambda) > 0 beyond round-off, for stationary-frame eigenvalues (..., m): see
    Modes.unstable."""
    scale = lam.abs().nan_to_num(0.0).amax(-1, keepdim=True)
    near_zero = lam.abs() <= ZERO_TOL * scale
    tol = torch.where(near_zero, ZERO_TOL * scale, DAMPING_ROUND_OFF * lam.abs())
    return lam.real > tol


def _unit_phase_fixed(Z: torch.Tensor) -> torch.Tensor:
    """Each column of Z (..., N, m) at unit norm, its largest coordinate real and positive."""
    Z = Z / torch.linalg.vector_norm(Z, dim=-2, keepdim=True)
    big = torch.gather(Z, -2, Z.abs().argmax(dim=-2, keepdim=True))
    return Z * (big.conj() / big.abs())


def sort_order(lam: torch.Tensor, omega: torch.Tensor) -> torch.Tensor:
    """The order of the modes (B, S, m): by |shaft-view frequency|, backward before forward."""
    f0 = (lam.imag + omega[..., None]) / TWO_PI
    # |f0| on a 1e-7 Hz grid so that a pair equal up to round-off sorts by whirl
    key = torch.round(f0.abs() * 1e7) * 4 + (_whirl(f0) + 1)
    return torch.argsort(key, dim=-1, stable=True)


@dataclass
class Modes:
    """The natural modes of B rotors at S speeds, ordered by |shaft-view frequency| (see the
    module docstring); every per-mode property has shape (B, S, n_modes)."""

    eigenvalues: torch.Tensor  # (B, S, m) complex, rotating frame, 1/s
    _vectors: torch.Tensor | None  # (B, S, N, m) generalised coordinates Z (None: not expanded yet)
    omega: torch.Tensor  # (B, S) spin speed, rad/s
    system: SystemMatrices  # what they were solved from
    failure_reasons: tuple = ()  # per member: None, or why its solve failed (its results are NaN)
    reduction: ModalReduction | None = None  # what they were solved on (None: the full problem)
    #: a reduced solve's coordinates q (B, S, r, m) on reduction.basis P: Z = P q, expanded on
    #: first use of `vectors` (a dataset keeps 20 of ~90 modes: only those are expanded)
    _coordinates: torch.Tensor | None = None
    _values_only: bool = False  # solved with vectors=False: no shapes

    @property
    def vectors(self) -> torch.Tensor:
        """(B, S, N, m) complex generalised coordinates Z of each mode: unit norm, the largest
        coordinate real and positive (a reproducible phase)."""
        if self._values_only:
            raise ValueError("these modes were solved with vectors=False: solve again with vectors=True for shapes")
        if self._vectors is None:
            q = self._coordinates
            assert q is not None and self.reduction is not None, "a reduced solve keeps its coordinates"
            P = self.reduction.basis.to(q.dtype)
            self._vectors = _unit_phase_fixed(torch.einsum("bnr,bsrm->bsnm", P, q))
        return self._vectors

    def mass_coordinates(self, member: int = 0) -> tuple[torch.Tensor, torch.Tensor]:
        """(X (S, n, m), W (n, n)) with Z^H M Z = X^H W X for member's modes, for mass-weighted
        comparisons (MAC): the reduced coordinates and the identity for a reduced solve (its
        basis is M-orthonormal), else Z and M."""
        if self._coordinates is not None:
            q = self._coordinates[member]
            return q, torch.eye(q.shape[-2], dtype=torch.float64, device=q.device)
        return self.vectors[member], self.system.mass[member]

    @property
    def failed(self) -> torch.Tensor:
        """(B,) True for the members whose solve failed (see failure_reasons)."""
        B = self.eigenvalues.shape[0]
        reasons = self.failure_reasons or (None,) * B
        return torch.tensor([r is not None for r in reasons], device=self.eigenvalues.device)

    @classmethod
    def from_eig(cls, lam, Z, omega, system, reduction=None) -> Modes:
        """From eigenvalues (B, S, m) and coordinates (B, S, N, m): normalised, phase-fixed,
        sorted.  With the ModalReduction they were solved on, Z holds reduced coordinates q
        (B, S, r, m) on reduction.basis and the full ones are made only when asked for.  Z None:
        eigenvalues alone (solve(..., vectors=False))."""
        order = sort_order(lam, omega)
        lam = torch.gather(lam, -1, order)
        if Z is None:
            return cls(lam, None, omega, system, reduction=reduction, _values_only=True)
        Z = torch.gather(Z, -1, order[..., None, :].expand_as(Z))
        if reduction is not None:
            return cls(lam, None, omega, system, reduction=reduction, _coordinates=Z)
        return cls(lam, _unit_phase_fixed(Z), omega, system)

    # -- selection -------------------------------------------------------------------------
    @property
    def n_modes(self) -> int:
        """Modes per rotor and speed."""
        return self.eigenvalues.shape[-1]

    def select(self, index: torch.Tensor) -> Modes:
        """Keep the modes index (B, S, k) (or (k,)) in that order."""
        index = torch.as_tensor(index, device=self.eigenvalues.device)
        if index.is_floating_point() or index.is_complex() or index.dtype == torch.bool:
            raise ValueError(f"index of dtype {index.dtype}: must be integers (mode numbers)")
        index = index.to(torch.int64)  # gather takes int64; a list, numpy array or int32 may come in
        if index.dim() == 1:
            index = index.expand(*self.eigenvalues.shape[:2], -1)
        lam = torch.gather(self.eigenvalues, -1, index)
        take = lambda V: torch.gather(V, -1, index[..., None, :].expand(*V.shape[:-1], -1))  # noqa: E731
        coordinates = None if self._coordinates is None else take(self._coordinates)
        vectors = None if self._vectors is None else take(self._vectors)
        return Modes(
            lam, vectors, self.omega, self.system, self.failure_reasons, self.reduction, coordinates, self._values_only
        )

    def lowest(self, n: int, whirl: str | None = None) -> Modes:
        """The n lowest modes by |shaft-view frequency|; whirl='forward'/'backward' keeps one kind.

        Rigid-body modes of a free rotor (zero shaft-view frequency) count as neither.
        whirl='both' is the same as None (every mode, by |frequency|).
        """
        if not is_integer(n) or to_int(n) < 0:  # Python, numpy or 0-d torch integers; not bools
            raise ValueError(f"n = {n!r}: must be a non-negative integer (how many modes)")
        n = to_int(n)
        if whirl not in (None, "both", "forward", "backward"):
            raise ValueError(f"whirl = {whirl!r}: must be 'forward', 'backward', 'both' or None")
        if whirl in (None, "both"):
            if n > self.n_modes:
                raise ValueError(f"asked for {n} modes, the system has {self.n_modes}")
            return self.select(torch.arange(n, device=self.eigenvalues.device))
        sign = {"forward": 1.0, "backward": -1.0}[whirl]
        keep = self.whirl == sign
        counts = keep.sum(-1)[~self.failed]  # failed members are all NaN: not counted
        if counts.numel() and int(counts.min()) < n:
            raise ValueError(f"only {int(counts.min())} {whirl} modes in some member/speed, asked for {n}")
        # stable sort puts the kept modes first, in their existing order
        order = torch.argsort((~keep).to(torch.int8), dim=-1, stable=True)[..., :n]
        return self.select(order)

    # -- frequencies, damping ----------------------------------------------------------------
    @property
    def spin_hz(self) -> torch.Tensor:
        """Spin speed Omega / 2 pi (B, S, 1), Hz."""
        return self.omega[..., None] / TWO_PI

    @property
    def rotating_hz(self) -> torch.Tensor:
        """Damped natural frequency in the rotating frame, Im(lambda)/2pi, signed (Hz)."""
        return self.eigenvalues.imag / TWO_PI

    @property
    def shaft_view_hz(self) -> torch.Tensor:
        """Eq. (18): rotating_hz + Omega/2pi, stationary observer of the shaft; forward > 0."""
        return self.rotating_hz + self.spin_hz

    @property
    def tracking_hz(self) -> torch.Tensor:
        """What branches are followed by between speeds (results.tracking): the signed shaft
        view, as a forward and a backward mode of one shape differ only in it."""
        return self.shaft_view_hz

    @property
    def whirl(self) -> torch.Tensor:
        """+1 forward, -1 backward (sign of shaft_view_hz), 0 for a non-whirling mode
        (|f| below ZERO_TOL of the largest |f| at that member and speed)."""
        return _whirl(self.shaft_view_hz)

    @property
    def disk_view_hz(self) -> torch.Tensor:
        """Eq. (21): the two branches |omega| + Omega and ||omega| - Omega| (..., 2), Hz.

        Rigid disks (ND = 0) have no deflection of their own to see: their disk view is the
        shaft view (the paper, section 5.1), |shaft_view_hz| in both columns."""
        return disk_view(self.rotating_hz, self.spin_hz, self.system.layout.n_disk_modes == 0)

    @property
    def stationary_eigenvalues(self) -> torch.Tensor:
        """lambda + j Omega: the eigenvalues a stationary observer of the shaft sees."""
        return self.eigenvalues + 1j * self.omega[..., None]

    @property
    def damping_ratio(self) -> torch.Tensor:
        """-Re(lambda) / |lambda_stationary| (the real part is the same in both frames)."""
        return damping_ratio(self.stationary_eigenvalues)

    @property
    def log_decrement(self) -> torch.Tensor:
        """-2 pi Re(lambda) / |Im(lambda_stationary)|; inf for a non-oscillating mode."""
        lam = self.stationary_eigenvalues
        return -TWO_PI * lam.real / lam.imag.abs()

    @property
    def unstable(self) -> torch.Tensor:
        """Re(lambda) > 0 beyond round-off: DAMPING_ROUND_OFF |lambda| for a whirling mode.  A mode at zero
        stationary frequency (a free rotor's rigid-body double root, which round-off splits by
        ~sqrt(eps)) must exceed ZERO_TOL of the largest |lambda| instead.  (Bearing stiffness
        and damping are capped, rotor.MAX_BEARING_*, where this stops telling round-off from
        growth.)"""
        return growing(self.stationary_eigenvalues)

    # -- energies (energies.py) -------------------------------------------------------------
    def disk_moment_balance(self) -> torch.Tensor:
        """|sum_i m_i| / sum_i |m_i| (B, S, m) of the disks' moments on the shaft (energies.py)."""
        return energies.disk_moment_balance(self)

    @property
    def part_names(self) -> list[str]:
        """Names of the last axis of strain_energy_fractions()."""
        return energies.part_names(self)

    def strain_energy_fractions(self) -> torch.Tensor:
        """Share of each mode's potential energy per part (B, S, m, parts), rows sum to 1.

        Parts: shaft bending (E I), shaft shear (k G A), bearings (direct k), and each disk's
        plate strain + centrifugal membrane energy.  Rigid-body modes of a free rotor have
        no strain energy and give NaN.
        """
        return energies.strain_energy_fractions(self)

    # -- mode shapes (mode_shapes.py) and reports (modes_report.py) ----------------------------
    def shaft_deflection(self, x, part: str = "total") -> torch.Tensor:
        """Complex deflection v + j w of the shaft at x (P,) or (B, P) metres: (B, S, m, P);
        part 'total', 'bending' or 'shear'.  Rotating-frame amplitude of each mode."""
        return mode_shapes.shaft_deflection(self, x, part)

    def disk_deflection(self, disk: int, r) -> torch.Tensor:
        """Phi_D(r) Z_D of disk `disk` (0-based) at radii r (P,) m: (B, S, m, P); zero for rigid disks."""
        return mode_shapes.disk_deflection(self, disk, r)

    def table(self, member: int = 0, speed: int = 0, n: int = 15, whirl: str | None = "forward") -> list[dict]:
        """Rows for the n lowest modes of one rotor at one speed (plain Python numbers)."""
        return modes_report.table(self, member, speed, n, whirl)

    def basis_dict(self) -> dict:
        """The basis these modes were solved on, as plain numbers (for JSON and manifests)."""
        return modes_report.basis_dict(self)

    def basis_summary(self, error_estimate: float | None = None) -> str:
        """One line for a report header: the basis, its size and (if given) the error estimate."""
        return modes_report.basis_summary(self, error_estimate)

    def error_estimate(self) -> torch.Tensor:
        """Relative error of each mode's eigenvalue against the continuum model (B, S, m): an
        a-posteriori bound from one hierarchical refinement of the basis (shaft functions and
        plate modes), plus, for a reduced solve, the projection's own error from its residual
        (error_estimate.py)."""
        est = mode_errors(self.eigenvalues, self.vectors, self.omega, self.system)
        if self.reduction is not None:
            assert self._coordinates is not None
            est = est + reduction_errors(self.eigenvalues, self._coordinates, self.omega, self.system, self.reduction)
        return est

    def residual(self) -> torch.Tensor:
        """Backward error of each mode in the full eq. (17), (B, S, m):
        |(lambda^2 M + lambda C + K) Z| / ((|lambda|^2 |M| + |lambda| |C| + |K|) |Z|), Frobenius
        norms for the matrices.  Round-off level (~1e-15) for the full solve; an a-posteriori
        error indicator for the reduced one."""
        M, C, K = self.system.at(self.omega)
        lam = self.eigenvalues[..., None, :]  # (B, S, 1, m)
        Z = self.vectors
        r = lam**2 * (M @ Z) + lam * (C @ Z) + K @ Z
        nrm = lambda A: torch.linalg.matrix_norm(A)[..., None]  # noqa: E731
        scale = lam.abs().squeeze(-2) ** 2 * nrm(M) + lam.abs().squeeze(-2) * nrm(C) + nrm(K)
        return torch.linalg.vector_norm(r, dim=-2) / (scale * torch.linalg.vector_norm(Z, dim=-2))
