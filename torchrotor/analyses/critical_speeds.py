"""Critical speeds and API 684 separation margins: what a crossing of a branch with an
excitation line is, how far it must sit from the operating range, and its table (CSV)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Generic, Protocol, TypeVar


class Resonance(Protocol):
    """What a separation margin needs of a resonance: its speed and its amplification factor
    (a CriticalSpeed from the eigen-solution, or a ResponsePeak from the unbalance response)."""

    rpm: float

    @property
    def amplification_factor(self) -> float: ...


R = TypeVar("R", bound=Resonance)


@dataclass
class CriticalSpeed:
    """A crossing of a tracked branch with an excitation line `order` x spin speed."""

    rpm: float
    order: float
    branch: str
    whirl: str
    mode_type: str
    frequency_hz: float
    damping_ratio: float

    @property
    def amplification_factor(self) -> float:
        """API 684's AF, approximated by 1 / (2 zeta) for a lightly damped mode."""
        return float("inf") if self.damping_ratio <= 0 else 1.0 / (2.0 * self.damping_ratio)


@dataclass
class Margin(Generic[R]):
    """API 684 separation margin of one critical speed from an operating range."""

    critical: R
    margin_percent: float  # distance to the operating range, % of the nearer limit (0 inside)
    required_percent: float  # API 684 separation margin for this AF (0 if AF < 2.5)
    inside_range: bool

    @property
    def ok(self) -> bool:
        """Acceptable: critically damped (AF < 2.5), or outside the range by the required margin."""
        return self.critical.amplification_factor < 2.5 or (
            not self.inside_range and self.margin_percent >= self.required_percent
        )


def api684_margin(critical: R, lo: float, hi: float) -> Margin[R]:
    """The separation margin of `critical` from the operating range [lo, hi] rpm, and API 684's
    requirement: below the range (N_min - N_c)/N_min, above it (N_c - N_max)/N_max (%); required
    for AF >= 2.5: 17 (1 - 1/(AF - 1.5)) % below, 10 + 17 (1 - 1/(AF - 1.5)) % above."""
    below, above = required_separation_percent(critical.amplification_factor)
    if critical.rpm < lo:
        return Margin(critical, 100 * (lo - critical.rpm) / lo, below, False)
    if critical.rpm > hi:
        return Margin(critical, 100 * (critical.rpm - hi) / hi, above, False)
    return Margin(critical, 0.0, below, True)


def required_separation_percent(amplification_factor: float) -> tuple[float, float]:
    """API 684's required separation margin (%) below and above the operating range for a
    critical speed of this AF: none below AF 2.5, else 17 (1 - 1/(AF - 1.5)) below and 10 more above."""
    if amplification_factor < 2.5:
        return 0.0, 0.0
    base = 17.0 * (1 - 1 / (amplification_factor - 1.5))
    return base, 10.0 + base
