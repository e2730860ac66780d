"""Modes: the solved natural modes of eq. (17)'s complex form for a batch of rotors at a list of
speeds (the `SolvedModes` contract, modes/base.py).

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

from ..reports import modes_table
from ..units import TWO_PI
from .base import COMPLEX, SolvedModes, unit_phase_fixed, whirl_sign
from .error_estimate import mode_errors, reduction_errors

if TYPE_CHECKING:
    from ..solve.options import SolveOptions
    from ..solve.reduction import ModalReduction
    from ..solve.workspace import Workspace


def sort_order(lam: torch.Tensor, omega: torch.Tensor) -> torch.Tensor:
    """The order of the modes (B, S, m): by |shaft-view frequency|, backward before forward."""
    f0 = (lam.imag + omega[..., None]) / TWO_PI
    # |f0| on a 1e-7 Hz grid so that a pair equal up to round-off sorts by whirl
    key = torch.round(f0.abs() * 1e7) * 4 + (whirl_sign(f0) + 1)
    return torch.argsort(key, dim=-1, stable=True)


@dataclass
class Modes(SolvedModes):
    """The natural modes of B rotors at S speeds, ordered by |shaft-view frequency| (see the
    module docstring); every per-mode property has shape (B, S, n_modes)."""

    form = COMPLEX
    PER_MODE = ("eigenvalues", "_vectors", "_coordinates")

    eigenvalues: torch.Tensor  # (B, S, m) complex, rotating frame, 1/s
    omega: torch.Tensor  # (B, S) spin speed, rad/s
    workspace: Workspace  # the solve's per-geometry workspace (its system, what re-solves reuse)
    options: SolveOptions  # what they were solved with
    failure_reasons: tuple = ()  # per member: None, or why its solve failed (its results are NaN)
    reduction: ModalReduction | None = None  # what they were solved on (None: the full problem)
    #: (B, S, N, m) generalised coordinates Z, unit norm and phase fixed (None: not expanded, or
    #: solved without vectors)
    _vectors: torch.Tensor | None = None
    #: a reduced solve's coordinates q (B, S, r, m) on reduction.projection P: Z = P q, expanded on
    #: first use of `vectors` (a dataset keeps 20 of ~90 modes: only those are expanded)
    _coordinates: torch.Tensor | None = None

    @classmethod
    def from_eig(cls, lam, Z, omega, workspace, options, failure_reasons=(), reduction=None) -> Modes:
        """From eigenvalues (B, S, m) and coordinates (B, S, N, m): normalised, phase-fixed,
        sorted.  With the ModalReduction they were solved on, Z holds reduced coordinates q
        (B, S, r, m) on reduction.projection and the full ones are made only when asked for.  Z None:
        eigenvalues alone (options.vectors False)."""
        order = sort_order(lam, omega)
        lam = torch.gather(lam, -1, order)
        given = dict(failure_reasons=tuple(failure_reasons), reduction=reduction)
        if Z is None:
            return cls(lam, omega, workspace, options, **given)
        Z = torch.gather(Z, -1, order[..., None, :].expand_as(Z))
        if reduction is not None:
            return cls(lam, omega, workspace, options, **given, _coordinates=Z)
        return cls(lam, omega, workspace, options, **given, _vectors=unit_phase_fixed(Z))

    # -- the contract (modes/base.py) ----------------------------------------------------------
    @property
    def vectors(self) -> torch.Tensor:
        """(B, S, N, m) complex generalised coordinates Z of each mode: unit norm, the largest
        coordinate real and positive (a reproducible phase)."""
        if not self.options.vectors:
            raise ValueError("these modes were solved with vectors=False: solve again with vectors=True for shapes")
        if self._vectors is None:
            q = self._coordinates
            assert q is not None and self.reduction is not None, "a reduced solve keeps its coordinates"
            P = self.reduction.projection.to(q.dtype)
            self._vectors = unit_phase_fixed(torch.einsum("bnr,bsrm->bsnm", P, q))
        return self._vectors

    def basis_coordinates(self) -> tuple[torch.Tensor | None, torch.Tensor]:
        """(P, q) of a reduced solve (Z = P q on its basis, never expanded here), else (None, Z)."""
        if self._coordinates is not None and self.reduction is not None:
            return self.reduction.projection, self._coordinates
        return None, self.vectors

    def mass_coordinates(self, member: int = 0) -> tuple[torch.Tensor, torch.Tensor]:
        """(X (S, n, m), W (n, n)) with Z^H M Z = X^H W X for member's modes, for mass-weighted
        comparisons (MAC): the reduced coordinates and the identity for a reduced solve (its
        basis is M-orthonormal), else Z and M."""
        if self._coordinates is not None:
            q = self._coordinates[member]
            return q, torch.eye(q.shape[-2], dtype=torch.float64, device=q.device)
        return self.vectors[member], self.system.mass[member]

    @property
    def stationary_eigenvalues(self) -> torch.Tensor:
        """lambda + j Omega: the eigenvalues a stationary observer of the shaft sees."""
        return self.eigenvalues + 1j * self.omega[..., None]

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
        """What branches are followed by between speeds (analyses.tracking): the signed shaft
        view, as a forward and a backward mode of one shape differ only in it."""
        return self.shaft_view_hz

    @property
    def whirl(self) -> torch.Tensor:
        """+1 forward, -1 backward (sign of shaft_view_hz), 0 for a non-whirling mode
        (|f| below ZERO_TOL of the largest |f| at that member and speed)."""
        return whirl_sign(self.shaft_view_hz)

    # -- reports (reports/modes_table.py) and error estimates -------------------------------------
    def table(self, member: int = 0, speed: int = 0, n_modes: int = 15, whirl: str | None = "forward") -> list[dict]:
        """Rows for the n_modes lowest modes of one rotor at one speed (plain Python numbers)."""
        return modes_table.table(self, member, speed, n_modes, whirl)

    def basis_dict(self) -> dict:
        """The basis these modes were solved on, as plain numbers (for JSON and manifests)."""
        return modes_table.basis_dict(self)

    def basis_summary(self, error_estimate: float | None = None) -> str:
        """One line for a report header: the basis, its size and (if given) the error estimate."""
        return modes_table.basis_summary(self, error_estimate)

    def error_estimate(self) -> torch.Tensor:
        """Relative error of each mode's eigenvalue against the continuum model (B, S, m): an
        a-posteriori bound from one hierarchical refinement of the basis (shaft functions and
        plate modes), plus, for a reduced solve, the projection's own error from its residual
        (error_estimate.py)."""
        est = mode_errors(self.eigenvalues, self.vectors, self.omega, self.workspace.hierarchy_blocks())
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
