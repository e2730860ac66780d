"""Local shaft admissible functions: piecewise polynomials on a mesh of the shaft.

Knots sit at every section boundary, disk, bearing and extra knot (`basis.extra_knots`: where a
load acts, so that the shear force's jump there falls on a node); each span between knots is
split into equal elements, as many as `elements_per_span` says for that span (basis/refine.py
chooses them for a tolerance when the rotor file does not).  On an element of length h,
t = (x - x_e)/h in [0, 1]:

  bending v1 (degree p1, C1): the Hermite cubics (dofs v1 and h_n v1' at each node) plus
      p1 - 3 bubbles whose t-curvature is the Legendre polynomial P_j(2t - 1), j = 2..p1 - 2
      (zero value and slope at both ends).  C1 lets v1'' jump, as E I v1'' must at a step.
  shear v2 (degree p2, C0): the linear hats (dof v2 at each node) plus p2 - 1 bubbles whose
      t-derivative is P_j(2t - 1), j = 1..p2 - 1.  C0 lets the shear strain v2' jump, as the
      shear force does at a bearing or a disk.

h_n, the length scale of a node's slope dof, is the mean of its elements' lengths and every
bubble peaks at 1, so all functions are O(1) and the mass matrix is well scaled.  Nothing is
constrained: the rigid-body motions v1 = a + b x are in the basis, as its first two
functions (in place of the end nodes' value functions: the same span).  Only the shear dof at
x = 0 is left out: a constant v2 = c is the same motion as v1 = c (v, v1' and v2' unchanged),
so keeping it would make the mass and stiffness singular (the paper's cosines have zero mean
for the same reason).  docs/local-basis.md has the derivation and the choice of degrees.
"""

from __future__ import annotations

import functools

import numpy as np
import torch

from ..model import AXIAL_TOLERANCE

BENDING_DEGREE = 5
SHEAR_DEGREE = 4


@functools.cache  # the same few (degree, integrations) for every rotor: once per process
def _bubbles(degree: int, integrations: int) -> tuple[np.ndarray, ...]:
    """Monomial coefficients in t of the bubbles of one element, each scaled to peak at 1."""
    P = np.polynomial
    grid = np.linspace(0.0, 1.0, 2001)
    out = []
    for j in range(integrations, degree - integrations + 1):
        b = P.Legendre.basis(j, domain=[0, 1]).convert(kind=P.Polynomial).integ(integrations, lbnd=0)
        coef = b.coef / np.abs(b(grid)).max()
        coef.setflags(write=False)
        out.append(coef)
    return tuple(out)


def _table(rows: list, degree: int) -> torch.Tensor:
    """Coefficient rows, zero-padded to degree + 1 columns (n, degree + 1)."""
    out = np.zeros((len(rows), degree + 1))
    for i, r in enumerate(rows):
        out[i, : len(r)] = r
    return torch.tensor(out, dtype=torch.float64)


def bending_shapes(degree: int) -> torch.Tensor:
    """Element functions: value, slope (per unit h) at t = 0, value, slope at t = 1, bubbles."""
    if degree < 3:
        raise ValueError(f"bending degree must be >= 3 (C1 needs the Hermite cubics), got {degree}")
    hermite = [[1.0, 0.0, -3.0, 2.0], [0.0, 1.0, -2.0, 1.0], [0.0, 0.0, 3.0, -2.0], [0.0, 0.0, -1.0, 1.0]]
    return _table(hermite + list(_bubbles(degree, 2)), degree)


def shear_shapes(degree: int) -> torch.Tensor:
    """Element functions: hat at t = 0, hat at t = 1, bubbles."""
    if degree < 1:
        raise ValueError(f"shear degree must be >= 1, got {degree}")
    return _table([[1.0, -1.0], [0.0, 1.0]] + list(_bubbles(degree, 1)), degree)


def _polynomials(coef: torch.Tensor, t: torch.Tensor, derivative: int) -> torch.Tensor:
    """d^k/dt^k of the polynomials with coefficient rows `coef` at t (B, P) -> (n, B, P)."""
    n, degree = coef.shape[0], coef.shape[1] - 1
    coef = coef.to(t.device)
    out = t.new_zeros((n,) + t.shape)
    for p in range(derivative, degree + 1):
        falling = float(np.prod(np.arange(p - derivative + 1, p + 1)))  # p! / (p - k)!
        out = out + (falling * coef[:, p]).reshape(n, 1, 1) * t ** (p - derivative)
    return out


def section_under(batch, points: torch.Tensor) -> torch.Tensor:
    """Index of the section under the middle of each interval between sorted points (B, P - 1)."""
    middle = (points[:, 1:] + points[:, :-1]) / 2
    sec = torch.searchsorted(batch.section_start.contiguous(), middle.contiguous(), right=True) - 1
    return sec.clamp(0, batch.section_start.shape[1] - 1)


def _knots(start: np.ndarray, length: float, points) -> np.ndarray:
    """Section starts, the shaft's end and `points`, each merged into a knot within the axial tolerance."""
    knots = list(start) + [length]
    tol = AXIAL_TOLERANCE * length
    for p in sorted(points):
        if min(abs(p - k) for k in knots) > tol:
            knots.append(p)
    return np.sort(knots)


def shaft_knots(batch, extra: bool = True) -> torch.Tensor:
    """Section boundaries, disk, bearing and point-mass positions and the basis's `extra_knots` (extra=False:
    not those) of every member, sorted (B, K).

    A point within the axial tolerance of another knot is merged into it.  Every member must
    end up with the same number of knots, since that fixes the basis size.
    """
    starts = batch.section_start.cpu().numpy()
    lengths = batch.length.cpu().numpy()
    points = torch.cat([batch.disk_position, batch.bearing_position, batch.mass_position], dim=1).cpu().numpy()
    more = list(batch.basis.extra_knots or ()) if extra else []
    rows = [_knots(starts[b], lengths[b], list(points[b]) + more) for b in range(len(lengths))]
    counts = [len(r) for r in rows]
    for b, n in enumerate(counts):
        if n != counts[0]:
            raise ValueError(
                f"basis.family = 'local': rotors[{b}] has {n} distinct knots (section boundaries, disks, "
                f"bearings, extra_knots) but rotors[0] has {counts[0]}, so their bases differ in size: a disk, "
                f"bearing or extra knot coincides with another knot in one of them. Solve such rotors in "
                f"separate batches."
            )
    return torch.tensor(np.stack(rows), dtype=torch.float64, device=batch.length.device)


def split_counts(batch, counts: tuple[int, ...], knots: torch.Tensor) -> tuple[int, ...]:
    """Elements per span of `knots` (B, K) from `counts`, given per span of the rotor's own knots
    (without `extra_knots`): an own span cut by extra knots shares its elements by length, each
    piece at least one (the largest any member needs)."""
    own = shaft_knots(batch, extra=False)
    mid = (knots[:, 1:] + knots[:, :-1]) / 2
    parent = (torch.searchsorted(own.contiguous(), mid.contiguous(), right=True) - 1).clamp(0, own.shape[1] - 2)
    n = torch.tensor(counts, dtype=torch.float64, device=knots.device)[parent]
    share = (knots[:, 1:] - knots[:, :-1]) / torch.gather(own[:, 1:] - own[:, :-1], 1, parent)
    return tuple(int(v) for v in torch.ceil(n * share - 1e-6).clamp_min(1).amax(0).tolist())


class LocalShaftBasis:
    """Piecewise-polynomial bending (C1) and shear (C0) functions on a per-member mesh.

    `bending(x, k)` and `shear(x, k)` return d^k/dx^k of the functions at x (B, P) in 1/m^k,
    shape (B, n, P).  At a node the element to the right is used (the left one at x = S);
    the bending value and slope and the shear value are continuous there, so either is the same.
    Bending dofs: [1, 2x/S - 1, then node by node: value, h_n slope, the bubbles of the element
    to its right], less the two end values; shear dofs: node by node, hat then bubbles.
    """

    family = "local"

    def __init__(
        self, batch, elements_per_span=None, bending_degree: int = BENDING_DEGREE, shear_degree: int = SHEAR_DEGREE
    ):
        knots = shaft_knots(batch)
        spans = knots.shape[1] - 1
        counts = batch.basis.elements_per_span if elements_per_span is None else elements_per_span
        if counts is None:
            raise ValueError("LocalShaftBasis needs elements per span (basis.refine chooses them)")
        if isinstance(counts, int):
            counts = (counts,) * spans
        elif batch.basis.extra_knots and len(counts) == shaft_knots(batch, extra=False).shape[1] - 1 != spans:
            counts = split_counts(batch, tuple(counts), knots)  # given per span of the rotor's own knots
        if len(counts) != spans:
            raise ValueError(
                f"basis.elements_per_span = {list(counts)}: names {len(counts)} spans, "
                f"the rotor has {spans} (between section boundaries, disks, bearings and extra_knots)"
            )
        self.elements_per_span = tuple(int(n) for n in counts)
        self.bending_degree, self.shear_degree = bending_degree, shear_degree
        self._bending_shapes = bending_shapes(bending_degree)
        self._shear_shapes = shear_shapes(shear_degree)
        span = knots[:, 1:] - knots[:, :-1]
        inner = [
            knots[:, k, None] + span[:, k, None] * torch.arange(n, dtype=torch.float64, device=knots.device) / n
            for k, n in enumerate(self.elements_per_span)
        ]
        self.knots = knots
        self.nodes = torch.cat(inner + [knots[:, -1:]], dim=1)  # (B, E + 1)
        h = self.element_length = self.nodes[:, 1:] - self.nodes[:, :-1]  # (B, E)
        self.n_elements = E = h.shape[1]
        self.slope_scale = torch.cat([h[:, :1], (h[:, 1:] + h[:, :-1]) / 2, h[:, -1:]], dim=1)
        self._bending_stride = 2 + (bending_degree - 3)  # dofs per node + bubbles per element
        self._shear_stride = 1 + (shear_degree - 1)
        self.n_bending = 2 * (E + 1) + E * (bending_degree - 3)
        self.n_shear = E * shear_degree  # (E + 1) hats, less the one at x = 0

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
        x = x.to(torch.float64)
        e, t, h = self._locate(x)
        f = _polynomials(self._bending_shapes, t, derivative) / h**derivative
        # the unit-slope cubic is h H_1(t); its dof is h_n v1'
        f[1] = f[1] * h / torch.gather(self.slope_scale, 1, e)
        f[3] = f[3] * h / torch.gather(self.slope_scale, 1, e + 1)
        s = self._bending_stride
        local = [0, 1, s, s + 1] + list(range(2, s))
        index = s * e + torch.tensor(local, device=e.device).reshape(-1, 1, 1)
        out = self._scatter(self.n_bending, index, f)
        # The end nodes' value functions give way to the rigid-body functions 1 and 2 x / S - 1,
        # placed first: the same span (1 and 2x/S - 1 are +-1 on them), but with exactly zero
        # curvature, so a free rotor's rigid modes stay exact.
        S, zero = self.nodes[:, -1:], torch.zeros_like(x)
        rigid = {0: [zero + 1, 2 * x / S - 1], 1: [zero, zero + 2 / S]}.get(derivative, [zero, zero])
        last = s * self.n_elements
        return torch.cat([torch.stack(rigid, dim=1), out[:, 1:last], out[:, last + 1 :]], dim=1)

    def shear(self, x: torch.Tensor, derivative: int = 0) -> torch.Tensor:
        if not 0 <= derivative <= 2:
            raise ValueError(f"shear derivative must be 0..2, got {derivative}")
        e, t, h = self._locate(x)
        f = _polynomials(self._shear_shapes, t, derivative) / h**derivative
        s = self._shear_stride
        local = [0, s] + list(range(1, s))
        index = s * e + torch.tensor(local, device=e.device).reshape(-1, 1, 1)
        # global row 0 is the hat at x = 0, which is not in the basis (module docstring)
        return self._scatter(self.n_shear + 1, index, f)[:, 1:]

    def quadrature(self, batch, order: int | None = None):
        """Gauss nodes x (B, Q), weights w (B, Q) and section index (B, Q), `order` per element.

        Exact for every shaft integral: the section properties are constant on an element
        (knots at the section boundaries) and the integrands are polynomials of degree at
        most 2 p1, so p1 + 1 points suffice.
        """
        order = order or self.bending_degree + 1
        nodes, weights = np.polynomial.legendre.leggauss(order)
        dev = self.nodes.device
        t = torch.tensor((nodes + 1) / 2, dtype=torch.float64, device=dev)
        wt = torch.tensor(weights / 2, dtype=torch.float64, device=dev)
        h = self.element_length
        x = (self.nodes[:, :-1, None] + h[..., None] * t).flatten(1)
        w = (h[..., None] * wt).flatten(1)
        sec = section_under(batch, self.nodes)
        return x, w, sec.repeat_interleave(order, dim=1)
