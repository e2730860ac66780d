"""Fast what-if queries: `Surrogate.load().predict(...)`, with a domain check, a 95 % band on
every answer, and exact re-solves where the band is wider than asked (verify=True).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from torchrotor.validation import as_float64, as_float64_numpy, snap_tensor

from .files import SHIPPED, read
from .network import FrequencyNetwork
from .targets import exact_branches, load_space

#: verify=True re-solves a query whose band (relative half-width) exceeds this, by default
VERIFY_TOLERANCE = 1e-3


class DomainError(ValueError):
    """A query outside the ranges the surrogate was trained on."""


@dataclass
class Prediction:
    """What Surrogate.predict answers; `...` is the query's shape (designs x speeds)."""

    frequencies_hz: torch.Tensor  #: (..., 2n) shaft view, signed: F1..Fn forward (> 0), B1..Bn backward (< 0)
    band: torch.Tensor  #: (..., 2n) relative half-width of the 95 % band (0 where verified)
    in_domain: torch.Tensor  #: (...) False where some input is outside the training ranges
    verified: torch.Tensor  #: (...) True where the exact solver answered (predict(verify=True))
    branches: tuple[str, ...]  #: the branch names, F1..Fn, B1..Bn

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

    def inputs(self, design: Mapping[str, object] | torch.Tensor, rpm=None) -> torch.Tensor:
        """Raw feature tensor (..., F) from a dict of design numbers (missing ones take the base
        rotor's value; arrays broadcast) and speeds, or from a tensor already in feature order."""
        if isinstance(design, (torch.Tensor, np.ndarray)):
            x = as_float64(design, device=self.device)
            if x.shape[-1] == len(self.features) - 1 and rpm is not None:
                # designs (..., F-1) times speeds (S,) -> (..., S, F)
                r = as_float64(rpm, device=self.device).reshape(-1)
                x = torch.cat(
                    [
                        x[..., None, :].expand(*x.shape[:-1], r.numel(), x.shape[-1]),
                        r.expand(*x.shape[:-1], r.numel())[..., None],
                    ],
                    dim=-1,
                )
            if x.shape[-1] != len(self.features):
                raise ValueError(
                    f"a tensor query needs {len(self.features)} columns ({', '.join(self.features)}), got {x.shape[-1]}"
                )
            return x
        unknown = set(design) - set(self.features)
        if unknown:
            raise ValueError(f"unknown design numbers {sorted(unknown)}; known: {', '.join(self.features)}")
        values = {**self.defaults, **{k: v for k, v in design.items() if k != "rpm"}}
        if rpm is None:
            rpm = design.get("rpm")
        if rpm is None:
            raise ValueError("give the speed: rpm=... or design['rpm']")
        cols = [as_float64(values[n], device=self.device) for n in self.features[:-1]]
        r = as_float64(rpm, device=self.device)
        # numpy's rule (torch.broadcast_shapes imports sympy on first use: 0.6 s of a whatif)
        shape = torch.Size(np.broadcast_shapes(*(tuple(c.shape) for c in cols)))
        cols = [c.expand(shape) for c in cols]
        if r.dim() and shape:  # designs x speeds
            cols = [c[..., None].expand(*shape, r.shape[-1]) for c in cols]
            r = r.expand(*shape, r.shape[-1])
        else:
            r = r.expand(np.broadcast_shapes(tuple(shape), tuple(r.shape)))
            cols = [c.expand(r.shape) for c in cols]
        return torch.stack([*cols, r], dim=-1)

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
    ) -> Prediction:
        """The branches for a dict {name: value or array} (+ rpm) or a (..., F) tensor.

        outside='raise' refuses a query outside the training ranges (DomainError naming the
        number and its range); outside='flag' answers and returns in_domain beside it.
        verify=True re-solves with the exact solver every query whose band exceeds `tolerance`
        (relative) or that lies outside the domain, and marks them in `verified`."""
        if outside not in ("raise", "flag"):
            raise ValueError(f"outside = {outside!r}: must be 'raise' or 'flag'")
        if not (isinstance(tolerance, (int, float)) and tolerance > 0):
            raise ValueError(f"tolerance = {tolerance!r}: must be a positive relative band (e.g. 1e-3)")
        x = self.inputs(design, rpm)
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
        return Prediction(f, band, ok, verified, self.branches)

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
            else as_float64_numpy(rpm)
        )
        p = self.predict(dict(design or {}), rpm=torch.as_tensor(rpm))
        if path is not None:
            from .plots import plot_campbell

            plot_campbell(self, rpm, p, path)
        return rpm, p
