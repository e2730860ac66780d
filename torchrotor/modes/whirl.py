"""The whirl direction of an elliptical mode along the shaft, read from the shape functions.

A mode's orbit at x, U(x, t) = U+(x) e^{j w t} + U-(x) e^{-j w t} (U+- = Phi(x)^T f, g of its
forward and backward circles), whirls forward where its signed area per pi

    s(x) = |U+(x)|^2 - |U-(x)|^2

is positive and backward where it is negative; its size is the major semi-axis a = |U+| + |U-|.
A point counts where a >= WHIRL_ZONE of the largest a along the shaft; a mode is forward (+1)
where every point that counts has s > WHIRL_TOL a^2, backward (-1) where every one has
s < -WHIRL_TOL a^2, mixed (0) otherwise (a zone of opposite whirl, or a line).

s is read at WHIRL_POINTS + 1 points on each element of a local basis (a polynomial of degree
2 p1 there), on 16 points per function of a global one, with its slope s'(x).  Between two
points where s' changes sign s has an extremum: it is estimated from the slopes (s' linear
between them), and where that estimate would change the reading, s is evaluated at it.  So a
zone of opposite whirl narrower than the spacing is found by its extremum.  (64 equally spaced
stations missed such zones in 8 of 108 modes of three anisotropic rotors; the reading here
agrees with 5000 stations on the 20 lowest modes of such a rotor: tests/test_anisotropic.py.)
"""

from __future__ import annotations

import torch

from ..assembly import SystemMatrices
from ..basis import deflection

#: points per element of a local basis (per function of a global one) where the whirl is read
WHIRL_POINTS = 16
#: a zone of opposite whirl makes a mode mixed where its orbit is at least this share of the largest
WHIRL_ZONE = 1e-2
#: an orbit whose signed area is within this share of a^2 is a line: neither direction
WHIRL_TOL = 1e-6


def circles(x, y):
    """The forward and backward circles (f, g) of a motion with phasors x, y (numpy or torch):
    x + j y = f e^{j w t} + g e^{-j w t}, f = (x + j y) / 2, g = (conj x + j conj y) / 2."""
    return (x + 1j * y) / 2, (x.conj() + 1j * y.conj()) / 2


def whirl_points(system: SystemMatrices) -> torch.Tensor:
    """(B, E, K + 1) where the whirl is read: K + 1 equally spaced points on each element of a
    local basis (K = WHIRL_POINTS; the last one ulp inside, so that each element's own functions
    give the slopes), or on the whole shaft for a global basis (K = WHIRL_POINTS x its largest
    number of functions)."""
    basis, length = system.shaft_basis, system.batch.length
    nodes = getattr(basis, "nodes", None)
    k = WHIRL_POINTS
    if nodes is None:
        nodes, k = torch.stack([torch.zeros_like(length), length], 1), k * max(basis.n_bending, basis.n_shear)
    t = torch.linspace(0, 1, k + 1, dtype=torch.float64, device=nodes.device)
    x = nodes[:, :-1, None] + (nodes[:, 1:] - nodes[:, :-1])[..., None] * t
    x[..., -1] = torch.nextafter(nodes[:, 1:], nodes[:, :-1])
    return x


def _area(uf: torch.Tensor, ug: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The signed area s and the major semi-axis a of orbits with circles uf, ug."""
    return uf.abs() ** 2 - ug.abs() ** 2, uf.abs() + ug.abs()


def _shape_functions(system: SystemMatrices, x: torch.Tensor, basis: torch.Tensor | None, k: int = 0):
    """(B, n, P) the deflection's k-th derivative at x (B, P) per coordinate of the circles: the
    shaft's functions (n = NS), or on a reduction's basis (B, NS, r) their combinations (n = r)."""
    phi = deflection(system.shaft_basis, x, k)
    return phi if basis is None else torch.einsum("bip,bir->brp", phi, basis)


def _orbits(system: SystemMatrices, f: torch.Tensor, g: torch.Tensor, x: torch.Tensor, basis=None):
    """s, ds/dx and a (B, S, m, P) at x (B, P) of the modes with circles f, g (B, S, N, m), or
    (B, S, r, m) on a reduction's shaft rows `basis` (B, NS, r)."""
    n = system.layout.n_shaft if basis is None else basis.shape[-1]
    u = [
        torch.einsum("bip,bsim->bsmp", _shape_functions(system, x, basis, k).to(f.dtype), v[..., :n, :])
        for k in (0, 1)
        for v in (f, g)
    ]
    uf, ug, df, dg = u
    s, a = _area(uf, ug)
    return s, 2 * (uf.conj() * df - ug.conj() * dg).real, a


def _exact(system: SystemMatrices, f, g, where: torch.Tensor, x: torch.Tensor, basis=None):
    """s and a (K,) of modes where = (b, s, m) (K, 3) each at its own point x (K,)."""
    B = f.shape[0]
    ns = system.layout.n_shaft if basis is None else basis.shape[-1]
    s, a = x.new_empty(x.shape), x.new_empty(x.shape)
    for b in where[:, 0].unique().tolist():
        pick = where[:, 0] == b
        phi = _shape_functions(system, x[pick].expand(B, -1), basis)[b].T.to(f.dtype)  # (K_b, n)
        i, m = where[pick, 1], where[pick, 2]
        s[pick], a[pick] = _area((phi * f[b, i, :ns, m]).sum(-1), (phi * g[b, i, :ns, m]).sum(-1))
    return s, a


def _direction(s: torch.Tensor, a: torch.Tensor) -> torch.Tensor:
    """+1, -1 or 0 where s > WHIRL_TOL a^2, s < -WHIRL_TOL a^2, or neither."""
    return torch.where(s > WHIRL_TOL * a**2, 1, torch.where(s < -WHIRL_TOL * a**2, -1, 0))


def whirl_direction(system: SystemMatrices, f: torch.Tensor, g: torch.Tensor, basis=None) -> torch.Tensor:
    """+1, -1 or 0 (B, S, m): forward, backward or mixed along the shaft (module docstring), of
    the modes with circles f, g (B, S, N, m), or (B, S, r, m) on a reduction's shaft rows
    `basis` (B, NS, r) (the orbits then read without expanding the modes)."""
    x = whirl_points(system)
    orbits = _orbits(system, f, g, x.flatten(1), basis)
    s, ds, a = (v.unflatten(-1, x.shape[1:]) for v in orbits)  # (B, S, m, E, K+1)
    largest = a.flatten(-2).amax(-1)  # (B, S, m)
    h = (x[..., 1:] - x[..., :-1])[:, None, None]
    d0, d1 = ds[..., :-1], ds[..., 1:]
    turn = d0 * d1 < 0
    t = torch.where(turn, d0 / torch.where(turn, d0 - d1, 1.0), 0.0)  # where s' = 0, in [0, 1]
    s_ext = (s[..., :-1] + h * d0 * t / 2 + s[..., 1:] - h * d1 * (1 - t) / 2) / 2  # from either end
    a_ext = a[..., :-1] + (a[..., 1:] - a[..., :-1]) * t
    c = _direction(s_ext, a_ext)
    check = turn & (a_ext >= WHIRL_ZONE * largest[..., None, None] / 2)
    check &= (c != _direction(s[..., :-1], a[..., :-1])) | (c != _direction(s[..., 1:], a[..., 1:]))
    at = check.nonzero()  # (K, 5): b, s, m, e, i, the few extrema that may change the reading
    if len(at):
        b, e, i = at[:, 0], at[:, 3], at[:, 4]
        xk = x[b, e, i] + (x[b, e, i + 1] - x[b, e, i]) * t[check]
        s_ext[check], a_ext[check] = _exact(system, f, g, at[:, :3], xk, basis)
    s = torch.cat([s.flatten(-2), torch.where(check, s_ext, s[..., :-1]).flatten(-2)], -1)
    a = torch.cat([a.flatten(-2), torch.where(check, a_ext, a[..., :-1]).flatten(-2)], -1)
    counts = a >= WHIRL_ZONE * largest[..., None]
    reading = torch.where(counts, _direction(s, a), 2)  # 2: does not count
    forward = ((reading == 1) | (reading == 2)).all(-1)
    backward = ((reading == -1) | (reading == 2)).all(-1)
    return torch.where(forward, 1, torch.where(backward, -1, 0))
