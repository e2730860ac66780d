"""How each critical speed moves with a rotor number: the implicit function theorem on
g(rpm, p) = |f_branch(rpm, p)| - order rpm / 60 = 0 at the critical speed rpm*,

    d rpm* / d p = - (d g / d p) / (d g / d rpm),

with d f / d p and d f / d rpm of the branch's mode at rpm* from `sensitivities` (the eigenvalue
derivative of eq. (17) in the design number and in the speed).  A critical speed whose mode is
near-degenerate there, or whose branch runs along its line (d g / d rpm = 0), gets NaN and the
reason.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from ..model import Rotor
from ..model.design_numbers import expand_paths
from ..units import HZ_PER_RPM
from .campbell import campbell
from .critical_speeds import CriticalSpeed
from .sensitivities import sensitivities_of


@dataclass
class CriticalSpeedSensitivity:
    """d rpm* / d p of one critical speed for every path (P,), and its normalised form."""

    critical: CriticalSpeed
    paths: list[str]
    values: np.ndarray  # (P,)
    drpm_dp: np.ndarray  # (P,) rpm per unit of p
    reason: str | None

    @property
    def normalized(self) -> np.ndarray:
        """(p / rpm*) d rpm* / d p: the relative change of the critical speed per relative change of p."""
        return self.values * self.drpm_dp / self.critical.rpm


def critical_speed_sensitivities(
    rotor: Rotor,
    paths: Sequence[str],
    rpm,
    orders: Iterable[float] = (1.0,),
    window_hz: float | None = None,
    cutoff_hz="auto",
    margin: float = 2.0,
    enrich: bool = True,
) -> list[CriticalSpeedSensitivity]:
    """The critical speeds of `rotor` on the sweep `rpm` (rev/min) for the excitation `orders`
    (Campbell.critical_speeds), each with d rpm* / d p for every path."""
    options = {"cutoff_hz": cutoff_hz, "margin": margin, "enrich": enrich}
    sweep = campbell(rotor, rpm, **options)  # stationary where a bearing is anisotropic
    criticals = sweep.critical_speeds(orders, window_hz)
    if not criticals:
        return []
    at = [c.rpm for c in criticals]
    # the branch's mode at its critical speed: the signed frequency nearest order x rpm / 60
    paths = expand_paths(rotor, paths)
    modes = sweep.resolve(np.array(at))  # the sweep's workspace, options and form, reused
    # as the sweep follows branches: the signed frequency (complex form), or |f| (stationary form,
    # whose orbit may change its whirl along a branch)
    probe = modes.tracking_hz[0].cpu().numpy()  # (C, m)
    signed = modes.form.name == "complex"
    target = np.array([(-1.0 if signed and c.whirl == "backward" else 1.0) * c.frequency_hz for c in criticals])
    index = np.abs(probe - target[:, None]).argmin(-1)
    found = sensitivities_of(rotor, modes, paths, index=index[None, :, None])  # each speed's branch mode
    out = []
    for i, c in enumerate(criticals):
        sign = np.sign(found.shaft_view_hz[i, 0])
        dg_dp = sign * found.df_dp[i, 0]
        dg_drpm = sign * found.df_drpm[i, 0] - c.order * HZ_PER_RPM
        reason = found.reasons[i][0]
        if reason is None and not abs(dg_drpm) > 1e-9 * c.order * HZ_PER_RPM:
            reason = "the branch runs along its excitation line here: no isolated crossing"
        drpm = np.full(len(found.paths), np.nan) if reason else -dg_dp / dg_drpm
        out.append(CriticalSpeedSensitivity(c, found.paths, found.values, drpm, reason))
    return out
