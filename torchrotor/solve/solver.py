"""The solve itself: eq. (17) at every speed in the form the options name, each form one entry
of SOLVERS (torchdiffeq's registry: the variant is picked once, then one function is called).
Inputs are checked before they get here (analyses/modal.py, the front door); speeds are (B, S)
rad/s."""

from __future__ import annotations

from collections.abc import Callable

import torch

from ..modes.base import SolvedModes
from ..modes.complex import Modes
from ..modes.stationary import StationaryModes
from .options import SolveOptions
from .screen import solve_members
from .stationary import solve_stationary
from .workspace import Workspace


def solve_complex(workspace: Workspace, omega: torch.Tensor, options: SolveOptions) -> Modes:
    """Eq. (17)'s complex form: the full state space, or its modal reduction (options.cutoff_hz)."""
    reasons = workspace.screened()[1]
    if options.reduced:
        reduction = workspace.reduction(options, reasons)
        lam, Z, reasons = reduction.solve(omega, reasons, options.vectors)
    else:
        reduction = None
        lam, Z, reasons = solve_members(workspace.state_space(), omega, reasons, options.vectors)
    return Modes.from_eig(lam, Z, omega, workspace, options, reasons, reduction)


def solve_stationary_form(workspace: Workspace, omega: torch.Tensor, options: SolveOptions) -> StationaryModes:
    """The stationary real 2N form (any supports): the full problem, or on the complex form's
    modal reduction (options.cutoff_hz; solve/stationary_reduced.py)."""
    if options.reduced:
        reduction = workspace.stationary_reduction(options, workspace.screened()[1])
        lam, q, y = reduction.solve(omega, options.vectors)
        return StationaryModes.from_eig(lam, q, omega, workspace, options, reduction=reduction, reduced=y)
    lam, q = solve_stationary(workspace.system, omega, vectors=options.vectors)
    return StationaryModes.from_eig(lam, q, omega, workspace, options)


#: form -> its solve
SOLVERS: dict[str, Callable[[Workspace, torch.Tensor, SolveOptions], SolvedModes]] = {
    "complex": solve_complex,
    "stationary": solve_stationary_form,
}


def solve_workspace(workspace: Workspace, omega: torch.Tensor, options: SolveOptions) -> SolvedModes:
    """The modes of the workspace's rotors at speeds omega (B, S) rad/s, as `options` say."""
    return SOLVERS[options.form](workspace, omega, options)
