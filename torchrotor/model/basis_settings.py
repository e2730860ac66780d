"""The [basis] table: which admissible functions represent the shaft and the disks, and how
converged they must be (docs/local-basis.md)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..validation import (
    RotorValidationError,
    integer_field,
    is_integer,
    is_number,
    number_field,
    positive_field,
    to_float,
    to_int,
)

FAMILIES = ("paper", "local")
MAX_SHAFT_FUNCTIONS = 400
MAX_DISK_FUNCTIONS = 40
MAX_ELEMENTS_PER_SPAN = 64
MIN_TOLERANCE = 1e-10
MAX_CONVERGED_MODES = 400


@dataclass(frozen=True)
class Basis:
    """The shaft and disk admissible functions, and how converged they must be.

    family = "local" (default): piecewise polynomials on a mesh with knots at every section
    change, disk, bearing and `extra_knots` (docs/local-basis.md).  With `elements_per_span` and
    `disk` unset (None) both are chosen for the rotor so that its `modes` lowest modes (or every
    mode up to `max_frequency_hz`) are within `tolerance` (relative) of the continuum model; each
    mode's error estimate is `Modes.error_estimate()`.  family = "paper": the paper's free-free beam
    functions and cosines (section 4.1), NS1 = `bending`, NS2 = `shear`, ND = `disk` (2 if unset),
    for reproducing its tables; it converges only like 1/NS1 on a stepped shaft.
    """

    bending: int = 26  #: NS1 >= 1, shaft bending functions (paper family)
    shear: int = 10  #: NS2 >= 0, shaft shearing functions (paper family)
    disk: int | None = None  #: ND >= 0 transverse functions per disk (0 = rigid disks); None: chosen
    family: str = "local"  #: "local" (piecewise polynomials, converged) or "paper" (free-free beam + cosines)
    #: local family: elements between knots, one number for every span or one per span; None: chosen
    elements_per_span: int | tuple[int, ...] | None = None
    tolerance: float = 1e-4  #: relative error the chosen local basis aims at, in (0, 1)
    modes: int = 20  #: how many of the lowest modes the chosen basis converges
    max_frequency_hz: float | None = None  #: converge every mode up to this frequency instead
    #: local family: knots besides the section boundaries, disks and bearings, m from the left end
    #: (where a load acts: `unbalance_response` adds its unbalances' positions); None: none
    extra_knots: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        # upper bounds: far past convergence, well inside memory and the plate-mode root scan
        integer_field(self, "bending", 1, MAX_SHAFT_FUNCTIONS)
        integer_field(self, "shear", 0, MAX_SHAFT_FUNCTIONS)
        if self.disk is not None:
            integer_field(self, "disk", 0, MAX_DISK_FUNCTIONS)
        if not isinstance(self.family, str) or self.family not in FAMILIES:
            raise RotorValidationError("family", self.family, f"must be one of: {', '.join(FAMILIES)}")
        counts: Any = self.elements_per_span
        if getattr(counts, "ndim", None) == 1:  # a numpy array or torch tensor
            counts = list(counts)
        if isinstance(counts, (list, tuple)):
            if not counts:
                raise RotorValidationError("elements_per_span", counts, "must name at least one span")
            for i, n in enumerate(counts):
                if not is_integer(n) or not 1 <= to_int(n) <= MAX_ELEMENTS_PER_SPAN:
                    raise RotorValidationError(
                        f"elements_per_span[{i}]", n, f"must be an integer from 1 to {MAX_ELEMENTS_PER_SPAN}"
                    )
            object.__setattr__(self, "elements_per_span", tuple(to_int(n) for n in counts))
        elif counts is not None:
            integer_field(self, "elements_per_span", 1, MAX_ELEMENTS_PER_SPAN)
        tol = number_field(self, "tolerance")
        if not 0 < tol < 1:
            raise RotorValidationError("tolerance", tol, "must lie in (0, 1) (a relative error, e.g. 1e-4)")
        if tol < MIN_TOLERANCE:
            raise RotorValidationError("tolerance", tol, f"must be at least {MIN_TOLERANCE:g} (float64 round-off)")
        integer_field(self, "modes", 1, MAX_CONVERGED_MODES)
        if self.max_frequency_hz is not None:
            positive_field(self, "max_frequency_hz")
        knots: Any = self.extra_knots
        if knots is not None:
            if isinstance(knots, (str, bytes)) or not hasattr(knots, "__iter__"):
                raise RotorValidationError("extra_knots", knots, "must be a list of positions along the shaft, m")
            for i, x in enumerate(knots):
                if not is_number(x) or not math.isfinite(to_float(x)):
                    raise RotorValidationError(f"extra_knots[{i}]", x, "must be a finite position along the shaft, m")
            # sorted and unique, so that equal sets of knots are equal settings; () is no knots
            object.__setattr__(self, "extra_knots", tuple(sorted({to_float(x) for x in knots})) or None)

    @property
    def n_disk_modes(self) -> int:
        """ND: `disk`, or the count chosen for the tolerance (2, the paper's, for the paper family)."""
        if self.disk is not None:
            return self.disk
        if self.family == "paper":
            return 2
        # the clamped-free modes converge like ND^-4 against the coupling moment: 5 for 1e-4
        return min(MAX_DISK_FUNCTIONS, math.ceil(2 + 3 * (1e-4 / self.tolerance) ** 0.25))

    @property
    def chosen(self) -> bool:
        """True if the mesh is chosen for the tolerance (local family, elements_per_span unset)."""
        return self.family == "local" and self.elements_per_span is None


#: The paper's basis (section 4.1, Tables 1-3): what `torchrotor tables` and the paper tests use.
PAPER_BASIS = {"family": "paper", "bending": 26, "shear": 10, "disk": 2}
