"""One solve: eq. (17) at every speed, for one rotor or a batch, by torch.linalg.eig.

Layout: state_space.py (the first-order form, the full solve), reduction.py (the modal
reduction, the default on the default basis), screen.py (checks before and around the
eigensolver), threads.py (the thread policy of every LAPACK call), solver.py (`solve`).
"""

from .reduction import ModalReduction, undamped_frequencies_hz
from .screen import MAX_SPIN_STRAIN, check_spin_strain
from .solver import solve
from .state_space import StateSpace, speeds_rad_s
from .threads import eig, one_thread, solve_each

__all__ = [
    "MAX_SPIN_STRAIN",
    "ModalReduction",
    "StateSpace",
    "check_spin_strain",
    "eig",
    "one_thread",
    "solve",
    "solve_each",
    "speeds_rad_s",
    "undamped_frequencies_hz",
]
