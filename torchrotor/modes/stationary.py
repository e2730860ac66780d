"""Modes of the stationary real form (solve/stationary.py): any supports, anisotropic included
(the `SolvedModes` contract, modes/base.py).

Each physical mode is one eigenvalue lambda = -sigma + j w (w >= 0) of the real 2N form with
its coordinates q = [x; y].  The motion W(t) = x(t) + j y(t) of every coordinate is the sum of a
forward circle f e^{j w t} and a backward one g e^{-j w t}, f = (x + j y)/2, g = (conj x + j
conj y)/2: an ellipse.  `forward_fraction` is the forward part's share of the mass-weighted
motion, |f|_M^2 / (|f|_M^2 + |g|_M^2): 1 for a forward circle, 0 for a backward one, 1/2 for a
straight line.  `whirl` is +1 (forward) where the shaft whirls forward (|f(x)| > |g(x)|)
wherever its orbit is at least 1 % of the largest, -1 where it whirls backward there, 0 (mixed)
where a zone of such an orbit whirls the other way or the orbit is a line (read from the shape
functions on every element, so that a thin zone is not missed: modes/whirl.py).  The shaft
view is w signed by the dominant part (eq. 18's sign: forward > 0); the rotating-frame
frequency (shaft view - Omega), the disk view (eq. 21), the energies, the mode type and the
shapes (`vectors`) are the dominant circle's: for isotropic supports, where every orbit is a
circle, they are the complex form's (tested to 1e-8).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import torch

from ..units import TWO_PI
from .base import STATIONARY, SolvedModes, unit_phase_fixed
from .whirl import circles, whirl_direction

if TYPE_CHECKING:
    from ..solve.options import SolveOptions
    from ..solve.stationary_reduced import StationaryReduction
    from ..solve.workspace import Workspace

#: speeds whose whirl is read at once: the readings are (B, speeds, m, points)
WHIRL_CHUNK = 8
#: a mode whose energy on one circle is below this share of the other's is on one circle alone
#: (amplitude 1e-10: round-off; WHIRL_TOL, what counts as a circle at a point, is 1e-6)
PURE_CIRCLE = 1e-20
#: a forward_fraction this close to 1/2 is a straight line up to round-off
LINE_TOL = 1e-6


@dataclass
class StationaryModes(SolvedModes):
    """Modes at B rotors x S speeds, (B, S, m) each, ordered by frequency."""

    form = STATIONARY
    PER_MODE = ("eigenvalues", "forward_fraction", "whirl_codes", "coordinates", "reduced_coordinates")

    eigenvalues: torch.Tensor  #: stationary frame, Im >= 0
    omega: torch.Tensor  #: (B, S) rad/s
    workspace: Workspace
    options: SolveOptions
    forward_fraction: torch.Tensor
    whirl_codes: torch.Tensor  #: +1 forward, -1 backward, 0 mixed (`whirl`)
    #: (B, S, 2N, m) real-form coordinates q = [x; y] of each mode (None: solved without vectors)
    coordinates: torch.Tensor | None = field(repr=False)
    failure_reasons: tuple = ()
    #: what a reduced solve was solved on (solve/stationary_reduced.py; None: the full problem)
    reduction: StationaryReduction | None = field(default=None, repr=False)
    #: a reduced solve's coordinates y (B, S, 2 r_max, m) on the reduction's P2 (q = P2 y)
    reduced_coordinates: torch.Tensor | None = field(default=None, repr=False)

    @classmethod
    def from_eig(cls, lam, q, omega, workspace, options, reduction=None, reduced=None) -> StationaryModes:
        """From the real form's eigenvalues (B, S, 4N) and coordinates (B, S, 2N, 4N) (None: no
        vectors): one of each conjugate pair (Im >= 0), by frequency, the whirl read.  A reduced
        solve (`reduction`) gives them already so, with its own coordinates `reduced`."""
        if reduction is None:
            order = torch.argsort(lam.imag, dim=-1, descending=True)[..., : lam.shape[-1] // 2].flip(-1)
            lam = torch.gather(lam, -1, order)
            if q is not None:
                q = torch.gather(q, -1, order[..., None, :].expand(-1, -1, q.shape[-2], -1))
        given = dict(reduction=reduction, reduced_coordinates=reduced)
        if q is None:
            unknown = torch.full(lam.shape, torch.nan, dtype=torch.float64, device=lam.device)
            none = torch.zeros_like(unknown, dtype=torch.int64)
            return cls(lam, omega, workspace, options, unknown, none, None, **given)
        if reduction is None:
            fraction, whirl = _whirl(workspace.system, _circles(q))
        else:  # read on the basis: P is M-orthonormal, the same at every speed
            P = reduction.reduction.projection
            fraction, whirl = _whirl(workspace.system, _circles(reduced), P[:, : workspace.system.layout.n_shaft], True)
        return cls(lam, omega, workspace, options, fraction, whirl, q, **given)

    def error_estimate(self) -> torch.Tensor:
        """Relative error (B, S, m) of each eigenvalue against the full stationary form on the
        same basis: a reduced solve's projection error (solve/stationary_reduced.py), 0 for the
        full solve.  (The basis's own discretisation error is the complex form's estimate, which
        `torchrotor.solve` gives for the isotropic part.)"""
        if self.reduction is None:
            return torch.zeros(self.eigenvalues.shape, dtype=torch.float64, device=self.eigenvalues.device)
        if self.reduced_coordinates is None:
            raise ValueError("these modes were solved with vectors=False: solve again with vectors=True for estimates")
        return self.reduction.errors(self.eigenvalues, self.reduced_coordinates, self.omega)

    @property
    def frequency_hz(self) -> torch.Tensor:
        """Damped natural frequency w / 2 pi, Hz (>= 0)."""
        return self.eigenvalues.imag / TWO_PI

    # -- the contract (modes/base.py) ----------------------------------------------------------
    @property
    def stationary_eigenvalues(self) -> torch.Tensor:
        """The eigenvalues themselves: this form is the stationary frame's."""
        return self.eigenvalues

    @property
    def whirl(self) -> torch.Tensor:
        """+1 forward, -1 backward, 0 mixed (the stations disagree, or a line)."""
        return self.whirl_codes

    @property
    def shaft_view_hz(self) -> torch.Tensor:
        """The frequency signed by the dominant whirl (forward > 0), Hz; a straight-line orbit
        (forward_fraction within LINE_TOL of 1/2: round-off decides) counts forward."""
        ff = self.forward_fraction
        signed = torch.where(ff >= 0.5 - LINE_TOL, 1.0, -1.0) * self.frequency_hz
        return torch.where(ff.isnan(), torch.nan, signed)  # solved without vectors: no whirl

    @property
    def tracking_hz(self) -> torch.Tensor:
        """What branches are followed by between speeds (analyses.tracking): the frequency
        unsigned, as an orbit's whirl may change along a branch (a line at rest, an ellipse at
        speed) and its direction is in the 2N shape that the MAC compares."""
        return self.frequency_hz

    @property
    def rotating_hz(self) -> torch.Tensor:
        """The dominant circle's frequency in the rotating frame, shaft view - spin (eq. 18 read
        backwards), Hz: what the complex form's rotating_hz is for isotropic supports."""
        return self.shaft_view_hz - self.spin_hz

    def _shapes(self) -> torch.Tensor:
        if self.coordinates is None:
            raise ValueError("these modes were solved with vectors=False: solve again with vectors=True for shapes")
        return self.coordinates

    @property
    def vectors(self) -> torch.Tensor:
        """(B, S, N, m) eq. (17)'s coordinates of each mode's dominant circle (f where it whirls
        forward, g where backward), unit norm, phase fixed."""
        f, g = _circles(self._shapes())
        return unit_phase_fixed(torch.where((self.shaft_view_hz >= 0)[..., None, :], f, g))

    def basis_coordinates(self) -> tuple[torch.Tensor | None, torch.Tensor]:
        """A reduced solve's dominant circles on its basis, (P (B, N, r), X (B, S, r, m)); else
        (None, vectors) (what the energies are read from)."""
        if self.reduction is None or self.reduced_coordinates is None:
            return None, self.vectors
        f, g = _circles(self.reduced_coordinates)
        return self.reduction.reduction.projection, torch.where((self.shaft_view_hz >= 0)[..., None, :], f, g)

    def mass_coordinates(self, member: int = 0) -> tuple[torch.Tensor, torch.Tensor]:
        """(q (S, 2N, m), M2 (2N, 2N)) of member's modes, for mass-weighted comparisons (MAC);
        for a reduced solve its own (y (S, 2r, m), I): P is M-orthonormal."""
        if self.reduction is not None and self.reduced_coordinates is not None:
            y = self.reduced_coordinates[member]
            return y, torch.eye(y.shape[-2], dtype=torch.float64, device=y.device)
        M = self.system.mass[member]
        return self._shapes()[member], torch.block_diag(M, M)


def _circles(q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The forward and backward circles f, g (B, S, N, m) of coordinates q = [x; y] (B, S, 2N, m)."""
    N = q.shape[-2] // 2
    return circles(q[..., :N, :], q[..., N:, :])


def _whirl(system, circles_fg: tuple[torch.Tensor, torch.Tensor], basis=None, orthonormal: bool = False):
    """(forward_fraction, whirl) (B, S, m) of modes with circles f, g (B, S, n, m): eq. (17)'s
    coordinates, or a reduction's (orthonormal=True: on an M-orthonormal basis, whose shaft
    rows `basis` (B, NS, r) the whirl is read with)."""
    f, g = circles_fg
    if orthonormal:
        energy = lambda v: (v.conj() * v).sum(-2).real  # noqa: E731
    else:
        M = system.mass.to(f.dtype)[:, None]
        energy = lambda v: (v.conj() * (M @ v)).sum(-2).real  # noqa: E731
    ef, eg = energy(f), energy(g)
    fraction = ef / (ef + eg).clamp_min(1e-300)
    # a mode on one circle alone (isotropic supports: the other is zero to round-off) whirls that
    # way at every point: its orbits need no reading along the shaft
    forward, backward = eg <= PURE_CIRCLE * ef, ef <= PURE_CIRCLE * eg
    pure = torch.where(forward, 1, -1)
    if bool((forward | backward).all()):
        return fraction, pure
    chunks = zip(f.split(WHIRL_CHUNK, 1), g.split(WHIRL_CHUNK, 1))
    whirl = torch.cat([whirl_direction(system, fc, gc, basis) for fc, gc in chunks], 1)
    return fraction, torch.where(forward | backward, pure, whirl)
