"""The lateral analysis a report delivers, computed once: the model, the Campbell diagram and its
critical speeds with API 684's margins, API 617's unbalance response for each mode in or near
the operating range, the undamped critical speed map, the bearing loads and API 617's Level I
stability.  `LateralReport.content` is plain data (what `--json` writes and the page shows);
`write` draws the figures and the page (report/html.py)."""

from __future__ import annotations

import datetime
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..analyses.campbell import Campbell, campbell
from ..analyses.journals import resolved
from ..analyses.modal import solve_form
from ..analyses.response import UnbalanceResponse, unbalance_response
from ..analyses.stability import Level1Stability, level1_stability
from ..analyses.static import StaticDeflection, static
from ..analyses.ucs import CriticalSpeedMap, critical_speed_map
from ..arguments import json_safe
from ..model import Rotor
from ..progress import Progress
from ..reports.modes_table import basis_summary
from ..validation import floats
from ..version import __version__
from .api617 import journal_loads_kg, mass_beyond, placements

#: the sweeps reach this many times the top of the operating range (API 617 looks to 125 % of trip speed)
SWEEP_ABOVE = 1.25
CAMPBELL_SPEEDS = 31
#: each mode's response is solved at this many speeds over RESPONSE_BAND around its critical speed
RESPONSE_SPEEDS = 121
RESPONSE_BAND = 0.3
#: a response peak belongs to a mode's critical speed within this fraction of it
PEAK_WINDOW = 0.15
#: the model's basis is judged by the error estimate of this many lowest modes at the top speed
LISTED_MODES = 15
#: the bearing coefficients in the model's table: RAW's order (model/speed_tables.py)
COEFFICIENTS = ("k_xx", "k_xy", "c_xx", "c_xy", "k_yy", "k_yx", "c_yy", "c_yx")


@dataclass
class ModeResponse:
    """API 617's unbalance response for one mode: its planes, the response and the mode's peak."""

    critical: dict  #: the critical speed's row (campbell)
    planes: list  #: report.api617.Plane
    response: UnbalanceResponse
    peak: dict | None  #: the largest peak near the critical (peak_rows' row with its margin), None: none found


@dataclass
class LateralReport:
    rotor: Rotor
    operating_rpm: tuple[float, float]
    campbell: Campbell
    modes: list[ModeResponse]
    ucs: CriticalSpeedMap
    loads: StaticDeflection
    stability: Level1Stability | None
    content: dict = field(default_factory=dict)

    def to_json(self) -> str:
        return json.dumps(json_safe(self.content), indent=1, allow_nan=False)

    def write(self, out_dir, format: str = "png") -> list[Path]:
        """report.html (self-contained: its figures embedded), each figure as its own file, and
        report.json; returns their paths.  format: 'png' or 'svg' (what a page shows)."""
        from .html import write_report

        if format not in ("png", "svg"):
            raise ValueError(f"format = {format!r}: the page embeds its figures as 'png' or 'svg'")

        return write_report(self, Path(out_dir), format)


def _model(rotor: Rotor, rpm: float) -> dict:
    """The parts and their numbers; each bearing's eight coefficients at rpm."""
    solved = solve_form(rotor, rpm=[rpm])
    listed = min(LISTED_MODES, solved.n_modes)
    modes = solved.lowest(listed)  # by frequency, either whirl (an anisotropic rotor's are mostly mixed)
    estimate = float(modes.error_estimate()[0, 0].max())
    basis = basis_summary(modes, estimate)  # type: ignore[arg-type]
    bearings = []
    for i, b in enumerate(rotor.bearings):
        raw = b.table().raw(np.array([rpm]))[:, 0]
        row = {"bearing": i, "x_m": float(b.position), "tabulated": b.tabulated}
        row.update({name: float(v) for name, v in zip(COEFFICIENTS, raw)})
        bearings.append(row)
    return {
        "length_m": float(rotor.length),
        "mass_kg": mass_beyond(rotor, 0.0, 1),
        "sections": [
            dict(start_m=s.start, end_m=s.end, outer_diameter_m=2 * s.outer_radius, inner_diameter_m=2 * s.inner_radius)
            for s in rotor.sections
        ],
        "disks": [
            dict(
                disk=i,
                x_m=float(d.position),
                rim_diameter_m=2 * d.rim_radius,
                thickness_m=d.thickness,
                mass_kg=d.mass(d.material or rotor.material),
                model="rigid" if d.rigid or rotor.basis.disk == 0 else "elastic",
            )
            for i, d in enumerate(rotor.disks)
        ],
        "masses": [dict(x_m=m.position, mass_kg=m.mass) for m in rotor.masses],
        "bearings": bearings,
        "coefficients_rpm": rpm,
        "basis": basis,
        "error_estimate": estimate,
        "estimated_modes": listed,
        "form": modes.form.name,
    }


def response_speeds(critical_rpm: float, top_rpm: float) -> np.ndarray:
    """The speeds (rpm) of a mode's unbalance response: RESPONSE_BAND either side of its critical
    speed, within the sweep (its resonance and half-power band; a response over the whole range
    finds every other mode's peaks too, which on an anisotropic rotor costs minutes)."""
    lo = max(0.0, (1 - RESPONSE_BAND) * critical_rpm)
    return np.linspace(lo, min(top_rpm, (1 + RESPONSE_BAND) * critical_rpm), RESPONSE_SPEEDS)


def _mode_peak(resp: UnbalanceResponse, rpm: float, operating_rpm) -> dict | None:
    rows = [
        r
        for r in resp.peak_table(operating_rpm)
        if abs(r["rpm"] - rpm) <= PEAK_WINDOW * rpm and math.isfinite(r["amplitude_m"])
    ]
    return max(rows, key=lambda r: r["amplitude_m"]) if rows else None


def lateral_report(
    rotor: Rotor, operating_rpm, stability_at=None, qa_n_per_m: float | None = None, progress: bool = True
) -> LateralReport:
    """Everything the report holds, for `rotor` over `operating_rpm` (min, max rev/min; the
    maximum continuous speed is max).  Level I stability at max: at the stages (or `stability_at`,
    m) with the stages' Q_A (or `qa_n_per_m`); where neither exists the report says so."""
    if not isinstance(rotor, Rotor):
        raise ValueError(f"rotor = {rotor!r}: give one torchrotor.Rotor")
    bounds = floats(operating_rpm, "operating_rpm")
    if len(bounds) != 2 or not (0 < bounds[0] <= bounds[1] and math.isfinite(bounds[1])):
        raise ValueError(f"operating_rpm = {operating_rpm!r}: must be (min, max) rpm, 0 < min <= max, finite")
    lo, hi = bounds
    top = SWEEP_ABOVE * hi
    rotor = resolved(rotor)
    model = _model(rotor, hi)
    c = campbell(rotor, rpm=np.linspace(0.0, top, CAMPBELL_SPEEDS), progress=progress)
    criticals = c.critical_speed_table(operating_rpm=(lo, hi))
    for row in criticals:
        row["counted"] = row["whirl"] != "backward"  # unbalance drives forward whirl
    excited = [row for row in criticals if row["counted"] and row["order"] == 1.0]  # forward whirl at 1X
    journal_loads = journal_loads_kg(rotor)  # once: every mode's planes are sized from them
    modes = []
    with Progress(len(excited) + 3, "report", "analysis", enabled=progress) as bar:
        for row in excited:
            planes = placements(rotor, row["rpm"], row["frequency_hz"], hi, journal_loads)
            resp = unbalance_response(rotor, [p.unbalance for p in planes], response_speeds(row["rpm"], top))
            modes.append(ModeResponse(row, planes, resp, _mode_peak(resp, row["rpm"], (lo, hi))))
            bar.update(1)
        ucs = critical_speed_map(rotor, operating_rpm=(lo, hi))
        bar.update(1)
        loads = static(rotor)
        bar.update(1)
        try:
            stability: Level1Stability | None = level1_stability(rotor, hi, at=stability_at, qa_n_per_m=qa_n_per_m)
            stability_content = stability.to_dict()  # type: ignore[union-attr]
        except ValueError as err:
            stability, stability_content = None, {"not_run": str(err)}
        bar.update(1)
    report = LateralReport(rotor, (lo, hi), c, modes, ucs, loads, stability)
    report.content = _content(report, model, criticals, stability_content, journal_loads)
    return report


def _content(report: LateralReport, model: dict, criticals: list[dict], stability: dict, loads: np.ndarray) -> dict:
    lo, hi = report.operating_rpm
    responses = [
        {
            "branch": m.critical["branch"],
            "critical_rpm": m.critical["rpm"],
            "planes": [p.as_dict() for p in m.planes],
            "peak": m.peak,
        }
        for m in report.modes
    ]
    verdicts = {
        "critical_speed_margins": all(r["ok"] for r in criticals if r["counted"]),
        "response_margins": all(m["peak"] is None or m["peak"]["ok"] is not False for m in responses),
        "level1_stability": stability.get("passes"),
    }
    return {
        "title": f"Lateral analysis: {report.rotor.name or 'rotor'}",
        "rotor": report.rotor.name,
        "generated": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "torchrotor": __version__,
        "operating_rpm": [lo, hi],
        "maximum_continuous_rpm": hi,
        "sweep_rpm": [0.0, SWEEP_ABOVE * hi],
        "model": model,
        "critical_speeds": criticals,
        "unbalance_response": responses,
        "ucs": {
            "rows": report.ucs.rows(),
            "actual": [dict(stiffness_n_per_m=k, rpm=r) for k, r in report.ucs.actual()],
        },
        "bearing_loads": [
            dict(
                bearing=i,
                x_m=float(x),
                fx_n=float(f[0]),
                fy_n=float(f[1]),
                load_n=float(np.hypot(*f)),
                load_kg=float(w),
            )
            for i, (x, f, w) in enumerate(zip(report.loads.bearing_x_m, report.loads.reactions_n, loads))
        ],
        "level1_stability": stability,
        "verdicts": verdicts,
    }
