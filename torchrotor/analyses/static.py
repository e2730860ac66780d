"""Gravity and bearing loads: the static deflection of the shaft and each bearing's reaction
(solve/static.py solves it; docs/static.md), with each journal bearing's equilibrium where the
rotor has them (analyses/journals.py: the shaft and the films solved together).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from ..assembly import SystemMatrices
from ..basis import deflection
from ..batch import RotorBatch
from ..model import AXIAL_TOLERANCE, Rotor
from ..reports.tables import write_csv
from ..solve.static import static_solve
from ..substructures.journal import JournalCoefficients
from ..validation import bounded, integer, real_values
from .discretise import as_batch, discretise, with_knots
from .journals import equilibrium, journals_of, stand_in

#: stations of the default deflection line, evenly spaced (plus every disk, bearing and load)
LINE_POINTS = 241


@dataclass(frozen=True)
class StaticDeflection:
    """The static deflection of one rotor under gravity and point loads.  Every (..., 2) array
    holds the x and y components (x: the real part of W = x + j y, y: the imaginary part)."""

    rotor_name: str
    rpm: float
    gravity_m_s2: np.ndarray  #: (2,) the acceleration of gravity a, m/s^2
    forces: tuple[tuple[float, float, float], ...]  #: the point loads (x m, F_x N, F_y N)
    x_m: np.ndarray  #: (P,) stations along the shaft, m
    deflection_m: np.ndarray  #: (P, 2) the shaft's total deflection v1 + v2 there, m
    slope_rad: np.ndarray  #: (P, 2) the cross-sections' rotation v1' (bending slope), rad
    bearing_x_m: np.ndarray  #: (n_bearings,) m
    bearing_deflection_m: np.ndarray  #: (n_bearings, 2) m
    reactions_n: np.ndarray  #: (n_bearings, 2) each bearing's force on the shaft, N
    disk_x_m: np.ndarray  #: (n_disks,) m
    disk_deflection_m: np.ndarray  #: (n_disks, 2) the shaft's deflection at each disk (its sag), m
    mass_kg: float  #: r^T M r: the rotor's whole mass (shaft and disks)
    total_load_n: np.ndarray  #: (2,) the weight vector plus the point loads, N
    #: each journal bearing's equilibrium (bearing index -> its film), where the rotor has them
    journals: dict[int, JournalCoefficients] = field(default_factory=dict)

    @property
    def weight_n(self) -> float:
        """|a| times the mass, N."""
        return float(np.linalg.norm(self.gravity_m_s2) * self.mass_kg)

    def max_deflection(self) -> tuple[float, float]:
        """(x m, |deflection| m) at the station of the largest deflection magnitude."""
        magnitude = np.linalg.norm(self.deflection_m, axis=1)
        i = int(np.argmax(magnitude))
        return float(self.x_m[i]), float(magnitude[i])

    def rows(self) -> list[dict]:
        """One dict per station: x_m, deflection_x_m, deflection_y_m, slope_x_rad, slope_y_rad."""
        return [
            dict(
                x_m=float(x),
                deflection_x_m=float(d[0]),
                deflection_y_m=float(d[1]),
                slope_x_rad=float(s[0]),
                slope_y_rad=float(s[1]),
            )
            for x, d, s in zip(self.x_m, self.deflection_m, self.slope_rad)
        ]

    def reaction_rows(self) -> list[dict]:
        """One dict per bearing: bearing (0-based), x_m, reaction_x_n, reaction_y_n, deflection_x_m, deflection_y_m."""
        return [
            dict(
                bearing=i,
                x_m=float(x),
                reaction_x_n=float(r[0]),
                reaction_y_n=float(r[1]),
                deflection_x_m=float(u[0]),
                deflection_y_m=float(u[1]),
            )
            for i, (x, r, u) in enumerate(zip(self.bearing_x_m, self.reactions_n, self.bearing_deflection_m))
        ]

    def journal_rows(self) -> list[dict]:
        """One dict per journal bearing: bearing, x_m, load_n, eccentricity_ratio, attitude_angle_deg,
        min_film_thickness_m, sommerfeld_number, then k_xx ... k_yy (N/m), c_xx ... c_yy (N s/m)."""
        return [
            dict(
                bearing=b,
                x_m=float(self.bearing_x_m[b]),
                load_n=f.load_n,
                eccentricity_ratio=f.eccentricity_ratio,
                attitude_angle_deg=math.degrees(f.attitude_angle_rad),
                min_film_thickness_m=f.min_film_thickness_m,
                sommerfeld_number=f.sommerfeld_number,
                **f.coefficients(),
            )
            for b, f in sorted(self.journals.items())
        ]

    def write_csv(self, folder) -> list[Path]:
        """deflection.csv and reactions.csv in `folder` (and journals.csv where it has them)."""
        folder = Path(folder)
        files = [
            write_csv(folder / "deflection.csv", self.rows()),
            write_csv(folder / "reactions.csv", self.reaction_rows()),
        ]
        return files + ([write_csv(folder / "journals.csv", self.journal_rows())] if self.journals else [])

    def plot(self, path=None):
        from ..plots.static import plot_static

        return plot_static(self, path)


def _forces(forces, rotors: Sequence[Rotor]) -> tuple[tuple[float, float, float], ...]:
    """The point loads as (x, F_x, F_y) floats, each checked by name."""
    out = []
    for i, f in enumerate(forces):
        values = real_values(f, f"forces[{i}]").reshape(-1).tolist()
        if len(values) != 3 or not np.isfinite(values).all():
            raise ValueError(f"forces[{i}] = {f!r}: must be (x m, F_x N, F_y N), finite")
        for r in rotors:
            if not 0.0 <= values[0] <= r.length:
                raise ValueError(f"forces[{i}] x = {values[0]!r} m: off the shaft, which spans [0, {r.length:g}] m")
        out.append((values[0], values[1], values[2]))
    return tuple(out)


def _stations(rotor: Rotor, forces, stations) -> np.ndarray:
    """The stations asked for, or an even line with every disk, bearing, section end and load."""
    if stations is not None:
        xs = real_values(stations, "stations").reshape(-1).numpy()
        off = xs[(xs < 0) | (xs > rotor.length) | ~np.isfinite(xs)]
        if off.size:
            raise ValueError(f"stations x = {float(off[0])!r} m: off the shaft, which spans [0, {rotor.length:g}] m")
        return xs
    xs = np.concatenate(
        [
            np.linspace(0.0, rotor.length, LINE_POINTS),
            [d.position for d in rotor.disks],
            [b.position for b in rotor.bearings],
            [s.end for s in rotor.sections],
            [f[0] for f in forces],
        ]
    )
    xs = np.sort(xs)
    return xs[np.concatenate([[True], np.diff(xs) > AXIAL_TOLERANCE * rotor.length])]


def _at(system: SystemMatrices, q: torch.Tensor, x, derivative: int = 0) -> torch.Tensor:
    """(B, P, 2) the shaft's deflection (derivative 0: v1 + v2) or bending slope (1: v1') at x (P,)."""
    L, B = system.layout, q.shape[0]
    xs = torch.as_tensor(np.asarray(x, dtype=np.float64), device=q.device).reshape(1, -1).expand(B, -1)
    if derivative == 0:
        phi, rows = deflection(system.shaft_basis, xs), slice(0, L.n_shaft)
    else:
        phi, rows = system.shaft_basis.bending(xs, derivative), L.bending
    qx, qy = q[:, : L.n][:, rows], q[:, L.n :][:, rows]
    return torch.stack([torch.einsum("bip,bi->bp", phi, qx), torch.einsum("bip,bi->bp", phi, qy)], -1)


def _gravity(gravity, rotors: Sequence[Rotor]) -> torch.Tensor:
    """(B, 2) m/s^2: the one given, or each rotor's own (`Rotor.gravity`)."""
    if gravity is None:
        return torch.tensor([r.gravity for r in rotors], dtype=torch.float64)
    a = real_values(gravity, "gravity").reshape(-1)
    if a.numel() != 2 or not bool(torch.isfinite(a).all()):
        raise ValueError(f"gravity = {gravity!r}: must be (a_x, a_y), finite, m/s^2")
    return a.expand(len(rotors), 2)


def static(
    rotors: Rotor | Sequence[Rotor] | RotorBatch,
    gravity: Sequence[float] | np.ndarray | torch.Tensor | None = None,
    forces: Sequence[Sequence[float]] = (),
    rpm: float = 0.0,
    stations=None,
    member: int = 0,
    device="cpu",
) -> StaticDeflection:
    """The static deflection and slope along the shaft and each bearing's reaction (N) under
    gravity `gravity` = (a_x, a_y) m/s^2 (default: the rotor's own, `Rotor.gravity`, 9.80665
    along -y unless it says otherwise) and point loads `forces` = [(x m, F_x N, F_y N), ...], at
    spin speed rpm (default 0: at rest; a rotor on journal bearings needs rpm > 0, and gets each
    one's equilibrium), at `stations` (m; default an even line with every disk, bearing, section
    end and load), for `member` of the batch (solved batched).  Refused by name: no bearings,
    supports that leave the rotor free, a basis that cannot represent a rigid translation, loads
    or stations off the shaft, a load a journal bearing cannot carry."""
    given = rotors.rotors if isinstance(rotors, RotorBatch) else [rotors] if isinstance(rotors, Rotor) else rotors
    journals = [journals_of(r) for r in given]
    batch = RotorBatch.stack([stand_in(r) for r in given], device) if any(journals) else as_batch(rotors, device)
    member = integer(member, "member", minimum=0)
    if member >= len(batch):
        raise ValueError(f"member = {member}: the batch has members 0..{len(batch) - 1}")
    a = _gravity(gravity, batch.rotors)
    rpm = bounded(rpm, "rpm", 0.0)
    if rpm == 0 and any(journals):
        b = next(iter(next(j for j in journals if j)))
        raise ValueError(
            f"rpm = 0: bearings[{b}] is a journal bearing, which carries the rotor's weight only while it"
            " turns (its film's capacity grows with the speed): give rpm > 0"
        )
    loads = _forces(forces, batch.rotors)
    rotor = batch.rotors[member]
    xs = _stations(rotor, loads, stations)
    system = discretise(with_knots(batch, [x for x, _, _ in loads]))  # the shear force jumps at each load
    if any(journals):
        out, films = equilibrium(system, journals, rpm, a, loads)
    else:
        out, films = static_solve(system, a, loads, rpm), [{}] * len(batch)
    q = out["q"]
    xb, xd = batch.bearing_position[member].cpu().numpy(), batch.disk_position[member].cpu().numpy()
    mass = float(out["mass"][member])
    total = a[member].numpy() * mass + np.array([[fx, fy] for _, fx, fy in loads]).reshape(-1, 2).sum(0)
    return StaticDeflection(
        rotor_name=rotor.name or "rotor",
        rpm=rpm,
        gravity_m_s2=a[member].numpy(),
        forces=loads,
        x_m=xs,
        deflection_m=_at(system, q, xs)[member].cpu().numpy(),
        slope_rad=_at(system, q, xs, 1)[member].cpu().numpy(),
        bearing_x_m=xb,
        bearing_deflection_m=_at(system, q, xb)[member].cpu().numpy(),  # the member's own positions
        reactions_n=out["reactions"][member].cpu().numpy(),
        disk_x_m=xd,
        disk_deflection_m=_at(system, q, xd)[member].cpu().numpy().reshape(-1, 2),
        mass_kg=mass,
        total_load_n=total,
        journals=films[member],
    )
