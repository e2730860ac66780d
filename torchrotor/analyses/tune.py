"""Inverse design: rotor numbers, within bounds, that move every critical speed out of the
operating band by the required separation margin, with the smallest normalised change.

    minimise  sum_j ((p_j - p0_j) / s_j)^2      over  lo_j <= p_j <= hi_j
    such that G(p) = min_c g_c(p) >= 0,  g_c = max((N_lo - N_c) / N_lo - m_below_c, (N_c - N_hi) / N_hi - m_above_c)

for every critical speed N_c of the requested orders on a sweep to TOP_FACTOR x N_hi: a critical
may leave the band on either side (g_c is the better of the two), and the worst one bounds the
design (G).  The margins are API 684's for each critical's amplification factor (none below
AF 2.5; below the band 17 (1 - 1/(AF - 1.5)) %, above it 10 % more), or a fixed fraction.
SLSQP (scipy.optimize) does the search with the exact solver inside: G's gradient is the worst
critical's d N_c / d p from `critical_speed_sensitivities` (the implicit function theorem); the
result is verified by a fresh sweep and its refined critical speeds.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from ..model import Rotor
from ..model.design_numbers import expand_paths, is_scale, number_at, with_numbers
from ..validation import floats
from .campbell import Campbell, campbell
from .critical_sensitivities import critical_speed_sensitivities
from .critical_speeds import CriticalSpeed, Margin, required_separation_percent

#: the sweep for critical speeds reaches this multiple of the band's top (API 684's largest
#: required margin above the band is 27 %)
TOP_FACTOR = 1.6
SWEEP_SPEEDS = 33
#: the search stops once the worst slack is at least -FEASIBLE and the size of the change moved by
#: at most SETTLED (relative) in the last iteration
FEASIBLE, SETTLED = 1e-9, 1e-6


@dataclass
class TuneResult:
    """The tuned rotor, what changed and whether the verified margins hold."""

    start: Rotor
    rotor: Rotor
    paths: list[str]
    start_values: np.ndarray
    values: np.ndarray
    bounds: list[tuple[float, float]]
    operating_rpm: tuple[float, float]
    margins_before: list[Margin]
    margins_after: list[Margin]
    success: bool
    message: str
    sweeps: tuple[Campbell, Campbell] = field(repr=False, default=None)  # type: ignore[assignment]
    orders: tuple[float, ...] = (1.0,)
    #: per critical speed of margins_before / margins_after: (clears its required margin, that margin as a fraction
    #: on its side of the band)
    verdicts: tuple[list[tuple[bool, float]], list[tuple[bool, float]]] = ([], [])

    def plot(self, path=None):
        """Before and after: the Campbell diagrams (shaft view) with the operating band, the
        excitation lines and the critical speeds' required margins drawn; saved to `path` if given."""
        from ..plots.figures import plot_tune  # matplotlib on the first plot

        return plot_tune(self, path)

    def changes(self) -> list[dict]:
        """One plain dict per varied number: before, after, relative change, bounds."""
        return [
            {
                "path": p,
                "before": float(a),
                "after": float(b),
                "change_percent": float(100 * (b - a) / a) if a else float("nan"),
                "bounds": list(bd),
            }
            for p, a, b, bd in zip(self.paths, self.start_values, self.values, self.bounds)
        ]


def _reporter(progress: bool | Callable[[str], None]) -> Callable[[str], None] | None:
    """A line printer for tune's progress: stderr, flushed (on a terminal and in a log alike)."""
    if callable(progress):
        return progress
    if progress:
        return lambda line: print(line, file=sys.stderr, flush=True)
    return None


def check_margin(margin) -> str | float:
    """'API684' or a fraction in [0, 1)."""
    if isinstance(margin, str):
        if margin.upper() != "API684":
            raise ValueError(f"margin = {margin!r}: must be 'API684' or a fraction such as 0.15")
        return "API684"
    fraction = float(margin)
    if not 0 <= fraction < 1:
        raise ValueError(f"margin = {margin!r}: a fraction must lie in [0, 1)")
    return fraction


def required_margins(critical: CriticalSpeed, margin) -> tuple[float, float]:
    """(below, above) separation the critical speed must keep from the band, as fractions."""
    margin = check_margin(margin)
    if margin == "API684":
        below, above = required_separation_percent(critical.amplification_factor)
        return below / 100.0, above / 100.0
    return float(margin), float(margin)


def _side(critical: CriticalSpeed, lo: float, hi: float, margin) -> tuple[float, float, float]:
    """(slack, d slack / d N_c, required margin) on the better side of the band for this
    critical speed: below, (N_lo - N_c) / N_lo - m_below; above, (N_c - N_hi) / N_hi - m_above."""
    below, above = required_margins(critical, margin)
    n = critical.rpm
    under, over = (lo - n) / lo - below, (n - hi) / hi - above
    return (under, -1.0 / lo, below) if under >= over else (over, 1.0 / hi, above)


def _verdict(critical: CriticalSpeed, lo: float, hi: float, margin) -> tuple[bool, float]:
    """(clears its required margin, the margin on its side of the band as a fraction)."""
    slack, _, required = _side(critical, lo, hi, margin)
    return slack >= -FEASIBLE, required


def _bounds(rotor: Rotor, vary: Mapping[str, tuple[float, float]]) -> tuple[list[str], list[tuple[float, float]]]:
    paths, bounds = [], []
    for path, bound in vary.items():
        lo_hi = floats(bound, f"bounds of {path}")
        if len(lo_hi) != 2 or not lo_hi[0] < lo_hi[1]:
            raise ValueError(f"bounds of {path} = {bound!r}: need LOW < HIGH")
        for p in expand_paths(rotor, [path]):
            for value in lo_hi:  # each bound must be a valid rotor (refused by name otherwise)
                with_numbers(rotor, {p: value})
            paths.append(p)
            bounds.append((lo_hi[0], lo_hi[1]))
    return paths, bounds


def tune(
    rotor: Rotor,
    vary: Mapping[str, tuple[float, float]],
    operating_rpm: tuple[float, float],
    orders: Iterable[float] = (1.0,),
    margin: str | float = "API684",
    max_iterations: int = 30,
    initial: Mapping[str, float] | None = None,
    progress: bool | Callable[[str], None] = False,
) -> TuneResult:
    """Tune `rotor` (module docstring): vary maps a path ('[*]': one tied number, '[each]': each entry) to its
    (low, high) bounds; operating_rpm the band (low < high, rev/min).  initial: where the search
    starts, by path (e.g. a surrogate's first pass, surrogate.tune.first_pass); the change is
    still measured from the rotor's own values.  progress: True prints one line per iteration of
    the search on stderr (the worst critical's slack against its required margin and the size of the
    change), or a callable takes each line."""
    report = _reporter(progress)
    band = floats(operating_rpm, "operating_rpm")
    if len(band) != 2 or not 0 < band[0] < band[1]:
        raise ValueError(f"operating_rpm = {operating_rpm!r}: need 0 < LOW < HIGH (rpm)")
    lo, hi = band
    orders = floats(orders, "orders")
    margin = check_margin(margin)
    paths, bounds = _bounds(rotor, vary)
    p0 = np.array([number_at(rotor, p) for p in paths])
    # a table's number is its scale against the rotor it is read on: at a design p, d/d(its own
    # scale) is p d/dp
    tables = np.array([is_scale(rotor, p) for p in paths])
    scale = np.where(p0 != 0, np.abs(p0), np.array([b - a for a, b in bounds]))
    if initial is not None:
        unknown = sorted(set(initial) - set(paths))
        if unknown:
            raise ValueError(f"initial[{unknown[0]!r}]: not one of the varied numbers ({', '.join(paths)})")
    first = np.array([float((initial or {}).get(p, v)) for p, v in zip(paths, p0)])
    start = np.clip(first, [a for a, _ in bounds], [b for _, b in bounds])
    sweep = np.linspace(0.0, TOP_FACTOR * hi, SWEEP_SPEEDS)
    cache: dict[tuple, tuple[float, np.ndarray, CriticalSpeed | None]] = {}

    def design(p: np.ndarray) -> Rotor:
        return with_numbers(rotor, dict(zip(paths, (float(v) for v in p))))

    def worst(u: np.ndarray) -> tuple[float, np.ndarray, CriticalSpeed | None]:
        key = tuple(np.round(u, 14))
        if key not in cache:
            p = p0 + u * scale
            found = critical_speed_sensitivities(design(p), paths, sweep, orders)
            sides = [(_side(c.critical, lo, hi, margin), c) for c in found if c.reason is None]
            if not sides:
                cache[key] = (1.0, np.zeros_like(u), None)
            else:
                (g, dg_dn, _), c = min(sides, key=lambda t: t[0][0])
                drpm_dp = c.drpm_dp / np.where(tables, p, 1.0)
                cache[key] = (g, dg_dn * drpm_dp * scale, c.critical)
        return cache[key]

    def iteration(u: np.ndarray) -> None:
        g, _, critical = worst(u)
        size = float(np.sqrt(u @ u))
        if report is not None:
            if critical is None:
                which = "no critical speed of these orders in the sweep"
            else:
                which = (
                    f"worst {critical.branch} {critical.order:g}X at {critical.rpm:.2f} rpm,"
                    f" {100 * g:+.4f} % against its required margin"
                )
            report(f"tune: iteration {len(steps) + 1}: {which}; change {100 * size:.4f} % (normalised)")
        settled = bool(steps) and g >= -FEASIBLE and abs(size - steps[-1]) <= SETTLED * max(size, 1e-12)
        steps.append(size)
        if settled:  # feasible and the change no longer moves: SLSQP would polish round-off for many iterations
            raise StopIteration

    steps: list[float] = []

    u0 = (start - p0) / scale
    ubounds = [((a - q) / s, (b - q) / s) for (a, b), q, s in zip(bounds, p0, scale)]
    result = minimize(
        lambda u: float(u @ u),
        u0,
        jac=lambda u: 2 * u,
        bounds=ubounds,
        constraints=[{"type": "ineq", "fun": lambda u: worst(u)[0], "jac": lambda u: worst(u)[1]}],
        method="SLSQP",
        callback=iteration,
        options={"maxiter": max_iterations, "ftol": 1e-10},
    )
    if report is not None:
        how = "settled" if result.status == 99 else result.message  # 99: stopped by `iteration`
        report(f"tune: {result.nit} iterations ({how}); verifying by a fresh sweep")
    values = np.clip(p0 + result.x * scale, [a for a, _ in bounds], [b for _, b in bounds])
    tuned = design(values)
    sweeps = (campbell(rotor, sweep), campbell(tuned, sweep))
    before, after = (c.separation_margins((lo, hi), orders) for c in sweeps)
    verdicts = (
        [_verdict(m.critical, lo, hi, margin) for m in before],
        [_verdict(m.critical, lo, hi, margin) for m in after],
    )
    failing = [m for m, (ok, _) in zip(after, verdicts[1]) if not ok]
    if failing:
        worst_one = min(failing, key=lambda m: _side(m.critical, lo, hi, margin)[0])
        message = (
            f"no design within the bounds meets the margin: {worst_one.critical.branch} at"
            f" {worst_one.critical.rpm:.1f} rpm ({worst_one.critical.order:g}X) stays"
            f" {100 * -_side(worst_one.critical, lo, hi, margin)[0]:.2f} % short of its required separation"
        )
    else:
        message = f"every critical speed clears {lo:g}-{hi:g} rpm by its required margin"
    return TuneResult(
        rotor,
        tuned,
        paths,
        p0,
        values,
        bounds,
        (lo, hi),
        before,
        after,
        not failing,
        message,
        sweeps,
        tuple(orders),
        verdicts,
    )
