"""Fast what-if queries: `Surrogate.load(ckpt).predict(...)`, with a domain check."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from torchrotor.validation import as_float64, as_float64_numpy, snap_tensor

from .data import load_space
from .model import FrequencySurrogate


class DomainError(ValueError):
    """A query outside the ranges the surrogate was trained on."""


@dataclass
class Prediction:
    """What Surrogate.predict answers."""

    frequencies_hz: torch.Tensor  # (..., n_modes) the n lowest |shaft-view frequencies|, ascending
    in_domain: torch.Tensor  # (...) False where some input is outside the training ranges


class Surrogate:
    """A trained FrequencySurrogate with what it needs to answer: design space, features, ranges."""

    def __init__(self, model: FrequencySurrogate, meta: dict, device="cpu"):
        self.model = model.to(device).eval()
        self.meta = meta
        self.device = torch.device(device)
        self.space = load_space(meta)
        self.features = list(meta["features"])
        lows = [p.low for p in self.space.parameters] + [self.space.speed.rpm_low]
        highs = [p.high for p in self.space.parameters] + [self.space.speed.rpm_high]
        self.low = torch.tensor(lows, dtype=torch.float64, device=self.device)
        self.high = torch.tensor(highs, dtype=torch.float64, device=self.device)
        rotor = self.space.rotor
        self.defaults = {
            p.name: float(rotor.get(p.paths[0]) if "[*]" not in p.paths[0] else rotor.get(p.paths[0])[0])
            for p in self.space.parameters
        }

    @classmethod
    def load(cls, path: str | Path, device="cpu") -> Surrogate:
        """Read a checkpoint written by train.py (it carries its design space and normalisation)."""
        ckpt = torch.load(path, map_location=device, weights_only=False)
        if "torchrotor_surrogate" not in ckpt:
            raise ValueError(f"{path}: not a torchrotor surrogate checkpoint (no design space inside)")
        import inspect

        allowed = inspect.signature(FrequencySurrogate.__init__).parameters
        model = FrequencySurrogate(**{k: v for k, v in ckpt["hyper_parameters"].items() if k in allowed})
        model.load_state_dict(ckpt["state_dict"])
        model.meta = ckpt["torchrotor_surrogate"]
        return cls(model, model.meta, device)

    @property
    def n_modes(self) -> int:
        """How many of the lowest frequencies the network predicts."""
        return int(self.meta["n_modes"])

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
        shape = torch.broadcast_shapes(*(c.shape for c in cols))
        cols = [c.expand(shape) for c in cols]
        if r.dim() and shape:  # designs x speeds
            cols = [c[..., None].expand(*shape, r.shape[-1]) for c in cols]
            r = r.expand(*shape, r.shape[-1])
        else:
            r = r.expand(torch.broadcast_shapes(shape, r.shape))
            cols = [c.expand(r.shape) for c in cols]
        return torch.stack([*cols, r], dim=-1)

    def domain(self, x: torch.Tensor) -> torch.Tensor:
        """(...,) True where every feature of x (..., F) lies within the training ranges (up to the
        round-off of their ends: a float32 1.705 is in [1.395, 1.705]; torchrotor.validation.snap)."""
        return ~snap_tensor(as_float64(x, device=self.device), self.low, self.high)[1].any(-1)

    @torch.no_grad()
    def predict(self, design: Mapping[str, object] | torch.Tensor, rpm=None, outside: str = "raise") -> Prediction:
        """Frequencies for a dict {name: value or array} (+ rpm) or a (..., F) tensor.

        outside='raise' refuses a query outside the training ranges (DomainError naming the
        number and its range); outside='flag' answers and returns in_domain beside it."""
        x = self.inputs(design, rpm)
        # values just past a range's end by round-off (float32 inputs) are moved onto it
        x, off = snap_tensor(x, self.low, self.high)
        ok = ~off.any(-1)
        if outside == "raise" and not bool(ok.all()):
            bad = ~((x >= self.low) & (x <= self.high))
            j = int(bad.reshape(-1, x.shape[-1]).any(0).nonzero()[0])
            v = x.reshape(-1, x.shape[-1])[bad.reshape(-1, x.shape[-1])[:, j], j][0].item()
            raise DomainError(
                f"{self.features[j]} = {v:g} is outside the training range "
                f"[{self.low[j].item():g}, {self.high[j].item():g}]; pass outside='flag' to answer anyway"
            )
        if outside not in ("raise", "flag"):
            raise ValueError(f"outside = {outside!r}: must be 'raise' or 'flag'")
        return Prediction(self.model(x), ok)

    def campbell(self, design: Mapping[str, object] | None = None, rpm=None, path=None):
        """(rpm, frequencies (S, n)) of one design over a speed range; a figure with path=."""
        rpm = (
            np.linspace(self.space.speed.rpm_low, self.space.speed.rpm_high, 61)
            if rpm is None
            else as_float64_numpy(rpm)
        )
        f = self.predict(dict(design or {}), rpm=torch.as_tensor(rpm)).frequencies_hz.cpu().numpy()
        if path is not None:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt

            fig, ax = plt.subplots(figsize=(6.5, 5))
            ax.plot(rpm, f, color="tab:blue", lw=1.2)
            ax.plot(rpm, rpm / 60, "k--", lw=0.8, label="1X")
            ax.set_xlabel("spin speed (rpm)")
            ax.set_ylabel("|shaft-view frequency| (Hz)")
            ax.set_title("surrogate Campbell diagram")
            ax.legend()
            fig.savefig(path, dpi=130, bbox_inches="tight")
            plt.close(fig)
        return rpm, f
