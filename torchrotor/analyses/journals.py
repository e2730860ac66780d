"""Journal bearings from their geometry in a rotor: the joint static equilibrium of the shaft and
its films at each speed, and the rotor with each journal bearing's eight coefficients tabulated
against speed (docs/journal-bearings.md, "In a rotor").

A journal bearing's load sets its eccentricity, and in a statically indeterminate rotor the
eccentricities set the loads.  Both are solved together by Newton's method on the bearing
forces: at loads W_b, each film gives its journal's position d_b and its stiffness K_b (the
tangent of the film force, k_ij = -dF_i/dq_j); the shaft is then solved with each journal
bearing replaced by its linearisation R_b = -W_b - K_b (u_b - d_b) about that point
(solve/static.py's `supports`), which gives the next loads.  A statically determinate rotor
takes one step; an indeterminate one converges quadratically.

The static solves here are on one element per span of the local basis (quintic bending, quartic
shear: exact for a uniform span under its own weight and loads at its knots), whatever the
rotor's basis, so that its coefficients do not depend on the mesh its dynamics are solved on.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np
import torch

from ..assembly import SystemMatrices, assemble
from ..basis.local import LocalShaftBasis
from ..batch import RotorBatch
from ..model import Bearing, Journal, Rotor
from ..model.speed_tables import RAW
from ..solve.static import static_solve
from ..substructures.finite_journal import finite_bearing
from ..substructures.journal import GRAVITY, JournalCoefficients, short_bearing, short_bearing_load_capacity
from ..units import rpm_to_rad_s

#: Newton's steps stop where the loads change by less than this fraction of the largest
LOAD_TOLERANCE = 1e-10
#: and give up after this many
MAX_STEPS = 50
#: the eccentricity ratio whose short-bearing stiffness stands in for a journal bearing before its
#: load is known (the first step's guess; a statically determinate rotor does not depend on it)
GUESS_ECCENTRICITY = 0.5

#: JournalCoefficients.coefficients()'s name of each of RAW (k = k_xx, k_cross = k_xy, ...)
RAW_KEYS = ("k_xx", "k_xy", "c_xx", "c_xy", "k_yy", "k_yx", "c_yy", "c_yx")


def has_journals(rotor: Rotor) -> bool:
    return any(b.journal is not None for b in rotor.bearings)


def film(journal: Journal, load_n: np.ndarray, speed_rad_s: float) -> JournalCoefficients:
    """The bearing's equilibrium under the load vector (W_x, W_y) N it carries, by its model."""
    size = float(np.hypot(*load_n))
    angle = math.atan2(load_n[1], load_n[0]) if size > 0 else GRAVITY
    if journal.model == "short":
        return short_bearing(journal, size, speed_rad_s, angle)
    grid = dict(n_theta=journal.n_theta, n_z=journal.n_z, cavitation=journal.cavitation)
    return finite_bearing(journal, size, speed_rad_s, angle, **grid)  # type: ignore[arg-type]


def _guess_stiffness(journal: Journal, speed_rad_s: float) -> float:
    """N/m: the mean direct stiffness of the short bearing at GUESS_ECCENTRICITY and this speed."""
    load = short_bearing_load_capacity(journal, GUESS_ECCENTRICITY, speed_rad_s)
    return float(np.abs(np.diag(short_bearing(journal, load, speed_rad_s).stiffness_load_frame)).mean())


def stand_in(rotor: Rotor) -> Rotor:
    """The rotor with each journal bearing a spring of `_guess_stiffness` at its first speed:
    the equilibrium's first guess, and an ordinary rotor to assemble."""
    bearings = [
        b
        if b.journal is None
        else Bearing(position=b.position, k=_guess_stiffness(b.journal, rpm_to_rad_s(b.rpm[0])), pedestal=b.pedestal)  # type: ignore[index]
        for b in rotor.bearings
    ]
    return rotor.replace(bearings=tuple(bearings))


def journals_of(rotor: Rotor) -> dict[int, Journal]:
    """{bearing index: its journal} of the rotor's journal bearings."""
    return {i: b.journal for i, b in enumerate(rotor.bearings) if b.journal is not None}


def _film_named(journal: Journal, load: np.ndarray, speed: float, where: str) -> JournalCoefficients:
    try:
        return film(journal, load, speed)
    except ValueError as err:
        raise ValueError(f"{where}: {err}") from None


def equilibrium(
    system: SystemMatrices,
    journals: Sequence[dict[int, Journal]],
    rpm: float,
    gravity: torch.Tensor,
    forces: Sequence[tuple[float, float, float]] = (),
) -> tuple[dict[str, torch.Tensor], list[dict[int, JournalCoefficients]]]:
    """The joint equilibrium at rpm (module docstring) of the batch `system` was assembled for,
    each member's journal bearings `journals[m]` (standing in as springs there): static_solve's
    answer with each journal bearing's linearisation about its equilibrium, and each member's films."""
    batch = system.batch
    speed = float(rpm_to_rad_s(rpm))
    out = static_solve(system, gravity, forces, rpm)
    own = out["A"]
    for _ in range(MAX_STEPS):
        loads = (-out["reactions"]).cpu().numpy()
        films = []
        for m, member_journals in enumerate(journals):
            member = f"rotors[{m}]." if len(batch) > 1 else ""
            films.append(
                {
                    b: _film_named(j, loads[m, b], speed, f"{member}bearings[{b}] (a journal bearing) at {rpm:g} rpm")
                    for b, j in member_journals.items()
                }
            )
        A, held = own.clone(), torch.zeros_like(out["reactions"])
        for m, member_films in enumerate(films):
            for b, f in member_films.items():
                K = torch.as_tensor(f.stiffness, dtype=torch.float64)
                A[m, b] = K  # R = -W - K (u - d)
                held[m, b] = -torch.as_tensor(loads[m, b]) + K @ torch.as_tensor(f.journal_position_m)
        out = static_solve(system, gravity, forces, rpm, supports=(A, held))
        change = np.abs((-out["reactions"]).cpu().numpy() - loads).max()
        if change <= LOAD_TOLERANCE * max(np.abs(loads).max(), 1e-300):
            return out, films
    raise ValueError(
        f"rpm = {rpm:g}: the journal bearings' equilibrium did not converge in {MAX_STEPS} Newton steps"
        f" (the loads still change by {change:.3g} N)"
    )


@functools.lru_cache(maxsize=256)
def resolved(rotor: Rotor) -> Rotor:
    """The rotor with each journal bearing tabulated at its speeds in all eight coefficients
    (k_xx, k_xy, k_yx, k_yy, c_xx, ...), from the joint equilibrium under the rotor's gravity;
    the rotor itself where it has none."""
    journals = journals_of(rotor)
    if not journals:
        return rotor
    batch = RotorBatch.stack(stand_in(rotor))
    system = assemble(batch, LocalShaftBasis(batch, 1))
    speeds = sorted({float(v) for b in journals for v in rotor.bearings[b].rpm})  # type: ignore[union-attr]
    gravity = torch.tensor(rotor.gravity, dtype=torch.float64)
    at_speed = {rpm: equilibrium(system, [journals], rpm, gravity)[1][0] for rpm in speeds}
    bearings = list(rotor.bearings)
    for b in journals:
        old = rotor.bearings[b]
        rows = [at_speed[float(v)][b].coefficients() for v in old.rpm]  # type: ignore[union-attr]
        table = {name: tuple(row[key] for row in rows) for name, key in zip(RAW, RAW_KEYS)}
        bearings[b] = Bearing(position=old.position, rpm=old.rpm, outside=old.outside, pedestal=old.pedestal, **table)  # type: ignore[arg-type]
    return rotor.replace(bearings=tuple(bearings))


def resolve_journals(rotors: Rotor | Sequence[Rotor]) -> list[Rotor]:
    """Each rotor with its journal bearings tabulated (`resolved`, cached per rotor)."""
    return [resolved(r) for r in ([rotors] if isinstance(rotors, Rotor) else rotors)]
