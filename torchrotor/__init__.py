"""torchrotor: coupled shaft/disk natural frequencies of spinning rotors, batched in PyTorch.

    import torchrotor as tr
    rotor = tr.Rotor.from_toml("data/turbine_generator.toml")
    modes = tr.solve(rotor, rpm=[0, 1500, 3000])
    modes.lowest(10, "forward").shaft_view_hz      # (1, 3, 10) Hz
    tr.campbell(rotor, rpm=range(0, 3001, 100)).critical_speeds()

The public API is this module's __all__ (docs/api.md).
"""

from .analyses.campbell import Campbell, campbell
from .analyses.compare import compare_rigid_flexible
from .analyses.critical_sensitivities import CriticalSpeedSensitivity, critical_speed_sensitivities
from .analyses.discretise import discretise
from .analyses.frequency_response import FrequencyResponse, frequency_response
from .analyses.journals import resolve_journals
from .analyses.modal import solve, stationary_modes
from .analyses.response import Unbalance, UnbalanceResponse, unbalance_response
from .analyses.run_up import RunUp, RunUpTrace, run_up
from .analyses.sensitivities import Sensitivities, sensitivities
from .analyses.stability import Level1Stability, level1_stability
from .analyses.static import StaticDeflection, static
from .analyses.tune import TuneResult, tune
from .analyses.ucs import CriticalSpeedMap, critical_speed_map
from .assembly import SystemMatrices, assemble
from .batch import RotorBatch
from .model import PAPER_BASIS, Basis, Bearing, Disk, Journal, Material, Pedestal, PointMass, Rotor, Section, Stage
from .modes.complex import Modes
from .modes.stationary import StationaryModes
from .modes.types import MODE_TYPES, mode_types
from .report import LateralReport, lateral_report
from .validation import RotorValidationError
from .version import __version__ as __version__  # re-exported: the one version source is version.py

#: dataset names, imported on first use: they need pyarrow (the [datasets] extra)
_DATASETS = ("DesignSpace", "generate", "dataset_info", "read_dataset")


def __getattr__(name: str):
    if name in _DATASETS:
        try:
            from . import dataset
        except ImportError as err:  # the core install has no pyarrow
            raise ImportError(
                f"torchrotor.{name} needs the datasets extra: pip install 'torchrotor[datasets]' ({err})"
            ) from None
        return getattr(dataset, "info" if name == "dataset_info" else name)
    raise AttributeError(f"module 'torchrotor' has no attribute {name!r}")


__all__ = [
    "MODE_TYPES",
    "PAPER_BASIS",
    "Basis",
    "Bearing",
    "Campbell",
    "CriticalSpeedMap",
    "CriticalSpeedSensitivity",
    "DesignSpace",
    "Disk",
    "FrequencyResponse",
    "Journal",
    "LateralReport",
    "Level1Stability",
    "Material",
    "Pedestal",
    "PointMass",
    "Modes",
    "Rotor",
    "RotorBatch",
    "RunUp",
    "RunUpTrace",
    "RotorValidationError",
    "Section",
    "Stage",
    "Sensitivities",
    "StaticDeflection",
    "StationaryModes",
    "SystemMatrices",
    "TuneResult",
    "Unbalance",
    "UnbalanceResponse",
    "assemble",
    "campbell",
    "compare_rigid_flexible",
    "critical_speed_map",
    "frequency_response",
    "critical_speed_sensitivities",
    "dataset_info",
    "discretise",
    "generate",
    "lateral_report",
    "level1_stability",
    "mode_types",
    "read_dataset",
    "resolve_journals",
    "run_up",
    "sensitivities",
    "solve",
    "static",
    "stationary_modes",
    "tune",
    "unbalance_response",
]
