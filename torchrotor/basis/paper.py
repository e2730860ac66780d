"""The paper's shaft admissible functions (section 4.1).

Bending: free-free Euler-Bernoulli beam modes Y_1 = 1, Y_2 = sqrt(12)(xi - 1/2) and
Y_i = cosh(l xi) + cos(l xi) - sigma (sinh(l xi) + sin(l xi)), cos(l) cosh(l) = 1.
Shear: sqrt(2) cos(i pi xi), i = 1, 2, ...  (xi = x/S).

All functions are orthonormal on [0, 1] in xi.  The hyperbolic part is evaluated as
q e^{l(xi - 1)} + (1 + sigma)/2 e^{-l xi}, whose terms stay O(1) for every order,
instead of cosh - sigma sinh, which loses all digits near xi = 1 once e^l ~ 1e16.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import torch
from scipy.optimize import brentq

from ..quadrature import section_rule


@cache
def free_free_roots(n_elastic: int) -> tuple[float, ...]:
    """First roots l_1 < l_2 < ... of cos(l) cosh(l) = 1 (l > 0), near (n + 1/2) pi."""
    roots = []
    for n in range(1, n_elastic + 1):
        guess = (n + 0.5) * np.pi
        # cos(l) = sech(l): the sech form has no overflow.
        f = lambda lam: np.cos(lam) - 1.0 / np.cosh(lam)  # noqa: E731
        roots.append(brentq(f, guess - 0.4, guess + 0.4, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200))
    return tuple(roots)


def _elastic_coefficients(lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sigma and q = (1 - sigma) e^l / 2, both written without e^{+l}."""
    em = np.exp(-lam)
    den = 1.0 - em * em - 2.0 * em * np.sin(lam)
    sigma = (1.0 + em * em - 2.0 * em * np.cos(lam)) / den
    q = (np.cos(lam) - np.sin(lam) - em) / den
    return sigma, q


class FreeFreeBending:
    """Free-free beam functions Y_1..Y_n of xi = x/S, with xi-derivatives up to 2 (or 3)."""

    def __init__(self, n: int):
        if n < 1:
            raise ValueError(f"bending basis size must be >= 1, got {n}")
        self.n = n
        lam = np.array(free_free_roots(max(n - 2, 0)), dtype=np.float64)
        sigma, q = _elastic_coefficients(lam)
        self.lam = torch.tensor(lam, dtype=torch.float64)
        self.sigma = torch.tensor(sigma, dtype=torch.float64)
        self.q = torch.tensor(q, dtype=torch.float64)

    def __call__(self, xi: torch.Tensor, derivative: int = 0) -> torch.Tensor:
        """Values (or xi-derivatives) at xi (any shape) -> shape (*xi.shape[:-1], n, xi.shape[-1])."""
        xi = xi.to(torch.float64)
        out = []
        ones = torch.ones_like(xi)
        rigid = [
            ones if derivative == 0 else 0 * xi,
            np.sqrt(12.0) * (xi - 0.5) if derivative == 0 else (np.sqrt(12.0) * ones if derivative == 1 else 0 * xi),
        ]
        out.extend(rigid[: self.n])
        if self.n > 2:
            dev = xi.device
            lam, sig, q = (t.to(dev).reshape((-1,) + (1,) * xi.dim()) for t in (self.lam, self.sigma, self.q))
            z = lam * xi
            grow = q * torch.exp(z - lam)  # (1 - sigma)/2 e^{z}
            decay = 0.5 * (1.0 + sig) * torch.exp(-z)  # (1 + sigma)/2 e^{-z}
            c, s = torch.cos(z), torch.sin(z)
            if derivative == 0:
                y = grow + decay + c - sig * s
            elif derivative == 1:
                y = lam * (grow - decay - s - sig * c)
            elif derivative == 2:
                y = lam**2 * (grow + decay - c + sig * s)
            elif derivative == 3:
                y = lam**3 * (grow - decay + s + sig * c)
            else:
                raise ValueError("derivative must be 0..3")
            out.extend(y.unbind(0))
        return torch.stack(out, dim=-2)


class CosineShear:
    """Shear functions sqrt(2) cos(i pi xi), i = 1..n, and their xi-derivatives."""

    def __init__(self, n: int):
        if n < 0:
            raise ValueError(f"shear basis size must be >= 0, got {n}")
        self.n = n

    def __call__(self, xi: torch.Tensor, derivative: int = 0) -> torch.Tensor:
        xi = xi.to(torch.float64)
        k = torch.arange(1, self.n + 1, dtype=torch.float64, device=xi.device) * np.pi
        k = k.reshape((-1,) + (1,) * xi.dim())
        z = k * xi
        if derivative == 0:
            y = np.sqrt(2.0) * torch.cos(z)
        elif derivative == 1:
            y = -np.sqrt(2.0) * k * torch.sin(z)
        elif derivative == 2:
            y = -np.sqrt(2.0) * k**2 * torch.cos(z)
        else:
            raise ValueError("derivative must be 0..2")
        return torch.movedim(y, 0, -2) if self.n else xi.new_zeros(xi.shape[:-1] + (0, xi.shape[-1]))


class PaperShaftBasis:
    """The paper's global shaft functions for a batch of shafts of lengths S (B,).

    `bending(x, k)` and `shear(x, k)` return d^k/dx^k of the functions at x (B, P) in 1/m^k,
    shape (B, n, P).
    """

    family = "paper"

    def __init__(self, n_bending: int, n_shear: int, length: torch.Tensor):
        self.n_bending, self.n_shear = n_bending, n_shear
        self.length = length
        self._bending = FreeFreeBending(n_bending)
        self._shear = CosineShear(n_shear)

    def _eval(self, fun, x: torch.Tensor, derivative: int) -> torch.Tensor:
        S = self.length[:, None]
        return fun(x / S, derivative) / S[:, None] ** derivative

    def bending(self, x: torch.Tensor, derivative: int = 0) -> torch.Tensor:
        return self._eval(self._bending, x, derivative)

    def shear(self, x: torch.Tensor, derivative: int = 0) -> torch.Tensor:
        return self._eval(self._shear, x, derivative)

    def quadrature(self, batch, order: int | None = None):
        """Gauss nodes x (B, Q), weights w (B, Q) and section index (B, Q) for the shaft integrals.

        The functions are smooth, so each section is split into equal parts, enough for the
        highest wave number on any section.
        """
        order = order or 16
        n_sub = 2 + (self.n_bending + self.n_shear) // 3
        return section_rule(batch.section_start, batch.section_end, n_sub, order)
