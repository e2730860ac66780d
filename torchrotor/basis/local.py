"""Local shaft admissible functions: piecewise polynomials on a mesh of the shaft.

Knots sit at every section boundary, disk and bearing; each span between knots is split into
`elements_per_span` equal elements.  On an element of length h, t = (x - x_e)/h in [0, 1]:

  bending v1: Hermite cubics, dofs v1 and h_n v1' at every node (C1: v1'' may jump, as
              E I v1'' must at a radius step), H = [1 - 3t^2 + 2t^3, t - 2t^2 + t^3,
              3t^2 - 2t^3, -t^2 + t^3] with the slope pieces times h / h_n;
  shear v2:   Lagrange quadratics, dofs v2 at the element ends and midpoint (C0: the shear
              strain v2' may jump, as the shear force does at a bearing or disk).

h_n, the length scale of a node's slope dof, is the mean of its elements' lengths, so every
function is O(1) and the mass matrix is well conditioned.  Nothing is constrained: the
rigid-body motions v1 = a + b x are in the basis.  Only the shear dof at x = 0 is left out:
a constant v2 = c is the same motion as v1 = c (v, v1' and v2' unchanged), so keeping it would
make the mass and stiffness singular (the paper's cosines likewise have zero mean).
"""
from __future__ import annotations

import numpy as np
import torch

from ..rotor import AXIAL_TOLERANCE

# Coefficients of t^0..t^3 of the Hermite cubics (value, slope, value, slope).
_HERMITE = torch.tensor([[1.0, 0.0, -3.0, 2.0],
                         [0.0, 1.0, -2.0, 1.0],
                         [0.0, 0.0, 3.0, -2.0],
                         [0.0, 0.0, -1.0, 1.0]], dtype=torch.float64)
# Coefficients of t^0..t^2 of the Lagrange quadratics on t = 0, 1/2, 1.
_LAGRANGE = torch.tensor([[1.0, -3.0, 2.0],
                          [0.0, 4.0, -4.0],
                          [0.0, -1.0, 2.0]], dtype=torch.float64)
# Gauss points per element: the mass integrand (cubic x cubic, rho A constant) has degree 6.
GAUSS_ORDER = 4


def _polynomials(coef: torch.Tensor, t: torch.Tensor, derivative: int) -> torch.Tensor:
    """d^k/dt^k of the polynomials with rows of coefficients `coef` at t (B, P) -> (n, B, P)."""
    n, degree = coef.shape[0], coef.shape[1] - 1
    coef = coef.to(t.device)
    out = t.new_zeros((n,) + t.shape)
    for p in range(derivative, degree + 1):
        falling = float(np.prod(np.arange(p - derivative + 1, p + 1)))  # p! / (p - k)!
        out = out + (falling * coef[:, p]).reshape(n, 1, 1) * t ** (p - derivative)
    return out


def shaft_knots(batch) -> torch.Tensor:
    """Section boundaries, disk and bearing positions of every member, sorted (B, K).

    A disk or bearing within the axial tolerance of another knot is merged into it.  Every
    member must end up with the same number of knots, since that fixes the basis size.
    """
    starts = batch.section_start.cpu().numpy()
    lengths = batch.length.cpu().numpy()
    points = torch.cat([batch.disk_position, batch.bearing_position], dim=1).cpu().numpy()
    rows = []
    for b in range(len(lengths)):
        knots = list(starts[b]) + [lengths[b]]
        tol = AXIAL_TOLERANCE * lengths[b]
        for p in sorted(points[b]):
            if min(abs(p - k) for k in knots) > tol:
                knots.append(p)
        rows.append(np.sort(knots))
    counts = [len(r) for r in rows]
    for b, n in enumerate(counts):
        if n != counts[0]:
            raise ValueError(
                f"basis.family = 'local': rotors[{b}] has {n} distinct knots (section boundaries, disks, "
                f"bearings) but rotors[0] has {counts[0]}; a disk or bearing coincides with another knot "
                f"in one of them. Batch only rotors whose knots coincide alike, or solve them separately.")
    return torch.tensor(np.stack(rows), dtype=torch.float64, device=batch.length.device)


class LocalShaftBasis:
    """Hermite-cubic bending and Lagrange-quadratic shear functions on a per-member mesh.

    `bending(x, k)` and `shear(x, k)` return d^k/dx^k of the functions at x (B, P) in 1/m^k,
    shape (B, n, P).  At a node the element to the right is used (the left one at x = S):
    values and slopes there are continuous, so either gives the same.
    """

    family = "local"

    def __init__(self, batch):
        self.elements_per_span = n = batch.basis.elements_per_span
        knots = shaft_knots(batch)
        span = knots[:, 1:] - knots[:, :-1]
        frac = torch.arange(n, dtype=torch.float64, device=knots.device) / n
        inner = knots[:, :-1, None] + span[:, :, None] * frac                  # (B, K - 1, n)
        self.knots = knots
        self.nodes = torch.cat([inner.flatten(1), knots[:, -1:]], dim=1)      # (B, E + 1)
        self.element_length = self.nodes[:, 1:] - self.nodes[:, :-1]          # (B, E)
        self.n_elements = self.element_length.shape[1]
        h = self.element_length
        self.slope_scale = torch.cat([h[:, :1], (h[:, 1:] + h[:, :-1]) / 2, h[:, -1:]], dim=1)
        self.n_bending = 2 * (self.n_elements + 1)
        self.n_shear = 2 * self.n_elements

    def _locate(self, x: torch.Tensor):
        """Element index e, local coordinate t and element length h of every point (B, P)."""
        x = x.to(torch.float64)
        e = torch.searchsorted(self.nodes[:, 1:-1].contiguous(), x.contiguous(), right=True)
        h = torch.gather(self.element_length, 1, e)
        t = (x - torch.gather(self.nodes, 1, e)) / h
        return e, t, h

    @staticmethod
    def _scatter(n_rows: int, index: torch.Tensor, values: torch.Tensor) -> torch.Tensor:
        """Place the element functions values (m, B, P) into rows index (m, B, P) of (B, n_rows, P)."""
        B, P = values.shape[1:]
        out = values.new_zeros(B, n_rows, P)
        return out.scatter_add_(1, index.permute(1, 0, 2), values.permute(1, 0, 2))

    def bending(self, x: torch.Tensor, derivative: int = 0) -> torch.Tensor:
        if not 0 <= derivative <= 3:
            raise ValueError(f"bending derivative must be 0..3, got {derivative}")
        e, t, h = self._locate(x)
        H = _polynomials(_HERMITE, t, derivative) / h**derivative
        # slope pieces: the unit-slope cubic is h H_1(t); its dof is h_n v1'
        H[1] = H[1] * h / torch.gather(self.slope_scale, 1, e)
        H[3] = H[3] * h / torch.gather(self.slope_scale, 1, e + 1)
        index = 2 * e + torch.arange(4, device=e.device).reshape(4, 1, 1)
        return self._scatter(self.n_bending, index, H)

    def shear(self, x: torch.Tensor, derivative: int = 0) -> torch.Tensor:
        if not 0 <= derivative <= 2:
            raise ValueError(f"shear derivative must be 0..2, got {derivative}")
        e, t, h = self._locate(x)
        N = _polynomials(_LAGRANGE, t, derivative) / h**derivative
        index = 2 * e + torch.arange(3, device=e.device).reshape(3, 1, 1)
        # Lagrange node 0 (x = 0) carries no dof, see the module docstring
        return self._scatter(self.n_shear + 1, index, N)[:, 1:]

    def quadrature(self, batch, order: int = GAUSS_ORDER):
        """Gauss nodes x (B, Q), weights w (B, Q) and section index (B, Q), `order` per element.

        Exact for every shaft integral: the section properties are constant on an element
        (knots at the section boundaries) and the integrands are polynomials of degree <= 6.
        """
        t, wt = np.polynomial.legendre.leggauss(order)
        dev = self.nodes.device
        t = torch.tensor((t + 1) / 2, dtype=torch.float64, device=dev)
        wt = torch.tensor(wt / 2, dtype=torch.float64, device=dev)
        h = self.element_length
        x = (self.nodes[:, :-1, None] + h[..., None] * t).flatten(1)
        w = (h[..., None] * wt).flatten(1)
        middle = (self.nodes[:, :-1] + self.nodes[:, 1:]) / 2
        sec = torch.searchsorted(batch.section_start.contiguous(), middle.contiguous(), right=True) - 1
        sec = sec.clamp(0, batch.section_start.shape[1] - 1)
        return x, w, sec.repeat_interleave(order, dim=1)
