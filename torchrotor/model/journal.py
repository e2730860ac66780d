"""A plain cylindrical journal bearing as the rotor file gives it (`[bearings.journal]`): its
geometry, its lubricant and the film model.  Its coefficients follow from its static load and
the speed (substructures/journal.py; the rotor's joint equilibrium, analyses/journals.py).

All quantities are SI: m, Pa s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..units import rad_s_to_hz
from ..validation import RotorValidationError, integer, positive_field

#: the film models: the short-bearing closed form, or Reynolds' equation solved on a grid
JOURNAL_MODELS = ("short", "finite")
#: the cavitation conditions of the finite model (substructures/reynolds.py)
JOURNAL_CAVITATION = ("reynolds", "half_sommerfeld")


@dataclass(frozen=True)
class Journal:
    """A plain cylindrical journal bearing: all lengths finite and positive, the clearance below
    the radius; `model` "short" (Ocvirk's closed form) or "finite" (Reynolds' equation on an
    n_theta x n_z grid with `cavitation` "reynolds" (Swift-Stieber) or "half_sommerfeld")."""

    diameter: float  #: m, journal diameter D
    length: float  #: m, axial length L
    radial_clearance: float  #: m, c = bore radius - journal radius
    viscosity: float  #: Pa s, dynamic viscosity mu of the lubricant
    model: str = "short"
    n_theta: int = 60  #: circumferential grid of the finite model
    n_z: int = 20  #: axial grid of the finite model (half the bearing, by symmetry)
    cavitation: str = "reynolds"

    def __post_init__(self) -> None:
        for name in ("diameter", "length", "radial_clearance", "viscosity"):
            positive_field(self, name)
        if self.radial_clearance >= self.radius:
            raise RotorValidationError(
                "radial_clearance",
                self.radial_clearance,
                f"must be less than the journal's radius {self.radius:g} m (diameter / 2)",
            )
        for name, choices in (("model", JOURNAL_MODELS), ("cavitation", JOURNAL_CAVITATION)):
            if getattr(self, name) not in choices:
                raise RotorValidationError(name, getattr(self, name), f"must be one of {', '.join(choices)}")
        for name, least in (("n_theta", 8), ("n_z", 2)):
            try:
                integer(getattr(self, name), name, minimum=least)
            except (TypeError, ValueError) as err:
                raise RotorValidationError(name, getattr(self, name), f"must be an integer >= {least}") from err

    @property
    def radius(self) -> float:
        """R = D / 2, m."""
        return self.diameter / 2

    @property
    def slenderness(self) -> float:
        """L / D."""
        return self.length / self.diameter

    def sommerfeld_number(self, load_n: float, speed_rad_s: float) -> float:
        """S = mu N L D / W (R / c)^2, N in rev/s (inf for no load)."""
        top = self.viscosity * rad_s_to_hz(speed_rad_s) * self.length * self.diameter
        return math.inf if load_n == 0 else top * (self.radius / self.radial_clearance) ** 2 / load_n
