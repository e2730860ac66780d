"""The solve engine: eq. (17) at every speed, for a batch, by torch.linalg.eig.

Layout: options.py (SolveOptions, checked once), workspace.py (what the solves of one geometry
share), state_space.py (the first-order form, the full solve), reduction.py (the modal
reduction, the default on the default basis), stationary.py (the stationary real form of any
supports), screen.py (checks before and around the eigensolver), threads.py (the thread policy
of every LAPACK call), solver.py (one solve per form, SOLVERS).  The front door that checks a
user's input and picks the mesh is analyses/modal.py (`torchrotor.solve`).
"""

from .options import FORMS, SolveOptions
from .reduction import ModalReduction, undamped_frequencies_hz
from .screen import MAX_SPIN_STRAIN, check_spin_strain
from .solver import SOLVERS, solve_workspace
from .state_space import StateSpace
from .threads import eig, one_thread, solve_each
from .workspace import Workspace

__all__ = [
    "FORMS",
    "MAX_SPIN_STRAIN",
    "SOLVERS",
    "ModalReduction",
    "SolveOptions",
    "StateSpace",
    "Workspace",
    "check_spin_strain",
    "eig",
    "one_thread",
    "solve_each",
    "solve_workspace",
    "undamped_frequencies_hz",
]
