"""Speed sweeps: Campbell diagrams with tracked branches, mode types, critical speeds, margins.

A sweep solves one rotor at S speeds, then follows each mode from speed to speed (MAC of the
mass-weighted mode shapes, with the predicted frequency as the fallback where shapes mix at
crossings and veerings), so every branch is one continuous line with one label; each point carries its mode type
(torchrotor.modes.types).  Anisotropic supports are swept in the stationary real form
(modes.stationary): the same branches, views, critical speeds and margins, the whirl of
an elliptical orbit being its dominant circle's (or mixed, M, where the stations disagree).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..assembly import SystemMatrices
from ..model import Rotor
from ..modes.base import FORM, SolvedModes
from ..modes.types import MODE_TYPES
from ..progress import Progress
from ..reports.tables import table, write_csv
from ..solve import SolveOptions, Workspace, solve_workspace
from ..units import rpm_to_hz
from ..validation import floats, integer, real, speeds
from .critical_speeds import CriticalSpeed, Margin, api684_margin
from .crossings import refine_crossings, refine_onset
from .discretise import as_batch, discretise
from .modal import checked_speeds, resolve
from .tracking import track


@dataclass
class Campbell:
    """Tracked branches of one rotor over a speed sweep; arrays are (S speeds, K branches)."""

    rotor: Rotor
    rpm: np.ndarray
    shaft_view_hz: np.ndarray
    rotating_hz: np.ndarray
    damping_ratio: np.ndarray
    whirl: np.ndarray
    mode_type: np.ndarray
    unstable: np.ndarray
    labels: list[str]
    system: SystemMatrices = field(repr=False)
    modes: SolvedModes = field(repr=False)
    perm: np.ndarray = field(repr=False)  # (S, K): branch k is mode perm[s, k] of `modes`
    _refined: dict = field(default_factory=dict, repr=False, compare=False)  # (k, s, order) -> rpm

    # -- views ------------------------------------------------------------------------------
    @property
    def spin_hz(self) -> np.ndarray:
        """Spin speeds (S,) in Hz."""
        return rpm_to_hz(self.rpm)

    @property
    def disk_view_hz(self) -> np.ndarray:
        """Eq. (21) along the branches, (S, K, 2): Modes.disk_view_hz, tracked."""
        view = self.modes.disk_view_hz[0].cpu().numpy()  # (S, m, 2)
        return np.take_along_axis(view, self.perm[..., None], axis=1)

    @property
    def form(self) -> str:
        """'complex' (eq. 17's N-coordinate form: isotropic supports) or 'stationary' (the real 2N form)."""
        return self.modes.form.name

    @property
    def tracking_hz(self) -> np.ndarray:
        """(S, K) the modes' tracking_hz along the branches (what the crossings' re-solves follow)."""
        return np.take_along_axis(self.modes.tracking_hz[0].cpu().numpy(), self.perm, axis=1)

    def whirl_name(self, code: int) -> str:
        """'forward' (+1), 'backward' (-1), or for 0: 'mixed' (an orbit whose stations disagree,
        stationary form) or 'none' (a mode that does not whirl, complex form)."""
        return self.modes.form.whirl_name(code)

    def resolve(self, rpm: np.ndarray, vectors: bool = True) -> SolvedModes:
        """The sweep's rotor solved again at other speeds, as the sweep was: its workspace (system,
        reduction), its options and form (crossings are refined by these re-solves)."""
        return resolve(self.modes, rpm, vectors)

    def branch(self, label: str) -> int:
        """Column of the branch called `label` (e.g. 'F3': the third forward branch)."""
        return self.labels.index(label)

    def auto_window_hz(self, orders: Iterable[float] = (1.0,)) -> float:
        """The window that frames the crossings with the lines `orders`: 1.3 x the highest of
        them over the sweep (max order x top spin speed, Hz), where every critical speed lies."""
        return 1.3 * max(floats(orders, "orders")) * rpm_to_hz(float(np.abs(self.rpm).max()))

    def window(self, window_hz: float | None, orders: Iterable[float] = (1.0,)) -> float:
        """window_hz checked, or None: `auto_window_hz(orders)`."""
        return self.auto_window_hz(orders) if window_hz is None else real(window_hz, "window_hz")

    def in_window(self, window_hz: float | None = None, orders: Iterable[float] = (1.0,)) -> np.ndarray:
        """Branches whose |shaft-view frequency| enters [0, window_hz] somewhere (None: the
        window framing the crossings with `orders`, `auto_window_hz`)."""
        return (np.abs(self.shaft_view_hz) <= self.window(window_hz, orders)).any(axis=0)

    # -- critical speeds and margins ----------------------------------------------------------
    def critical_speeds(
        self, orders: Iterable[float] = (1.0,), window_hz: float | None = None, refine: bool = True
    ) -> list[CriticalSpeed]:
        """Crossings of each branch's |shaft-view frequency| with the lines f = n rpm / 60.

        Bracketed on the sweep, then refined by re-solving the rotor (analyses.crossings: all
        crossings together) unless refine=False (the linear estimate between sweep points).
        """
        window_hz = None if window_hz is None else real(window_hz, "window_hz")
        found = []  # (k, s, order): branch k crosses the line of `order` between speeds s and s + 1
        for n in floats(orders, "orders"):
            line = n * self.spin_hz
            for k in range(len(self.labels)):
                f = np.abs(self.shaft_view_hz[:, k])
                if window_hz is not None and f.min() > window_hz:
                    continue
                g = f - line
                found += [(k, int(s), float(n)) for s in np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)[0]]
        if refine:  # once: separation_margins after critical_speeds reuses the roots
            todo = [b for b in found if b not in self._refined]
            self._refined.update(zip(todo, refine_crossings(self, todo)))
        out = []
        for k, s, n in found:
            g = np.abs(self.shaft_view_hz[:, k]) - n * self.spin_hz
            rpm = (
                self._refined[(k, s, n)]
                if refine
                else float(self.rpm[s] - g[s] * (self.rpm[s + 1] - self.rpm[s]) / (g[s + 1] - g[s]))
            )
            t = (rpm - self.rpm[s]) / (self.rpm[s + 1] - self.rpm[s])
            lerp = lambda a: float((1 - t) * a[s, k] + t * a[s + 1, k])  # noqa: E731
            whirl = self.whirl_name(self.whirl[s, k])
            mode_type = MODE_TYPES[int(self.mode_type[s, k])]
            out.append(
                CriticalSpeed(rpm, n, self.labels[k], whirl, mode_type, n * rpm_to_hz(rpm), lerp(self.damping_ratio))
            )
        return sorted(out, key=lambda c: (c.rpm, c.order))

    def separation_margins(
        self, operating_rpm: tuple[float, float], orders: Iterable[float] = (1.0,), window_hz: float | None = None
    ) -> list[Margin]:
        """API 684 separation margins of every critical speed against an operating range.

        (critical_speeds.api684_margin: the margin and what API 684 requires for its AF.)
        """
        bounds = floats(operating_rpm, "operating range")
        if len(bounds) != 2 or not 0 <= bounds[0] <= bounds[1]:
            raise ValueError(f"operating range = {operating_rpm}: must be 0 <= min <= max (rpm)")
        return [api684_margin(c, *bounds) for c in self.critical_speeds(orders, window_hz)]

    def instability_onset_rpm(self, refine: bool = True) -> float | None:
        """The lowest speed at which some mode has a positive real part, or None: between the last
        stable and the first unstable sweep point, refined to where the least damped mode's damping
        crosses zero (crossings.refine_onset; refine=False: that first unstable sweep point)."""
        bad = self.unstable.any(axis=1)
        if not bad.any():
            return None
        s = int(np.argmax(bad))
        return refine_onset(self, s) if refine and s > 0 else float(self.rpm[s])

    # -- output -----------------------------------------------------------------------------------
    def rows(self) -> list[dict]:
        """One plain dict per (branch, speed): views, whirl, damping, mode type, stability."""
        dv = self.disk_view_hz
        out = []
        for k, label in enumerate(self.labels):
            for s, rpm in enumerate(self.rpm):
                out.append(
                    {
                        "branch": label,
                        "rpm": float(rpm),
                        "shaft_view_hz": float(self.shaft_view_hz[s, k]),
                        "rotating_hz": float(self.rotating_hz[s, k]),
                        "disk_view_plus_hz": float(dv[s, k, 0]),
                        "disk_view_minus_hz": float(dv[s, k, 1]),
                        "whirl": self.whirl_name(self.whirl[s, k]),
                        "damping_ratio": float(self.damping_ratio[s, k]),
                        "mode_type": MODE_TYPES[int(self.mode_type[s, k])],
                        "unstable": bool(self.unstable[s, k]),
                    }
                )
        return out

    def to_csv(self, path) -> Path:
        """Write `rows()` to a CSV file; returns its path."""
        return write_csv(path, self.rows())

    def critical_speed_table(self, orders=(1.0,), window_hz=None, operating_rpm=None) -> list[dict]:
        """The critical speeds as plain dicts, with their API 684 margins if operating_rpm is given."""
        criticals = self.critical_speeds(orders, window_hz)
        margins = self.separation_margins(operating_rpm, orders, window_hz) if operating_rpm else None
        return table(criticals, margins)

    def write(
        self, out_dir, orders=(1.0,), window_hz: float | None = None, operating_rpm=None, format: str = "png"
    ) -> list[Path]:
        """campbell.csv (every branch at every speed), campbell_shaft.FORMAT (Fig. 6),
        campbell_disk.FORMAT (Fig. 7) and critical_speeds.csv in out_dir; returns their paths.
        window_hz None: the window framing the crossings (`auto_window_hz`); operating_rpm
        (min, max): the band shaded and, in the shaft view, the critical speeds marked."""
        out = Path(out_dir)
        files = [
            out / "campbell.csv",
            out / f"campbell_shaft.{format}",
            out / f"campbell_disk.{format}",
            out / "critical_speeds.csv",
        ]
        self.to_csv(files[0])
        self.plot("shaft", orders, window_hz, files[1], operating_rpm=operating_rpm)
        self.plot("disk", orders, window_hz, files[2], operating_rpm=operating_rpm)
        write_csv(files[3], self.critical_speed_table(orders, window_hz, operating_rpm))
        return files

    def plot(
        self,
        view: str = "shaft",
        orders: Sequence[float] = (1.0,),
        window_hz: float | None = None,
        path=None,
        ax=None,
        operating_rpm=None,
    ):
        """The Campbell diagram: view 'shaft' (Fig. 6, forward above zero) or 'disk' (Fig. 7),
        with the excitation lines `orders`, within +-window_hz (None: framing the crossings), the
        operating band and the critical speeds' API 684 verdicts where operating_rpm is given;
        saved to `path` if given."""
        from ..plots.figures import plot_campbell  # matplotlib is imported on the first plot, not with the solver

        return plot_campbell(self, view, orders, window_hz, path, ax, operating_rpm)


#: a sweep's default chunk: speeds whose full complex state matrices fit in this many bytes
CHUNK_BYTES = 64 * 2**20


def campbell(
    rotor: Rotor,
    rpm,
    cutoff_hz: float | str | None = "auto",
    chunk: int | None = None,
    progress: bool = False,
    margin: float = 2.0,
    enrich: bool = True,
    form: str = "auto",
) -> Campbell:
    """Sweep `rotor` over `rpm` (rev/min), track the branches and classify the modes.

    cutoff_hz, margin, enrich: the solve's (`torchrotor.solve`); the critical speeds' re-solves
    use the same.  form: 'complex' (eq. 17, isotropic supports), 'stationary' (the real 2N form
    of any supports, reduced on the same modal basis as the complex form) or 'auto'
    (stationary where a bearing is anisotropic, else complex).

    The speed-independent matrices are built once; speeds are solved in chunks of `chunk`
    (default: as many as keep the chunk's full state matrices within CHUNK_BYTES, at least 8;
    progress=True: a bar on a terminal, plain lines in a log file).
    """
    rpm = speeds(rpm, "rpm").numpy()  # refused by name: a bool, a string, none, NaN, negative
    chunk = None if chunk is None else integer(chunk, "chunk", 1)
    if rpm.ndim != 1 or rpm.size < 2 or not np.all(np.isfinite(rpm)) or np.any(np.diff(rpm) <= 0):
        raise ValueError(f"rpm = {rpm.tolist()[:6]}...: need at least two finite, increasing speeds")
    batch = as_batch(rotor)
    options = SolveOptions.checked(batch, form, cutoff_hz, margin, enrich)
    om = checked_speeds(batch, rpm)
    workspace = Workspace(discretise(batch))
    system = workspace.system
    if chunk is None:  # fewer, larger eig calls: the batch splits evenly over the cores
        chunk = max(8, CHUNK_BYTES // (16 * FORM[options.form].state_per_coordinate ** 2 * system.layout.n**2))
    parts: list[SolvedModes] = []
    with Progress(rpm.size, "campbell", "speed", enabled=progress) as bar:
        for start in range(0, rpm.size, chunk):
            parts.append(solve_workspace(workspace, om[:, start : start + chunk], options))
            bar.update(parts[-1].omega.shape[1])
    modes = type(parts[0]).cat(parts)
    perm = track(modes)
    take = lambda a: np.take_along_axis(a[0].cpu().numpy(), perm, axis=1)  # noqa: E731
    f0 = take(modes.shaft_view_hz)
    whirl = take(modes.whirl)
    # label branches by whirl (as the form reads a branch's: Form.branch_whirl) and order of
    # |frequency| at the first speed: F1, F2, ..., B1, ..., and R1 or M1 for modes of neither
    labelled = modes.form.branch_whirl(whirl)
    labels = [""] * f0.shape[1]
    for sign, name in ((1, "F"), (-1, "B"), (0, modes.form.non_whirling_label)):
        ks = [k for k in np.argsort(np.abs(f0[0])) if np.sign(labelled[k]) == sign]
        for i, k in enumerate(ks):
            labels[k] = f"{name}{i + 1}"
    out = Campbell(
        rotor,
        rpm,
        f0,
        take(modes.rotating_hz),
        take(modes.damping_ratio),
        whirl,
        take(modes.mode_types()).astype(np.int8),
        take(modes.unstable),
        labels,
        system,
        modes,
        perm,
    )
    return out
