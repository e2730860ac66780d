"""The rotor model as the user writes it: parts, basis settings, the rotor, its paths and file."""

from .basis_settings import (
    FAMILIES,
    MAX_CONVERGED_MODES,
    MAX_DISK_FUNCTIONS,
    MAX_ELEMENTS_PER_SPAN,
    MAX_SHAFT_FUNCTIONS,
    MIN_TOLERANCE,
    PAPER_BASIS,
    Basis,
)
from .checks import AXIAL_TOLERANCE, RADIUS_TOLERANCE
from .components import (
    MAX_BEARING_DAMPING,
    MAX_BEARING_STIFFNESS,
    Bearing,
    Disk,
    Material,
    Pedestal,
    PointMass,
    Section,
    annulus_area,
    annulus_second_moment,
    plate_mass,
    plate_polar_inertia,
)
from .journal import JOURNAL_MODELS, Journal
from .rotor import Layout, Rotor
from .stages import STAGE_CONSTANTS, Stage

__all__ = [
    "AXIAL_TOLERANCE",
    "FAMILIES",
    "JOURNAL_MODELS",
    "MAX_BEARING_DAMPING",
    "MAX_BEARING_STIFFNESS",
    "MAX_CONVERGED_MODES",
    "MAX_DISK_FUNCTIONS",
    "MAX_ELEMENTS_PER_SPAN",
    "MAX_SHAFT_FUNCTIONS",
    "MIN_TOLERANCE",
    "PAPER_BASIS",
    "RADIUS_TOLERANCE",
    "Basis",
    "Bearing",
    "Disk",
    "Journal",
    "Layout",
    "Material",
    "Pedestal",
    "PointMass",
    "Rotor",
    "STAGE_CONSTANTS",
    "Section",
    "Stage",
    "annulus_area",
    "annulus_second_moment",
    "plate_mass",
    "plate_polar_inertia",
]
