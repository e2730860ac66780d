"""Fast what-if queries: `Surrogate.load().predict(...)`, with a domain check, a 95 % band on
every answer, and exact re-solves where the band is wider than asked (verify=True).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from torchrotor.validation import as_float64, real_values, snap_tensor, speeds

from .files import SHIPPED, read
from .network import FrequencyNetwork
from .targets import exact_branches, load_space

#: verify=True re-solves a query whose band (relative half-width) exceeds this, by default
VERIFY_TOLERANCE = 1e-3
#: how designs meet speeds (Surrogate.predict's pairing=)
PAIRINGS = ("outer", "paired")
#: queries an implicit outer product (pairing=None) may make; above it, pairing="outer" must be explicit
OUTER_LIMIT = 1_000_000


class DomainError(ValueError):
    """A query outside the ranges the surrogate was trained on."""


@dataclass
class Prediction:
    """What Surrogate.predict answers; `...` is the query's shape: designs' shape + speeds' shape
    where `pairing` is "outer", their broadcast (numpy's rule) where it is "paired"."""

    frequencies_hz: torch.Tensor  #: (..., 2n) shaft view, signed: F1..Fn forward (> 0), B1..Bn backward (< 0)
    band: torch.Tensor  #: (..., 2n) relative half-width of the 95 % band (0 where verified)
    in_domain: torch.Tensor  #: (...) False where some input is outside the training ranges
    verified: torch.Tensor  #: (...) True where the exact solver answered (predict(verify=True))
    branches: tuple[str, ...]  #: the branch names, F1..Fn, B1..Bn
    pairing: str = "outer"  #: "outer" (every design at every speed) or "paired" (design i at speed i)

    @property
    def forward_hz(self) -> torch.Tensor:
        """(..., n) the forward branches F1..Fn, Hz."""
        return self.frequencies_hz[..., : len(self.branches) // 2]

    @property
    def backward_hz(self) -> torch.Tensor:
        """(..., n) the backward branches B1..Bn, Hz (negative: the shaft view's sign of whirl)."""
        return self.frequencies_hz[..., len(self.branches) // 2 :]

    @property
    def band_hz(self) -> torch.Tensor:
        """(..., 2n) the 95 % band's half-width in Hz."""
        return self.frequencies_hz.abs() * self.band


class Surrogate:
    """A trained network with what it needs to answer: design space, features, ranges."""

    def __init__(self, network: FrequencyNetwork, meta: dict, device="cpu"):
        self.network = network.to(device).eval()
        self.meta = meta
        self.device = torch.device(device)
        self.space = load_space(meta)
        self.features = list(meta["features"])
        self.branches = tuple(meta["branches"])
        lows = [p.low for p in self.space.parameters] + [self.space.speed.rpm_low]
        highs = [p.high for p in self.space.parameters] + [self.space.speed.rpm_high]
        self.low = torch.tensor(lows, dtype=torch.float64, device=self.device)
        self.high = torch.tensor(highs, dtype=torch.float64, device=self.device)
        rotor = self.space.rotor
        self.defaults = {
            p.name: 1.0
            if p.scale
            else float(rotor.get(p.paths[0]) if "[*]" not in p.paths[0] else rotor.get(p.paths[0])[0])
            for p in self.space.parameters
        }

    @classmethod
    def load(cls, path: str | Path | None = None, device="cpu") -> Surrogate:
        """The shipped model (path=None: SHIPPED, trained on data/design_spaces/turbine_generator.toml),
        a file of surrogate.files.export or a train.py checkpoint."""
        network, meta = read(SHIPPED if path is None else path)
        return cls(network, meta, device)

    @property
    def n_per_whirl(self) -> int:
        """How many branches of each whirl direction the network predicts."""
        return len(self.branches) // 2

    def inputs(self, design: Mapping[str, object] | torch.Tensor, rpm=None, pairing: str | None = None) -> torch.Tensor:
        """Raw feature tensor (..., F) from a dict of design numbers (missing ones take the base
        rotor's value; arrays broadcast) and speeds, or from a tensor already in feature order
        (..., F) or of the design numbers alone (..., F-1) with speeds; `pairing` as `predict`'s."""
        return self._query(design, rpm, pairing)[0]

    def _query(self, design, rpm, pairing: str | None) -> tuple[torch.Tensor, str]:
        """(features (..., F), the pairing applied) of a query; every number checked by name."""
        if pairing is not None and pairing not in PAIRINGS:
            raise ValueError(f"pairing = {pairing!r}: must be 'outer', 'paired' or None (see Surrogate.predict)")
        if isinstance(design, (torch.Tensor, np.ndarray)):
            self._refuse_nan_columns(design)
            x = real_values(design, "design", self.device)
            if x.dim() == 0 or x.shape[-1] not in (len(self.features) - 1, len(self.features)):
                raise ValueError(
                    f"a tensor query needs {len(self.features)} columns ({', '.join(self.features)}),"
                    f" or {len(self.features) - 1} with rpm=; got shape {tuple(x.shape)}"
                )
            if x.shape[-1] == len(self.features):
                if rpm is not None:
                    raise ValueError(f"rpm = {rpm!r}: this tensor has its speed column already (its last, rpm)")
                return x, "paired"
            if rpm is None:
                raise ValueError(f"give the speed: a tensor of the design numbers ({x.shape[-1]} columns) needs rpm=")
            return _combine(list(x.unbind(-1)), speeds(rpm, "rpm", device=self.device), pairing)
        unknown = set(design) - set(self.features)
        if unknown:
            raise ValueError(f"unknown design numbers {sorted(unknown)}; known: {', '.join(self.features)}")
        values = {**self.defaults, **{k: v for k, v in design.items() if k != "rpm"}}
        if rpm is None:
            rpm = design.get("rpm")
        if rpm is None:
            raise ValueError("give the speed: rpm=... or design['rpm']")
        cols = [real_values(values[n], n, self.device) for n in self.features[:-1]]
        # numpy's rule (torch.broadcast_shapes imports sympy on first use: 0.6 s of a whatif)
        try:
            shape = torch.Size(np.broadcast_shapes(*(tuple(c.shape) for c in cols)))
        except ValueError:
            shapes = ", ".join(f"{n} {tuple(c.shape)}" for n, c in zip(self.features, cols) if c.dim())
            raise ValueError(f"the design numbers' arrays do not broadcast together: {shapes}") from None
        return _combine([c.expand(shape) for c in cols], speeds(rpm, "rpm", device=self.device), pairing)

    def _refuse_nan_columns(self, table) -> None:
        """A NaN in a tensor query, named by its column (the feature) and its query's index."""
        try:
            x = as_float64(table, device="cpu")
        except (TypeError, ValueError, RuntimeError):
            return  # not numbers: real_values names it
        if x.dim() and x.shape[-1] in (len(self.features) - 1, len(self.features)) and bool(x.isnan().any()):
            at = x.isnan().nonzero()[0].tolist()
            raise ValueError(f"{self.features[at[-1]]} = nan: NaN (not a number), in query {tuple(at[:-1])}")

    def domain(self, x: torch.Tensor) -> torch.Tensor:
        """(...,) True where every feature of x (..., F) lies within the training ranges (up to the
        round-off of their ends: a float32 1.705 is in [1.395, 1.705]; torchrotor.validation.snap)."""
        return ~snap_tensor(as_float64(x, device=self.device), self.low, self.high)[1].any(-1)

    def _refuse_outside(self, x: torch.Tensor) -> None:
        bad = ~((x >= self.low) & (x <= self.high))
        j = int(bad.reshape(-1, x.shape[-1]).any(0).nonzero()[0])
        v = x.reshape(-1, x.shape[-1])[bad.reshape(-1, x.shape[-1])[:, j], j][0].item()
        raise DomainError(
            f"{self.features[j]} = {v:g} is outside the training range "
            f"[{self.low[j].item():g}, {self.high[j].item():g}]; pass outside='flag' to answer anyway"
        )

    @torch.no_grad()
    def predict(
        self,
        design: Mapping[str, object] | torch.Tensor,
        rpm=None,
        outside: str = "raise",
        verify: bool = False,
        tolerance: float = VERIFY_TOLERANCE,
        pairing: str | None = None,
    ) -> Prediction:
        """The branches for a dict {name: value or array} (+ rpm), a (..., F-1) tensor of design
        numbers (+ rpm) or a (..., F) tensor of whole queries.

        pairing: how an array of designs (shape D) meets an array of speeds (shape S).
        "outer": every design at every speed, shape D + S; "paired": design i at speed i, the
        two broadcast by numpy's rule (equal shapes pair element by element).  None (default):
        the outer product where that is the only reading (one design, one speed, or shapes that
        do not broadcast), up to OUTER_LIMIT queries; refused, naming both readings, where both
        exist (1000 designs and 1000 speeds: 1000 pairs or 1e6 queries?) or the outer product
        is larger.  `Prediction.pairing` says which was made.

        outside='raise' refuses a query outside the training ranges (DomainError naming the
        number and its range); outside='flag' answers and returns in_domain beside it.
        verify=True re-solves with the exact solver every query whose band exceeds `tolerance`
        (relative) or that lies outside the domain, and marks them in `verified`."""
        if outside not in ("raise", "flag"):
            raise ValueError(f"outside = {outside!r}: must be 'raise' or 'flag'")
        if not (isinstance(tolerance, (int, float)) and tolerance > 0):
            raise ValueError(f"tolerance = {tolerance!r}: must be a positive relative band (e.g. 1e-3)")
        x, pairing = self._query(design, rpm, pairing)
        # values just past a range's end by round-off (float32 inputs) are moved onto it
        x, off = snap_tensor(x, self.low, self.high)
        ok = ~off.any(-1)
        if outside == "raise" and not bool(ok.all()):
            self._refuse_outside(x)
        magnitude, band = self.network(x)
        sign = torch.ones(len(self.branches), dtype=torch.float64, device=self.device)
        sign[self.n_per_whirl :] = -1.0
        f = magnitude * sign
        verified = torch.zeros(x.shape[:-1], dtype=torch.bool, device=self.device)
        if verify:
            verified = (band.amax(-1) > tolerance) | ~ok
            self._resolve(x, f, band, verified)
        return Prediction(f, band, ok, verified, self.branches, pairing)

    def _resolve(self, x: torch.Tensor, f: torch.Tensor, band: torch.Tensor, which: torch.Tensor) -> None:
        """Overwrite f and band (in place) with the exact solver's answer where `which`."""
        rows = which.reshape(-1).nonzero().squeeze(-1)
        if rows.numel() == 0:
            return
        flat_x, flat_f, flat_band = (
            x.reshape(-1, x.shape[-1]),
            f.reshape(-1, f.shape[-1]),
            band.reshape(-1, band.shape[-1]),
        )
        designs, group = torch.unique(flat_x[rows, :-1], dim=0, return_inverse=True)
        for d in range(len(designs)):
            members = rows[group == d]
            speeds = flat_x[members, -1].cpu().numpy()
            exact, _ = exact_branches(self.space, designs[d : d + 1].cpu().numpy(), speeds[None], self.n_per_whirl)
            flat_f[members] = torch.as_tensor(exact[0], dtype=torch.float64, device=self.device)
            flat_band[members] = 0.0

    def campbell(self, design: Mapping[str, object] | None = None, rpm=None, path=None):
        """(rpm, Prediction) of one design over a speed range; with path=, a Campbell diagram:
        forward branches solid, backward dashed, each with its 95 % band, and the 1X line."""
        rpm = (
            np.linspace(self.space.speed.rpm_low, self.space.speed.rpm_high, 61)
            if rpm is None
            else speeds(rpm, "rpm").numpy()
        )
        p = self.predict(dict(design or {}), rpm=torch.as_tensor(rpm))
        if path is not None:
            from .plots import plot_campbell

            plot_campbell(self, rpm, p, path)
        return rpm, p


def _combine(cols: list[torch.Tensor], rpm: torch.Tensor, pairing: str | None) -> tuple[torch.Tensor, str]:
    """Design columns (each of shape D) and speeds (shape S) as features (..., F), and the pairing
    applied (Surrogate.predict's rule)."""
    D, S = tuple(cols[0].shape), tuple(rpm.shape)
    try:
        paired = tuple(np.broadcast_shapes(D, S))
    except ValueError:
        paired = None
    if pairing is None and D and S:
        n_d, n_s = math.prod(D), math.prod(S)
        if n_d > 1 and n_s > 1 and paired is not None:
            raise ValueError(
                f"designs of shape {D} and speeds of shape {S}: pass pairing='paired' (design i at speed i,"
                f" shape {paired}) or pairing='outer' (every design at every speed, shape {D + S})"
            )
        if n_d * n_s > OUTER_LIMIT:
            raise ValueError(
                f"{n_d} designs x {n_s} speeds make {n_d * n_s} queries (more than {OUTER_LIMIT}):"
                " pass pairing='outer' to make them all"
            )
    if pairing == "paired":
        if paired is None:
            raise ValueError(f"pairing='paired': designs of shape {D} and speeds of shape {S} do not broadcast")
        return torch.stack([*(c.expand(paired) for c in cols), rpm.expand(paired)], dim=-1), "paired"
    shape = D + S  # the outer product (one design or one speed: the same as pairing them)
    cols = [c.reshape(D + (1,) * len(S)).expand(shape) for c in cols]
    return torch.stack([*cols, rpm.reshape((1,) * len(D) + S).expand(shape)], dim=-1), "outer"
