"""What the surrogate learns, without Lightning: the features of a query (design numbers, rpm)
and its targets, the whirl branches F1..Fn, B1..Bn, from the dataset's rows or the exact solver.

On anisotropic supports (a dataset solved in the stationary real form) an orbit is an ellipse
whose stations may disagree (whirl 0, mixed, for most modes): a branch's whirl is then its
dominant circle's, the sign of the shaft-view frequency (forward fraction >= 1/2), so F1..Fn are
the lowest modes whirling mostly forward and B1..Bn mostly backward.
"""

from __future__ import annotations

import numpy as np
import torch

from torchrotor.analyses.modal import solve_form
from torchrotor.dataset import DesignSpace
from torchrotor.progress import Progress

#: a branch whose |f| is within this fraction of another mode's is at a crossing
CROSSING_GAP = 0.01


def load_space(manifest: dict) -> DesignSpace:
    return DesignSpace.from_worker_dict(
        {"design_space": manifest["design_space"], "base_rotor": manifest["base_rotor"]}
    )


def feature_names(space: DesignSpace) -> list[str]:
    return [*space.parameter_names, "rpm"]


def feature_logs(space: DesignSpace) -> list[bool]:
    """Which features enter as their logarithm (the log-uniform ones)."""
    return [p.distribution == "log-uniform" for p in space.parameters] + [False]


def branch_names(n: int) -> list[str]:
    """F1..Fn (forward, ascending |f|) then B1..Bn (backward)."""
    return [f"F{k}" for k in range(1, n + 1)] + [f"B{k}" for k in range(1, n + 1)]


def branch_whirl(space: DesignSpace, f_hz: np.ndarray, whirl: np.ndarray) -> np.ndarray:
    """The whirl each mode's branch is sorted by: the rows' own (complex form), or the dominant
    circle's (stationary form: the sign of the shaft-view frequency; module docstring)."""
    return np.sign(f_hz) if space.outputs.form == "stationary" else whirl


def branch_targets(f_hz: np.ndarray, whirl: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """From modes ascending in |f| (..., M) with their whirl (+1/-1/0): the branches (..., 2n),
    signed shaft-view Hz, and for each the relative gap to the nearest other of the M modes (below
    CROSSING_GAP: at a crossing).  Rows with fewer than n of a direction get NaN there."""
    out, gaps = [], []
    absf = np.abs(f_hz)
    others = np.where(np.isfinite(absf), absf, np.inf)
    for sign in (1, -1):
        keep = whirl == sign
        order = np.argsort(~keep, axis=-1, kind="stable")[..., :n]  # kept modes first, in |f| order
        picked = np.where(np.take_along_axis(keep, order, -1), np.take_along_axis(f_hz, order, -1), np.nan)
        distance = np.abs(np.abs(picked)[..., :, None] - others[..., None, :])
        np.put_along_axis(distance, order[..., None], np.inf, -1)  # not to itself
        out.append(picked)
        gaps.append(distance.min(-1) / np.abs(picked))
    return np.concatenate(out, -1), np.concatenate(gaps, -1)


def exact_branches(
    space: DesignSpace, values: np.ndarray, rpm: np.ndarray, n: int, chunk: int = 64, progress: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """The branches (G, S, 2n) and their gaps (branch_targets) of geometries `values` (G, P) at
    speeds rpm, (S,) for all or (G, S) each its own, solved as the dataset's rows are."""
    rpm = np.asarray(rpm, dtype=np.float64)
    M = space.outputs.modes
    out, gaps = [], []
    with Progress(len(values), "exact solves", "sample", enabled=progress) as bar:
        for i in range(0, len(values), chunk):
            rotors = [space.rotor_at(v) for v in values[i : i + chunk]]
            form = space.outputs.form
            if rpm.ndim == 1:  # one batched solve
                solved = [solve_form(rotors, rpm=torch.as_tensor(rpm), form=form, cutoff_hz=space.cutoff_hz).lowest(M)]
            else:  # each geometry at its own speeds
                solved = [
                    solve_form(r, rpm=torch.as_tensor(s), form=form, cutoff_hz=space.cutoff_hz).lowest(M)
                    for r, s in zip(rotors, rpm[i : i + chunk])
                ]
            f = np.concatenate([m.shaft_view_hz.cpu().numpy() for m in solved])
            w = np.concatenate([m.whirl.cpu().numpy() for m in solved])
            y, g = branch_targets(f, branch_whirl(space, f, w), n)
            out.append(y)
            gaps.append(g)
            bar.update(len(rotors))
    return np.concatenate(out), np.concatenate(gaps)
