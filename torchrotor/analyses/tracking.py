"""Following modes from speed to speed: the mass-weighted MAC and the branch assignment that
Campbell diagrams (and the refinement of critical speeds) use."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import torch
from scipy.optimize import linear_sum_assignment

from ..validation import integer, real

if TYPE_CHECKING:
    from ..modes.base import SolvedModes


def mac(a: torch.Tensor, b: torch.Tensor, M: torch.Tensor) -> torch.Tensor:
    """Mass-weighted modal assurance criterion between the columns of a (..., N, p) and
    b (..., N, q): (..., p, q), batched over the leading dimensions."""
    Mc = M.to(a.dtype)
    Ma, Mb = Mc @ a, Mc @ b
    ab = a.conj().transpose(-1, -2) @ Mb
    aa = (a.conj() * Ma).sum(-2).real
    bb = (b.conj() * Mb).sum(-2).real
    return ab.abs() ** 2 / (aa[..., :, None] * bb[..., None, :])


def track(modes: SolvedModes, member: int = 0, frequency_weight: float = 2.0) -> np.ndarray:
    """Permutation (S, m): column k follows one branch through the speeds.

    Neighbouring speeds are matched by the assignment that minimises
    (1 - MAC) + w |f_predicted - f| / (|f_predicted| + 1 Hz), f the modes' tracking_hz (the
    signed shaft view in the complex form) and f_predicted its linear extrapolation along the
    branch.  The MAC term keeps branches through veerings; the frequency term decides crossings,
    where two shapes mix, and (complex form) separates a forward mode from the backward mode of
    the same shape.
    """
    member, frequency_weight = integer(member, "member"), real(frequency_weight, "frequency_weight")
    f = modes.tracking_hz[member].cpu().numpy()
    Z, M = modes.mass_coordinates(member)
    S, m = f.shape
    macs = mac(Z[:-1], Z[1:], M).cpu().numpy()  # each speed's modes against the next's, at once
    perm = np.zeros((S, m), dtype=np.int64)
    perm[0] = np.arange(m)
    for s in range(1, S):
        prev = perm[s - 1]
        pred = f[s - 1, prev] if s < 2 else 2 * f[s - 1, prev] - f[s - 2, perm[s - 2]]
        cost = 1.0 - macs[s - 1][prev]
        cost = cost + frequency_weight * np.abs(pred[:, None] - f[s][None, :]) / (np.abs(pred)[:, None] + 1.0)
        rows, cols = linear_sum_assignment(cost)
        perm[s, rows] = cols
    return perm
