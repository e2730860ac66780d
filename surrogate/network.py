"""The network of the surrogate, without Lightning (so a query never imports it): a small deep
ensemble of MLPs from normalised design numbers to log-frequencies, and its calibrated band.

Output parameterisation: the outputs are log |f| of the n lowest FORWARD and the n lowest
BACKWARD whirling modes (shaft view), standardised per branch with training statistics.
Frequencies scale as powers of the design numbers (f ~ sqrt(k/m)), so their logarithms vary
nearly linearly and on one scale for every branch, and a squared error in log f is a squared
RELATIVE error, the metric that matters.  Forward and backward branches cross each other all
over a Campbell diagram; split by whirl, the targets stay smooth through those crossings.  Two
branches of one direction can cross too, and the ascending targets then have a kink
(min(a, b) of two smooth lines); the network's outputs are sorted within each direction before
the loss, so it can learn the two smooth lines and let them cross, and the kink is exact.

Uncertainty: `members` networks, initialised apart and trained side by side on the same rows
(batched weights); their spread in log f, times a per-branch factor fitted on held-out
geometries (calibrate), is the 95 % band of each answer.
"""

from __future__ import annotations

import math

import torch
from torch import nn

#: the band a prediction carries: the central 95 % of the held-out errors
BAND = 0.95


class EnsembleMLP(nn.Module):
    """`members` independent MLPs in one module: weights (members, in, out), one batched matmul."""

    def __init__(self, n_inputs: int, n_outputs: int, hidden: int, layers: int, members: int):
        super().__init__()
        dims = [n_inputs] + [hidden] * layers + [n_outputs]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for a, b in zip(dims[:-1], dims[1:]):
            bound = 1 / math.sqrt(a)  # nn.Linear's default initialisation, drawn per member
            self.weights.append(nn.Parameter(torch.empty(members, a, b).uniform_(-bound, bound)))
            self.biases.append(nn.Parameter(torch.empty(members, 1, b).uniform_(-bound, bound)))

    def forward(self, z: torch.Tensor) -> torch.Tensor:
        """(N, in) -> (members, N, out)."""
        h = z.expand(self.weights[0].shape[0], *z.shape)
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            h = torch.baddbmm(b, h, w)
            if i < last:
                h = nn.functional.silu(h)
        return h


class FrequencyNetwork(nn.Module):
    """Raw features (design numbers, rpm) -> |f| of each branch and the band, float64 at the edges."""

    # buffers: normalisation statistics, which inputs are logged, the band's factor per branch
    log_mask: torch.Tensor
    x_mean: torch.Tensor
    x_std: torch.Tensor
    y_mean: torch.Tensor
    y_std: torch.Tensor
    band_scale: torch.Tensor

    def __init__(self, n_inputs: int, n_outputs: int, hidden: int, layers: int, members: int, log_features=None):
        super().__init__()
        self.sizes = {
            "n_inputs": n_inputs,
            "n_outputs": n_outputs,
            "hidden": hidden,
            "layers": layers,
            "members": members,
            "log_features": list(log_features or [False] * n_inputs),
        }
        # float32 inside (2x faster on a CPU, ample for a 1e-4 relative fit); float64 around it
        self.ensemble = EnsembleMLP(n_inputs, n_outputs, hidden, layers, members).to(torch.float32)
        self.register_buffer("log_mask", torch.tensor(log_features or [False] * n_inputs))
        self.register_buffer("x_mean", torch.zeros(n_inputs, dtype=torch.float64))
        self.register_buffer("x_std", torch.ones(n_inputs, dtype=torch.float64))
        self.register_buffer("y_mean", torch.zeros(n_outputs, dtype=torch.float64))
        self.register_buffer("y_std", torch.ones(n_outputs, dtype=torch.float64))
        self.register_buffer("band_scale", torch.full((n_outputs,), math.nan, dtype=torch.float64))

    def _features(self, x: torch.Tensor) -> torch.Tensor:
        return torch.where(self.log_mask, torch.log(x.clamp_min(1e-300)), x)

    def fit_normalisation(self, X: torch.Tensor, Y: torch.Tensor) -> None:
        f = self._features(X)
        self.x_mean.copy_(f.mean(0))
        self.x_std.copy_(f.std(0).clamp_min(1e-12))
        ly = torch.log(Y.abs())
        self.y_mean.copy_(ly.mean(0))
        self.y_std.copy_(ly.std(0).clamp_min(1e-12))

    def members_log(self, x: torch.Tensor) -> torch.Tensor:
        """Each member's log |f| (members, N, outputs) for raw features x (N, F), ascending within
        each whirl direction: the network's outputs are free to cross, the answer is sorted."""
        z = ((self._features(x) - self.x_mean) / self.x_std).to(torch.float32)
        y = self.ensemble(z).to(torch.float64) * self.y_std + self.y_mean
        n = y.shape[-1] // 2
        return torch.cat([y[..., :n].sort(-1).values, y[..., n:].sort(-1).values], -1)

    def loss(self, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        """Mean squared error of every member's sorted log |f| against log |y|, in units of each
        branch's spread over the training rows (a squared relative error, scaled)."""
        return (((self.members_log(x) - torch.log(y.abs())) / self.y_std) ** 2).mean()

    def log_frequencies(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(mean, spread) over the members of log |f| (N, outputs): spread is their standard deviation."""
        y = self.members_log(x)
        spread = y.std(0) if y.shape[0] > 1 else torch.zeros_like(y[0])
        return y.mean(0), spread

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """|f| (Hz) and the 95 % band's relative half-width, both (..., outputs), for raw x (..., F).

        The band is exp(scale * spread) - 1: the members' spread in log f times the calibrated
        factor (NaN before calibrate)."""
        shape = x.shape[:-1]
        mean, spread = self.log_frequencies(x.reshape(-1, x.shape[-1]))
        band = torch.expm1(self.band_scale * spread)
        return torch.exp(mean).reshape(*shape, -1), band.reshape(*shape, -1)

    @torch.no_grad()
    def calibrate(self, X: torch.Tensor, Y: torch.Tensor) -> None:
        """Per branch, the factor on the members' spread that makes the band hold BAND of the
        held-out errors |log |f_true| - mean| (X, Y: rows of geometries never trained on)."""
        mean, spread = self.log_frequencies(X)
        ratio = (torch.log(Y.abs()) - mean).abs() / spread.clamp_min(1e-12)
        self.band_scale.copy_(torch.quantile(ratio, BAND, dim=0))
