"""The solve's front door: `solve` and `stationary_modes`, the natural modes of one rotor, rotors
of one layout, or a batch, at every speed.

Everything is checked here once, before any work (speeds, their spin strain, tabulated bearings'
ranges, the options: `SolveOptions.checked`); the mesh is chosen and eq. (17) assembled
(`discretise`); the form is picked once (complex or stationary) and its solve called
(solve.solver.SOLVERS).  The modes carry the workspace and the options, so `resolve` solves the
same rotors again at other speeds exactly as they were solved.
"""

from __future__ import annotations

import typing
from collections.abc import Sequence
from dataclasses import replace

import torch

from ..assembly import SystemMatrices
from ..batch import RotorBatch
from ..model import Rotor
from ..modes.base import SolvedModes
from ..modes.complex import Modes
from ..modes.stationary import StationaryModes
from ..solve.options import SolveOptions
from ..solve.screen import check_spin_strain
from ..solve.solver import solve_workspace
from ..solve.workspace import Workspace
from ..validation import speeds_per_member, speeds_rad_s
from .discretise import as_batch, discretise

Rotors = Rotor | Sequence[Rotor] | RotorBatch | SystemMatrices | Workspace


def _batch(rotors: Rotors, device) -> RotorBatch:
    if isinstance(rotors, Workspace):
        return rotors.system.batch
    return rotors.batch if isinstance(rotors, SystemMatrices) else as_batch(rotors, device)


def workspace_of(rotors: Rotors, batch: RotorBatch) -> Workspace:
    """A workspace given (its caches reused), one for an assembled system, or the rotors discretised."""
    if isinstance(rotors, Workspace):
        return rotors
    return Workspace(rotors if isinstance(rotors, SystemMatrices) else discretise(batch))


def checked_speeds(batch: RotorBatch, rpm=None, omega=None) -> torch.Tensor:
    """(B, S) rad/s from rpm= (rev/min) or omega= (rad/s), checked: finite, not negative, within
    the small-strain model's spin and within every tabulated bearing's speeds (by its choice)."""
    om = speeds_per_member(speeds_rad_s(rpm, omega), len(batch), batch.device)
    check_spin_strain(batch, om)
    batch.check_bearing_speeds(om)
    return om


def solve(
    rotors: Rotors,
    rpm=None,
    omega=None,
    cutoff_hz: float | str | None = "auto",
    margin: float = 2.0,
    device="cpu",
    enrich: bool = True,
    vectors: bool = True,
) -> Modes:
    """Natural modes of one rotor, a list of rotors of one layout, or a RotorBatch (or their
    SystemMatrices, or an earlier solve's `modes.workspace`, whose caches are reused), at every
    speed given (rpm in rev/min, or omega in rad/s; shape (S,) or (B, S)).

    cutoff_hz: a frequency: the reduced problem on the undamped non-rotating modes below
    margin * cutoff_hz, enriched (ModalReduction), trusted below cutoff_hz; "ceiling": the
    same at each rotor's frequency ceiling (the frequency its basis converges to); None: the
    full problem; "auto" (default): "ceiling" for a local basis whose mesh is chosen for a
    tolerance (the default basis), None for a basis named explicitly.
    enrich (reduced solves): add to the modes the static shapes under bearing forces and disk
    moments and each mode's first-order change with speed (default; about 1e-6 below the cutoff
    on the paper rotor); False: the modes alone, a basis about half the size and its eigenvalue
    problem several times cheaper, about 1e-3 (for a sweep at a coarser accuracy).
    vectors=False: the eigenvalues alone (frequencies, damping, whirl; about half the eig's
    time), no mode shapes, types or error estimates.
    Eq. (17)'s complex form: isotropic supports (anisotropic ones are refused by name, for
    `stationary_modes`).
    `Modes.error_estimate()` includes the reduction's error, `Modes.residual()` its backward error.
    """
    return typing.cast(Modes, solve_form(rotors, rpm, omega, "complex", cutoff_hz, margin, device, enrich, vectors))


def stationary_modes(
    rotors: Rotors,
    rpm=None,
    omega=None,
    cutoff_hz: float | str | None = "auto",
    margin: float = 2.0,
    device="cpu",
    enrich: bool = True,
    vectors: bool = True,
) -> StationaryModes:
    """The modes of one rotor or rotors of one layout, any supports (anisotropic included), at
    every speed, from the stationary real form (solve/stationary.py).  cutoff_hz, margin and
    enrich as `solve`'s: by default (a chosen local basis) reduced on the complex form's modal
    basis, the same for x and y (solve/stationary_reduced.py), its error against the full
    stationary solve in `StationaryModes.error_estimate()`; None: the full problem (for isotropic
    supports it agrees with `torchrotor.solve`'s full solve to 1e-9).  vectors=False:
    frequencies and damping alone (no whirl, NaN shaft view)."""
    modes = solve_form(rotors, rpm, omega, "stationary", cutoff_hz, margin, device, enrich, vectors)
    return typing.cast(StationaryModes, modes)


def solve_form(
    rotors: Rotors,
    rpm=None,
    omega=None,
    form: str = "auto",
    cutoff_hz: float | str | None = "auto",
    margin: float = 2.0,
    device="cpu",
    enrich: bool = True,
    vectors: bool = True,
) -> SolvedModes:
    """`solve` (form 'complex'), `stationary_modes` ('stationary') or, for 'auto', the stationary
    form where a bearing is anisotropic and the complex one otherwise."""
    batch = _batch(rotors, device)
    om = checked_speeds(batch, rpm, omega)  # before any work
    options = SolveOptions.checked(batch, form, cutoff_hz, margin, enrich, vectors)
    return solve_workspace(workspace_of(rotors, batch), om, options)


def resolve(modes: SolvedModes, rpm, vectors: bool = True) -> SolvedModes:
    """The rotors of `modes` solved again at speeds rpm (rev/min) exactly as they were: their
    workspace (system, reduction), their options and form; vectors=False: eigenvalues alone."""
    om = checked_speeds(modes.system.batch, rpm)
    return solve_workspace(modes.workspace, om, replace(modes.options, vectors=bool(vectors)))
