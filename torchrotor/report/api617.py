"""API 617's unbalance for the response analysis of one mode: its amount and its placement.

The amount per plane is four times the standard's U = 6350 W / N (g mm; W kg, N the maximum
continuous speed, rpm).  W is the static journal load the plane works against: a plane inside a
bearing span alone in it takes the span's two journal loads; two planes in one span each take
the load of the nearer journal; a plane outboard of the end bearing takes the overhung mass
(the rotor's mass beyond that bearing).  The journal loads are the static reactions under
standard gravity (analyses/static.py), whatever gravity the rotor file names.

Placement follows the mode's shape at its critical speed: the shaft's deflection, turned so that
its largest point is real, split into lobes where it changes sign.  One plane at the largest
lobe's crest (in phase); where a lobe of the other sign reaches half the largest (a second,
S-shaped mode), a second plane at its crest, 180 degrees out of phase (docs/report.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analyses.modal import solve_form
from ..analyses.response import Unbalance
from ..analyses.static import static
from ..model import Rotor

#: API 617's U = 6350 W / N, g mm (W kg, N rpm)
U_COEFFICIENT = 6350.0
#: the response analysis applies this many times U
U_MULTIPLE = 4.0
#: g, m/s^2: the journal loads' gravity
STANDARD_GRAVITY = 9.80665
#: a lobe of the other sign at least this fraction of the largest gets a plane of its own
SECOND_LOBE = 0.5
#: stations along the shaft where the shape is read
SHAPE_POINTS = 401


@dataclass(frozen=True)
class Plane:
    """One unbalance plane of API 617's response analysis."""

    x_m: float  #: m from the shaft's left end
    phase_deg: float  #: 0 or 180
    w_kg: float  #: the static load W it is sized for
    u_g_mm: float  #: 4 U = 4 x 6350 W / N, g mm

    @property
    def unbalance(self) -> Unbalance:
        return Unbalance(self.u_g_mm * 1e-6, phase_deg=self.phase_deg, position=self.x_m)  # g mm -> kg m

    def as_dict(self) -> dict:
        return dict(x_m=self.x_m, phase_deg=self.phase_deg, w_kg=self.w_kg, u_g_mm=self.u_g_mm)


def journal_loads_kg(rotor: Rotor) -> np.ndarray:
    """(n_bearings,) each bearing's static load under standard gravity, kg (the reaction's magnitude / g)."""
    reactions = static(rotor, gravity=(0.0, -STANDARD_GRAVITY)).reactions_n
    return np.linalg.norm(reactions, axis=1) / STANDARD_GRAVITY


def mass_beyond(rotor: Rotor, x: float, side: int) -> float:
    """The rotor's mass beyond x (side -1: left of it, +1: right), kg: shaft, disks and point masses."""

    def beyond(lo: float, hi: float) -> float:  # the length of [lo, hi] on that side of x
        return max(0.0, min(hi, x) - lo) if side < 0 else max(0.0, hi - max(lo, x))

    total = 0.0
    for s in rotor.sections:
        total += (s.material or rotor.material).density * s.area * beyond(s.start, s.end)
    for d in rotor.disks:
        if (d.position - x) * side > 0:
            total += d.mass(d.material or rotor.material)
    total += sum(m.mass for m in rotor.masses if (m.position - x) * side > 0)
    return total


def _crests(shape: np.ndarray) -> list[tuple[int, float]]:
    """(index, value) of each lobe's crest of a real shape, the lobes split where it changes sign."""
    out, start = [], 0
    sign = np.sign(shape)
    for i in range(1, shape.size + 1):
        if i == shape.size or (sign[i] != sign[start] and sign[i] != 0):
            k = start + int(np.argmax(np.abs(shape[start:i])))
            out.append((k, float(shape[k])))
            start = i
    return out


def mode_shape(rotor: Rotor, rpm: float, frequency_hz: float, x: np.ndarray) -> np.ndarray:
    """The real shape (P,) of the forward mode nearest frequency_hz at rpm, its largest point +1."""
    modes = solve_form(rotor, rpm=[rpm])
    hz = modes.shaft_view_hz[0, 0].cpu().numpy()
    forward = np.where(modes.whirl[0, 0].cpu().numpy() >= 0, np.abs(hz - frequency_hz), np.inf)
    u = modes.shaft_deflection(x)[0, 0, int(np.argmin(forward))].cpu().numpy()
    return np.real(u / u[np.argmax(np.abs(u))])


def placements(
    rotor: Rotor, rpm: float, frequency_hz: float, mcs_rpm: float, loads_kg: np.ndarray | None = None
) -> list[Plane]:
    """API 617's planes (module docstring) for the mode crossing 1X at rpm with frequency_hz;
    loads_kg: the rotor's `journal_loads_kg` if known (a static solve otherwise)."""
    x = np.linspace(0.0, rotor.length, SHAPE_POINTS)
    crests = sorted(_crests(mode_shape(rotor, rpm, frequency_hz, x)), key=lambda c: -abs(c[1]))
    chosen = [crests[0]]
    other = [c for c in crests[1:] if np.sign(c[1]) != np.sign(crests[0][1])]
    if other and abs(other[0][1]) >= SECOND_LOBE * abs(crests[0][1]):
        chosen.append(other[0])
    xs = [float(x[i]) for i, _ in chosen]
    loads = journal_loads_kg(rotor) if loads_kg is None else np.asarray(loads_kg, dtype=float)
    at = np.array([b.position for b in rotor.bearings], dtype=float)
    order = np.argsort(at)
    at, loads = at[order], loads[order]
    planes = []
    for xp, (_, value) in zip(xs, chosen):
        if len(at) < 2:  # no span: the rotor's mass shared among the planes
            w = mass_beyond(rotor, 0.0, 1) / len(xs)
        elif xp < at[0] or xp > at[-1]:  # overhung: the mass beyond the end bearing
            w = mass_beyond(rotor, at[0] if xp < at[0] else at[-1], -1 if xp < at[0] else 1)
        else:
            i = min(int(np.searchsorted(at, xp, side="right")) - 1, len(at) - 2)
            shared = sum(at[i] <= other_x <= at[i + 1] for other_x in xs) > 1
            w = (
                float(loads[i] + loads[i + 1])
                if not shared
                else float(loads[i if xp - at[i] <= at[i + 1] - xp else i + 1])
            )
        phase = 0.0 if np.sign(value) == np.sign(chosen[0][1]) else 180.0
        planes.append(Plane(xp, phase, float(w), U_MULTIPLE * U_COEFFICIENT * float(w) / mcs_rpm))
    return planes
