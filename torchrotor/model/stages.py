"""The aerodynamic stages of a compressor or turbine (`[[stages]]`): what API 617's anticipated
cross-coupling Q_A is computed from (analyses/stability.py).  They add nothing to eq. (17).

All quantities are SI: m, W.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..validation import RotorValidationError, number_field, positive_field

#: API 617's constant per machine: B_c for centrifugal compressor impellers, B_t for turbine stages
STAGE_CONSTANTS = {"compressor": 3.0, "turbine": 1.5}


@dataclass(frozen=True)
class Stage:
    """One impeller or turbine stage at `position`: its rated power, its diameter (impeller or
    blade pitch diameter D) and width (the smaller of the impeller's discharge and the diffuser's
    width H_c, or the turbine's effective blade height H_t), and for a compressor the density
    ratio rho_d / rho_s of its discharge to its suction (1 for a turbine)."""

    position: float  #: m, within [0, shaft length]
    power: float  #: W, the stage's share of the rated power, > 0
    diameter: float  #: m, D_c or D_t, > 0
    width: float  #: m, H_c or H_t, > 0
    density_ratio: float = 1.0  #: rho_d / rho_s, > 0
    kind: str = "compressor"  #: "compressor" (B_c = 3) or "turbine" (B_t = 1.5)

    def __post_init__(self) -> None:
        number_field(self, "position")
        for name in ("power", "diameter", "width", "density_ratio"):
            positive_field(self, name)
        if self.kind not in STAGE_CONSTANTS:
            raise RotorValidationError("kind", self.kind, f"must be one of {', '.join(STAGE_CONSTANTS)}")
        if self.width >= self.diameter:
            raise RotorValidationError("width", self.width, f"must be less than the diameter {self.diameter:g} m")

    def anticipated_cross_coupling(self, speed_rad_s: float) -> float:
        """API 617's q_A of this stage at the rated speed, N/m: B (P / Omega) / (D H) (rho_d / rho_s),
        P / Omega the stage's torque (API writes it B C P / (D H N) with C = 9.55 in SI units)."""
        if not speed_rad_s > 0:
            raise ValueError(f"speed = {speed_rad_s!r} rad/s: the anticipated cross-coupling needs a rated speed > 0")
        torque = self.power / speed_rad_s
        return STAGE_CONSTANTS[self.kind] * torque / (self.diameter * self.width) * self.density_ratio
