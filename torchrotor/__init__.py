"""torchrotor: coupled shaft/disk natural frequencies of spinning rotors, batched in PyTorch.

import torchrotor as tr
rotor = tr.Rotor.from_toml("data/turbine_generator.toml")
modes = tr.solve(rotor, rpm=[0, 1500, 3000])
modes.lowest(10, "forward").shaft_view_hz      # (1, 3, 10) Hz
"""

__version__ = "0.1.0"  # the one version source (pyproject.toml reads it)


from .assembly import SystemMatrices, assemble
from .batch import RotorBatch
from .model import PAPER_BASIS, Basis, Bearing, Disk, Material, Rotor, Section
from .modes import Modes
from .solve import solve
from .validation import RotorValidationError

__all__ = [
    "Rotor",
    "PAPER_BASIS",
    "Material",
    "Section",
    "Disk",
    "Bearing",
    "Basis",
    "RotorValidationError",
    "RotorBatch",
    "SystemMatrices",
    "assemble",
    "solve",
    "Modes",
]
