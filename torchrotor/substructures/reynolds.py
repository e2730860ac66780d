"""Reynolds' equation of a plain cylindrical journal bearing of finite length, by finite
differences on the unwrapped film (docs/journal-bearings.md derives it).

Dimensionless, in any frame (a, b) of the bearing plane in which the journal spins from a
towards b: the journal's centre sits at (X, Y) = (x, y) / c and moves at (X', Y') = (x_dot,
y_dot) / (c Omega); the film is H = h / c = 1 - X cos(theta) - Y sin(theta) at the angle theta
from a; Z = z / R runs from the mid-plane to the edge Z = L / D; P = p c^2 / (mu Omega R^2).  Then

    d/dtheta (H^3 dP/dtheta) + d/dZ (H^3 dP/dZ) = 6 dH/dtheta + 12 dH/dtau,   tau = Omega t,

with P = 0 at the edges, periodic in theta, even about the mid-plane (only the half Z >= 0 is
solved), and the force on the journal F = -int int P (cos theta, sin theta) dtheta dZ over both
halves, in units of mu Omega R^4 / c^2.

The cavitation condition, either
  * "reynolds" (Swift-Stieber): the film pressure P >= 0 everywhere and the film ruptures where
    P = dP/dn = 0, as the discrete complementarity problem P >= 0, A P - b >= 0, P (A P - b) = 0
    (what Christopherson's projected over-relaxation converges to), solved by an active set:
    set the nodes of negative pressure to zero, solve again, release a zeroed node whose flow
    balance asks for pressure, until no node changes;
  * "half_sommerfeld" (Gumbel): the full-film solution with its negative pressures set to zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from ..model.journal import JOURNAL_CAVITATION as CAVITATION

#: at most this many active-set sweeps (a few to a dozen are needed; more means a cycle)
MAX_SWEEPS = 200


@dataclass(frozen=True, eq=False)
class Film:
    """One solution of the film: pressure on the grid and its force on the journal."""

    theta: np.ndarray  #: (n_theta,) rad from the first axis of the frame, in the sense of rotation
    z: np.ndarray  #: (n_z + 1,) Z = z / R from the mid-plane (0) to the edge (L / D)
    pressure: np.ndarray  #: (n_theta, n_z + 1) P = p c^2 / (mu Omega R^2), zero at the edge
    force: np.ndarray  #: (2,) force on the journal in the frame's axes, in mu Omega R^4 / c^2
    ruptured: np.ndarray  #: (n_theta, n_z) bool: no pressure there (the unknown nodes, edge left out)
    sweeps: int  #: active-set sweeps taken (0 for half_sommerfeld)


def film(
    length_over_diameter: float,
    position: tuple[float, float],
    velocity: tuple[float, float] = (0.0, 0.0),
    *,
    n_theta: int = 60,
    n_z: int = 20,
    cavitation: str = "reynolds",
    start: Film | None = None,
) -> Film:
    """The film of a journal at `position` (X, Y) moving at `velocity` (X', Y'), both dimensionless
    as in the module's docstring, on n_theta nodes around and n_z intervals over the half length.
    `start`: a nearby solution on the same grid whose ruptured zone starts the active set (fewer
    sweeps; the answer is the same)."""
    if cavitation not in CAVITATION:
        raise ValueError(f"cavitation = {cavitation!r}: must be one of {', '.join(CAVITATION)}")
    if n_theta < 8 or n_z < 2:
        raise ValueError(f"n_theta = {n_theta}, n_z = {n_z}: the grid needs n_theta >= 8 and n_z >= 2")
    x, y = (float(v) for v in position)
    xd, yd = (float(v) for v in velocity)
    if not np.hypot(x, y) < 1.0:
        raise ValueError(f"position = ({x:g}, {y:g}): the journal must stay inside the clearance (|position| < 1)")
    d_theta, d_z = math.tau / n_theta, length_over_diameter / n_z
    theta = d_theta * np.arange(n_theta)
    face = theta + d_theta / 2  # face i sits between nodes i and i + 1
    h_node = 1.0 - x * np.cos(theta) - y * np.sin(theta)
    h_face = 1.0 - x * np.cos(face) - y * np.sin(face)
    east, west = h_face**3, np.roll(h_face, 1) ** 3  # H^3 on the faces i + 1/2 and i - 1/2
    # minus the circumferential flux operator, periodic (node i couples to i +- 1 mod n_theta)
    i = np.arange(n_theta)
    t_theta = sp.csr_matrix(
        (
            np.concatenate([east + west, -east, -west]) / d_theta**2,
            (np.concatenate([i, i, i]), np.concatenate([i, (i + 1) % n_theta, (i - 1) % n_theta])),
        ),
        shape=(n_theta, n_theta),
    )
    # minus d^2/dZ^2 on the unknown nodes j = 0..n_z-1 (P = 0 at j = n_z), even about j = 0;
    # each row is weighted by its control volume (half at the mid-plane): the system is symmetric
    weight = np.ones(n_z)
    weight[0] = 0.5
    t_z = sp.diags([2.0 * np.ones(n_z), -np.ones(n_z - 1), -np.ones(n_z - 1)], [0, 1, -1], format="lil")
    t_z[0, 1] = -2.0
    t_z = sp.diags(weight) @ t_z.tocsr() / d_z**2
    system = (sp.kron(t_theta, sp.diags(weight)) + sp.kron(sp.diags(h_node**3), t_z)).tocsr()
    # the right-hand side, flux form: -(6 (H_{i+1/2} - H_{i-1/2}) / dtheta + 12 dH/dtau)
    squeeze = -(xd * np.cos(theta) + yd * np.sin(theta))
    source = -(6.0 * (h_face - np.roll(h_face, 1)) / d_theta + 12.0 * squeeze)
    rhs = np.kron(source, weight)

    sweeps = 0
    if cavitation == "half_sommerfeld":
        p = np.maximum(spsolve(system.tocsc(), rhs), 0.0)
    else:
        if start is not None and start.ruptured.shape == (n_theta, n_z):
            zero = start.ruptured.ravel().copy()
        else:
            zero = spsolve(system.tocsc(), rhs) < 0.0  # the full film's negative pressures
        for sweep in range(1, MAX_SWEEPS + 1):
            sweeps = sweep
            p = _with_ruptured(system, rhs, zero)
            balance = system @ p - rhs  # >= 0 where the film is ruptured
            # round-off is no reason to move a node: a change must beat 1e-12 of the largest term
            changed = (~zero & (p < -1e-12 * np.abs(p).max())) | (zero & (balance < -1e-12 * np.abs(rhs).max()))
            if not changed.any():
                break
            zero = np.where(changed, ~zero, zero)
        else:
            raise RuntimeError(f"the cavitation active set did not settle in {MAX_SWEEPS} sweeps")
        p = np.maximum(p, 0.0)  # round-off on the zeroed nodes
    pressure = np.zeros((n_theta, n_z + 1))
    pressure[:, :n_z] = p.reshape(n_theta, n_z)
    # both halves, trapezoid in Z (P = 0 at the edge), the periodic sum in theta
    per_angle = 2.0 * d_z * (pressure[:, :n_z] @ weight)
    force = -d_theta * np.array([per_angle @ np.cos(theta), per_angle @ np.sin(theta)])
    ruptured = pressure[:, :n_z] <= 0.0
    return Film(theta, d_z * np.arange(n_z + 1), pressure, force, ruptured, sweeps)


def _with_ruptured(system: sp.csr_matrix, rhs: np.ndarray, zero: np.ndarray) -> np.ndarray:
    """The film with P = 0 on the nodes `zero` and Reynolds' equation on the others."""
    free = (~zero).astype(float)
    reduced = (sp.diags(free) @ system + sp.diags(1.0 - free)).tocsc()
    return spsolve(reduced, rhs * free)
