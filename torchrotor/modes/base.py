"""One contract for the solved modes of both forms of eq. (17): the complex N-coordinate form
(modes/complex.py, isotropic supports) and the stationary real 2N form (modes/stationary.py, any
supports).  Whatever reads modes (tracking, Campbell sweeps, crossings, energies, mode types,
shapes, the response) asks only for what `SolvedModes` names, so it never asks which form it
has: where the forms differ in what an analysis does with them, the difference is data on
`Form` (class data, one instance per form), not a branch.

Every per-mode quantity has shape (B, S, m): B rotors, S speeds, m modes.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar, TypeVar

import numpy as np
import torch

from ..units import TWO_PI
from ..validation import is_integer, to_int
from . import energies, shapes, types

if TYPE_CHECKING:
    from ..assembly import SystemMatrices
    from ..solve.options import SolveOptions
    from ..solve.workspace import Workspace

ZERO_TOL = 1e-7  # relative to the largest |frequency| of a member at a speed: round-off level
#: |Re lambda| / |lambda| (a damping ratio) below this is round-off: an undamped rotor shows +-1e-15
DAMPING_ROUND_OFF = 1e-9


def whirl_sign(f0: torch.Tensor) -> torch.Tensor:
    """+1 / -1 / 0: the sign of a signed shaft-view frequency (..., m), 0 where |f0| is below
    ZERO_TOL of the largest at that member and speed (a mode that does not whirl)."""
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


#: a mode damped beyond this has no resonance peak (amplification factor <= 1): Campbell figures
#: leave it out and Level I stability does not read it (the stationary form of a rotor on oil
#: films has many such, from the films' damping)
OVERDAMPED_ZETA = 0.5


def damping_ratio(lam: torch.Tensor) -> torch.Tensor:
    """-Re(lambda) / |lambda| of stationary-frame eigenvalues."""
    return -lam.real / lam.abs().clamp_min(torch.finfo(torch.float64).tiny)


def growing(lam: torch.Tensor) -> torch.Tensor:
    """Re(lambda) > 0 beyond round-off, for stationary-frame eigenvalues (..., m): see
    SolvedModes.unstable."""
    scale = lam.abs().nan_to_num(0.0).amax(-1, keepdim=True)
    near_zero = lam.abs() <= ZERO_TOL * scale
    tol = torch.where(near_zero, ZERO_TOL * scale, DAMPING_ROUND_OFF * lam.abs())
    return lam.real > tol


def unit_phase_fixed(Z: torch.Tensor) -> torch.Tensor:
    """Each column of Z (..., N, m) at unit norm, its largest coordinate real and positive."""
    Z = Z / torch.linalg.vector_norm(Z, dim=-2, keepdim=True)
    big = torch.gather(Z, -2, Z.abs().argmax(dim=-2, keepdim=True))
    return Z * (big.conj() / big.abs())


@dataclass(frozen=True)
class Form:
    """What the analyses do differently with one form's modes, as data."""

    name: str  #: 'complex' or 'stationary'
    #: state coordinates per coordinate of eq. (17): 2 (N complex -> 2N) or 4 (2N real -> 4N)
    state_per_coordinate: int
    #: what a whirl code of 0 is called: a mode that does not whirl, or an orbit whose stations disagree
    non_whirling: str
    #: the branch label prefix of such modes (F1, B1, ... and R1 or M1)
    non_whirling_label: str
    #: a branch's whirl (K,) for its label, from its whirl codes along the sweep (S, K)
    branch_whirl: Callable[[np.ndarray], np.ndarray]

    def whirl_name(self, code: int) -> str:
        """'forward' (+1), 'backward' (-1), or this form's name for 0."""
        return {1: "forward", -1: "backward"}.get(int(code), self.non_whirling)


#: eq. (17) itself: every orbit a circle, so a branch whirls one way at every speed (read at the first)
COMPLEX = Form("complex", 2, "none", "R", lambda whirl: whirl[0])
#: anisotropic supports: at rest their orbits are straight lines, so a branch is labelled by the
#: whirl most of the sweep has
STATIONARY = Form("stationary", 4, "mixed", "M", lambda whirl: np.sign(whirl.sum(0)))

#: name -> form (SolveOptions.form names one)
FORM = {form.name: form for form in (COMPLEX, STATIONARY)}

M = TypeVar("M", bound="SolvedModes")


class SolvedModes:
    """The modes of B rotors at S speeds in one form (`form`), ordered by |frequency|.

    Each form provides its eigenvalues (its own frame), the speeds `omega` (B, S) rad/s, the
    `workspace` it was solved in and the `options` it was solved with, and: `stationary_eigenvalues`,
    `rotating_hz`, `shaft_view_hz`, `tracking_hz`, `whirl`, `vectors` (eq. 17's coordinates Z),
    `basis_coordinates`, `mass_coordinates`, and names its per-mode fields (PER_MODE).  The rest
    is shared here, `select` and `cat` included."""

    form: ClassVar[Form]
    #: the fields with one value per mode (last axis) at each speed (axis 1), None where not kept:
    #: `select` gathers them, `cat` joins them (with omega); the others are the solve's, shared
    PER_MODE: ClassVar[tuple[str, ...]]
    eigenvalues: torch.Tensor
    omega: torch.Tensor
    workspace: Workspace
    options: SolveOptions
    failure_reasons: tuple

    # -- what each form provides -----------------------------------------------------------------
    @property
    def stationary_eigenvalues(self) -> torch.Tensor:
        """The eigenvalues a stationary observer of the shaft sees (B, S, m)."""
        raise NotImplementedError

    @property
    def rotating_hz(self) -> torch.Tensor:
        """Damped natural frequency in the rotating frame, signed (the paper's omega), Hz."""
        raise NotImplementedError

    @property
    def shaft_view_hz(self) -> torch.Tensor:
        """Eq. (18): the whirl frequency a stationary observer of the shaft sees; forward > 0, Hz."""
        raise NotImplementedError

    @property
    def tracking_hz(self) -> torch.Tensor:
        """What branches are followed by between speeds (analyses.tracking), Hz."""
        raise NotImplementedError

    def error_estimate(self) -> torch.Tensor:
        """Relative error (B, S, m) of each eigenvalue (the form's own estimate)."""
        raise NotImplementedError

    @property
    def whirl(self) -> torch.Tensor:
        """+1 forward, -1 backward, 0 (`form.non_whirling`)."""
        raise NotImplementedError

    @property
    def vectors(self) -> torch.Tensor:
        """(B, S, N, m) eq. (17)'s complex coordinates Z of each mode, unit norm, phase fixed."""
        raise NotImplementedError

    def basis_coordinates(self) -> tuple[torch.Tensor | None, torch.Tensor]:
        """(P, X): eq. (17)'s coordinates Z = P X of each mode, P (B, N, r) a reduction's basis and
        X (B, S, r, m), or (None, Z) (what the energies are read from without expanding)."""
        return None, self.vectors

    def mass_coordinates(self, member: int = 0) -> tuple[torch.Tensor, torch.Tensor]:
        """(X (S, n, m), W (n, n)) for member's modes, mass-weighted comparisons (MAC) being
        X^H W X: the coordinates that tell this form's modes apart."""
        raise NotImplementedError

    def select(self: M, index) -> M:
        """Keep the modes index (B, S, k) (or (k,)) in that order."""
        index = self.index(index)

        def take(V: torch.Tensor | None) -> torch.Tensor | None:
            if V is None:
                return None
            shape = (*index.shape[:2], *(1,) * (V.dim() - 3), index.shape[-1])  # (B, S, 1.., k)
            return torch.gather(V, -1, index.reshape(shape).expand(*V.shape[:-1], -1))

        return dataclasses.replace(self, **{f: take(getattr(self, f)) for f in self.PER_MODE})  # type: ignore[type-var]

    @classmethod
    def cat(cls: type[M], parts: Sequence[M]) -> M:
        """Solves of one workspace at successive speeds as one result over all the speeds (a
        reduced solve's coordinates kept unexpanded: one reduction for every part)."""
        first = parts[0]
        joined = {
            f: None if getattr(first, f) is None else torch.cat([getattr(p, f) for p in parts], 1)
            for f in (*cls.PER_MODE, "omega")
        }
        return dataclasses.replace(first, **joined)  # type: ignore[type-var]

    # -- shared -----------------------------------------------------------------------------------
    @property
    def system(self) -> SystemMatrices:
        """The eq. (17) these modes were solved from."""
        return self.workspace.system

    @property
    def n_modes(self) -> int:
        """Modes per rotor and speed."""
        return self.eigenvalues.shape[-1]

    @property
    def failed(self) -> torch.Tensor:
        """(B,) True for the members whose solve failed (see failure_reasons)."""
        B = self.eigenvalues.shape[0]
        reasons = self.failure_reasons or (None,) * B
        return torch.tensor([r is not None for r in reasons], device=self.eigenvalues.device)

    @property
    def spin_hz(self) -> torch.Tensor:
        """Spin speed Omega / 2 pi (B, S, 1), Hz."""
        return self.omega[..., None] / TWO_PI

    @property
    def disk_view_hz(self) -> torch.Tensor:
        """Eq. (21): the two branches |omega| + Omega and ||omega| - Omega| (..., 2), Hz.

        Rigid disks (every one rigid, or ND = 0) have no deflection of their own to see: their disk
        view is the shaft view (the paper, section 5.1), |shaft_view_hz| in both columns."""
        return disk_view(self.rotating_hz, self.spin_hz, not self.system.layout.elastic)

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

    def lowest(self: M, n_modes: int, whirl: str | None = None) -> M:
        """The n_modes lowest modes by |shaft-view frequency|; whirl='forward'/'backward' keeps one kind.

        Modes that do not whirl (a free rotor's rigid-body modes; mixed orbits) count as neither.
        whirl='both' is the same as None (every mode, by |frequency|).
        """
        if not is_integer(n_modes) or to_int(n_modes) < 0:  # Python, numpy or 0-d torch integers; not bools
            raise ValueError(f"n_modes = {n_modes!r}: must be a non-negative integer (how many modes)")
        n_modes = to_int(n_modes)
        if whirl not in (None, "both", "forward", "backward"):
            raise ValueError(f"whirl = {whirl!r}: must be 'forward', 'backward', 'both' or None")
        if whirl in (None, "both"):
            if n_modes > self.n_modes:
                raise ValueError(f"asked for {n_modes} modes, the system has {self.n_modes}")
            return self.select(torch.arange(n_modes, device=self.eigenvalues.device))
        sign = {"forward": 1.0, "backward": -1.0}[whirl]
        keep = self.whirl == sign
        counts = keep.sum(-1)[~self.failed]  # failed members are all NaN: not counted
        if counts.numel() and int(counts.min()) < n_modes:
            raise ValueError(f"only {int(counts.min())} {whirl} modes in some member/speed, asked for {n_modes}")
        # stable sort puts the kept modes first, in their existing order
        order = torch.argsort((~keep).to(torch.int8), dim=-1, stable=True)[..., :n_modes]
        return self.select(order)

    def index(self, index) -> torch.Tensor:
        """index (B, S, k) or (k,) checked as mode numbers, int64, (B, S, k)."""
        index = torch.as_tensor(index, device=self.eigenvalues.device)
        if index.is_floating_point() or index.is_complex() or index.dtype == torch.bool:
            raise ValueError(f"index of dtype {index.dtype}: must be integers (mode numbers)")
        index = index.to(torch.int64)  # gather takes int64; a list, numpy array or int32 may come in
        return index.expand(*self.eigenvalues.shape[:2], -1) if index.dim() == 1 else index

    # -- energies, mode types, shapes (energies.py, types.py, shapes.py) -----------------------------
    def disk_moment_balance(self) -> torch.Tensor:
        """|sum_i m_i| / sum_i |m_i| (B, S, m) of the disks' moments on the shaft (energies.py)."""
        return energies.disk_moment_balance(self)

    @property
    def part_names(self) -> list[str]:
        """Names of the last axis of strain_energy_fractions()."""
        return energies.part_names(self)

    def strain_energy_fractions(self) -> torch.Tensor:
        """Share of each mode's potential energy per part (B, S, m, parts), rows sum to 1.

        Parts: shaft bending (E I), shaft shear (k G A), bearings (direct k, with their pedestals), and each disk's
        plate strain + centrifugal membrane energy.  Rigid-body modes of a free rotor have
        no strain energy and give NaN.
        """
        return energies.strain_energy_fractions(self)

    def mode_types(self, energy: torch.Tensor | None = None) -> torch.Tensor:
        """Mode type codes (B, S, m): SHAFT, COUPLED or DISK (modes.types); energy:
        strain_energy_fractions(), if the caller has it already."""
        return types.mode_types(self, energy)

    def shaft_deflection(self, x, part: str = "total") -> torch.Tensor:
        """Complex deflection v + j w of the shaft at x (P,) or (B, P) metres: (B, S, m, P);
        part 'total', 'bending' or 'shear'.  Rotating-frame amplitude of each mode."""
        return shapes.shaft_deflection(self, x, part)

    def disk_deflection(self, disk: int, r) -> torch.Tensor:
        """Phi_D(r) Z_D of disk `disk` (0-based) at radii r (P,) m: (B, S, m, P); zero for rigid disks."""
        return shapes.disk_deflection(self, disk, r)
