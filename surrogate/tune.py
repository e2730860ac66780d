"""A fast first pass for `tr.tune` (`torchrotor tune --surrogate`): the surrogate screens
thousands of candidate designs inside the bounds in a second and hands the exact search the
nearest one that clears the band, so SLSQP starts close to its answer.  The answer is always
the exact solver's (tr.tune verifies it with a fresh sweep).

The surrogate knows its design numbers only: every varied path must be all the paths of one of
them (the shipped space ties the four bearings' k into bearing_k), and the rotor must be a design
of its space.  It predicts frequencies, not damping, so API 684's margins are taken from the
exact critical speeds of the starting rotor: the largest required below and above the band.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np
import torch
from scipy.stats import qmc

import torchrotor as tr
from torchrotor.analyses.tune import SWEEP_SPEEDS, TOP_FACTOR, check_margin, required_margins
from torchrotor.model.design_numbers import concrete_paths, expand_paths
from torchrotor.units import rpm_to_hz

#: speeds per candidate at which the surrogate's branches are crossed with the excitation lines
SPEEDS = 121


@dataclass
class FirstPass:
    """Where the exact search starts, and what the surrogate saw."""

    values: dict[str, float]  #: by expanded path: the start for tr.tune(initial=...)
    candidates: int
    feasible: int  #: candidates that clear the band by the surrogate
    slack: float  #: the chosen candidate's worst separation less its margin, by the surrogate (>= 0: clears)

    def summary(self) -> str:
        return (
            f"surrogate first pass: {self.feasible} of {self.candidates} candidate designs clear the band"
            f" by the surrogate; the exact search starts from the nearest (worst slack {100 * self.slack:+.2f} %)"
        )


def _design_numbers(surrogate, rotor: tr.Rotor, vary: Mapping[str, tuple[float, float]]):
    """(indices of the varied design numbers, their boxes, all design numbers' values at `rotor`,
    each design number's concrete paths)."""
    space = surrogate.space
    groups = [concrete_paths(space.rotor, list(q.paths)) for q in space.parameters]
    varied: dict[int, tuple[float, float]] = {}
    every = set(concrete_paths(rotor, list(vary)))
    for path, (low, high) in vary.items():
        for p in concrete_paths(rotor, [path]):
            owner = [j for j, g in enumerate(groups) if p in g]
            if not owner:
                raise ValueError(f"--vary {path}: {p} is not a design number of the surrogate's space")
            j = owner[0]
            if not set(groups[j]) <= every:
                raise ValueError(
                    f"--vary {path}: the surrogate ties {p} to {space.parameters[j].name}"
                    f" ({', '.join(groups[j])}); vary all of them together, or tune without the surrogate"
                )
            q = space.parameters[j]
            box = (max(low, q.low), min(high, q.high))
            if not box[0] < box[1]:
                raise ValueError(
                    f"--vary {path}: bounds {low:g}:{high:g} miss the surrogate's range {q.low:g}:{q.high:g}"
                )
            varied[j] = box
    values = []
    for q, g in zip(space.parameters, groups):
        current = {float(rotor.get(p)) for p in g}
        if len(current) != 1:
            raise ValueError(f"the rotor's {', '.join(g)} differ: the surrogate ties them ({q.name})")
        values.append(current.pop())

    def numbers(r: tr.Rotor) -> dict:  # the rotor but its basis settings
        return {k: v for k, v in r.to_dict().items() if k != "basis"}

    if numbers(space.rotor_at(np.array(values))) != numbers(rotor):
        raise ValueError(
            f"the rotor is not a design of the surrogate's space ({space.name}):"
            " it differs in more than its design numbers"
        )
    return sorted(varied), [varied[j] for j in sorted(varied)], np.array(values), groups


def _criticals(f_hz: np.ndarray, rpm: np.ndarray, orders: Iterable[float]) -> list[np.ndarray]:
    """Per order, the crossing speeds (C, branches) of |f| (C, S, branches) with order x rpm / 60,
    the first crossing of each branch (NaN where it does not cross)."""
    out = []
    for n in orders:
        h = np.abs(f_hz) - n * rpm_to_hz(rpm[None, :, None])
        change = (h[:, :-1] > 0) & (h[:, 1:] <= 0)
        first = np.where(change.any(1), change.argmax(1), -1)
        s = np.clip(first, 0, len(rpm) - 2)
        a = np.take_along_axis(h, s[:, None, :], 1)[:, 0]
        b = np.take_along_axis(h, s[:, None, :] + 1, 1)[:, 0]
        crossing = rpm[s] + (rpm[s + 1] - rpm[s]) * a / (a - b)
        out.append(np.where(first >= 0, crossing, np.nan))
    return out


def first_pass(
    surrogate,
    rotor: tr.Rotor,
    vary: Mapping[str, tuple[float, float]],
    operating_rpm: tuple[float, float],
    orders: Iterable[float] = (1.0,),
    margin: str | float = "API684",
    candidates: int = 4096,
    seed: int = 0,
) -> FirstPass:
    """The nearest candidate (smallest normalised change) that clears the band by the surrogate,
    or the one closest to clearing it; arguments as tr.tune's."""
    lo, hi = (float(v) for v in operating_rpm)
    orders = [float(n) for n in orders]
    margin = check_margin(margin)
    varied, boxes, p0, groups = _design_numbers(surrogate, rotor, vary)
    if margin == "API684":  # the exact starting rotor's largest required margins on each side
        start = tr.campbell(rotor, np.linspace(0.0, TOP_FACTOR * hi, SWEEP_SPEEDS)).critical_speeds(orders)
        needed = [required_margins(c, margin) for c in start] or [(0.0, 0.0)]
        below, above = max(m[0] for m in needed), max(m[1] for m in needed)
    else:
        below = above = float(margin)
    unit = qmc.Sobol(len(varied), scramble=True, rng=seed).random(candidates)
    points = np.repeat(p0[None], candidates + 1, 0)
    for i, (j, (a, b)) in enumerate(zip(varied, boxes)):
        points[1:, j] = a + unit[:, i] * (b - a)
    rpm = np.linspace(surrogate.space.speed.rpm_low, surrogate.space.speed.rpm_high, SPEEDS)
    f = surrogate.predict(torch.as_tensor(points), rpm=torch.as_tensor(rpm)).frequencies_hz.numpy()
    slack = np.full(len(points), np.inf)
    for n in _criticals(f, rpm, orders):
        side = np.maximum((lo - n) / lo - below, (n - hi) / hi - above)
        slack = np.minimum(slack, np.where(np.isnan(n), np.inf, side).min(-1))
    change = (((points - p0) / np.abs(p0)) ** 2).sum(-1)
    ok = slack >= 0
    best = int(np.argmin(np.where(ok, change, np.inf))) if ok.any() else int(np.argmax(slack))
    values = {}  # by tr.tune's paths: a tied one, or each entry
    for p in expand_paths(rotor, list(vary)):
        j = next(j for j, g in enumerate(groups) if concrete_paths(rotor, [p])[0] in g)
        values[p] = float(points[best, j])
    return FirstPass(values, candidates, int(ok[1:].sum()), float(min(slack[best], 1.0)))
