"""The per-geometry workspace of a solve: what every solve of one assembled eq. (17) shares,
made on first use and kept here (not on the frozen SystemMatrices): the screened matrices, the
full problem's state space, the modal reductions by their options, and the error estimate's
hierarchy blocks.  A solve makes one and hands it on with its modes (`modes.workspace`), so
that whatever solves the same rotors again (a sweep's chunks, a critical speed's root search, a
sensitivity, an error estimate) reuses what was already built."""

from __future__ import annotations

from ..assembly import MATRIX_FIELDS, SystemMatrices
from ..modes.error_estimate import hierarchy_blocks
from .options import SolveOptions
from .reduction import ModalReduction
from .screen import screen_matrices
from .state_space import StateSpace
from .stationary_reduced import StationaryReduction
from .threads import one_thread


class Workspace:
    """What the solves of `system` share (module docstring)."""

    def __init__(self, system: SystemMatrices):
        self.system = system
        self._screened: tuple[SystemMatrices, tuple] | None = None
        self._state_space: StateSpace | None = None
        self._reductions: dict[tuple, ModalReduction] = {}
        self._stationary: dict[tuple, StationaryReduction] = {}
        self._hierarchy: list | None = None

    def screened(self) -> tuple[SystemMatrices, list]:
        """(system, reasons): eq. (17) with every member that cannot be solved replaced by a
        harmless placeholder (the system itself where every member is fine), and why (None where
        fine; a copy: a solve adds its own failures to it) (screen.screen_matrices)."""
        if self._screened is None:
            system, reasons = screen_matrices(self.system)
            self._screened = (system, tuple(reasons))
        return self._screened[0], list(self._screened[1])

    @property
    def screened_system(self) -> SystemMatrices:
        """The system with its screened matrices (itself where every member is fine)."""
        return self.screened()[0]

    def state_space(self) -> StateSpace:
        """The full problem's first-order form (its congruences made once)."""
        if self._state_space is None:
            system = self.screened_system
            M, C0, C1, K0, K1, K2 = (system.dense(f) for f in MATRIX_FIELDS)
            self._state_space = StateSpace(M, C0, C1, K0, K1, K2, tables=system.bearing_tables)
        return self._state_space

    def reduction(self, options: SolveOptions, reasons: list) -> ModalReduction:
        """The reduction `options` ask for, for the members that can be solved (reasons None),
        built once per (cutoff, margin, enrichment, failing members)."""
        ok = tuple(r is None for r in reasons)
        key = (options.cutoff_hz, options.margin, options.enrich, ok)
        if key not in self._reductions:
            # one OpenMP thread: the same bits whatever the caller's thread count (a Dask worker
            # has one, this process two)
            with one_thread():
                self._reductions[key] = ModalReduction(
                    self.screened_system, options.cutoff_hz, options.margin, enrich=options.enrich, members=ok
                )
        return self._reductions[key]

    def stationary_reduction(self, options: SolveOptions, reasons: list) -> StationaryReduction:
        """The stationary real form on the reduction `options` ask for (its projections made once)."""
        reduction = self.reduction(options, reasons)
        key = (options.cutoff_hz, options.margin, options.enrich, tuple(r is None for r in reasons))
        if key not in self._stationary:
            with one_thread():
                self._stationary[key] = StationaryReduction(self.screened_system, reduction)
        return self._stationary[key]

    def hierarchy_blocks(self) -> list:
        """The error estimate's blocks of the next basis of the hierarchy (modes/error_estimate.py)."""
        if self._hierarchy is None:
            self._hierarchy = hierarchy_blocks(self.system)
        return self._hierarchy
