"""Which modes of two models are the same mode: paired by the MAC of their shapes, not by index
(the mode-shape figure's rows: a rigid-disk model's modes against an elastic-disk model's)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..analyses.compare import PRESENT_IN_BOTH


def mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n, m) modal assurance criterion |a_i^H b_j|^2 / (|a_i|^2 |b_j|^2) of shapes a (n, X), b (m, X)
    sampled at the same X points (the shaft deflection: models on different meshes compare)."""
    num = np.abs(np.conj(a) @ b.T) ** 2
    return num / np.outer((np.abs(a) ** 2).sum(1), (np.abs(b) ** 2).sum(1)).clip(min=1e-300)


#: a shape pairs with the reference's only this alike: the rule of `compare_rigid_flexible`
PAIR_MAC = PRESENT_IN_BOTH


def pair_by_shape(
    shapes: Sequence[np.ndarray], freqs: Sequence[np.ndarray], threshold: float = PAIR_MAC
) -> list[list[tuple[int, float] | None]]:
    """Rows of the mode-shape figure: each row one mode of the reference (shapes[0], (n, X)) and
    its partner in each other model, the assignment of largest total MAC among pairs of MAC >=
    threshold ((index, MAC) per column, None where a mode has no partner: a mode of its own, e.g.
    a disk mode); unpaired modes get rows of their own. Rows by the lowest frequency in them."""
    from scipy.optimize import linear_sum_assignment

    rows: list[list[tuple[int, float] | None]] = [
        [(k, 1.0)] + [None] * (len(shapes) - 1) for k in range(len(shapes[0]))
    ]
    for c in range(1, len(shapes)):
        m = mac(shapes[0], shapes[c])
        paired = set()
        for i, j in zip(*linear_sum_assignment(-m)):
            if m[i, j] >= threshold:
                rows[i][c] = (int(j), float(m[i, j]))
                paired.add(int(j))
        for j in sorted(set(range(len(shapes[c]))) - paired):
            rows.append([None] * c + [(j, math.nan)] + [None] * (len(shapes) - 1 - c))
    return sorted(rows, key=lambda row: min(abs(freqs[c][e[0]]) for c, e in enumerate(row) if e is not None))
