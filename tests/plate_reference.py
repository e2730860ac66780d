"""Independent reference for the disk basis: Chebyshev collocation of the strong-form plate ODE.

Deliberately shares no code with ``torchrotor``: it discretises the differential equation (paper eq. 1)
rather than the energy, and uses no Bessel functions.  For w = R(r) cos(theta) (one nodal diameter)

    D del^2 u - (1/r) d/dr (r N_r R') + N_theta R / r^2 = rho h omega^2 R,   u = del^2 R,
    del^2 = d^2/dr^2 + (1/r) d/dr - 1/r^2                                     (m = 1),

clamped at r = a (R = R' = 0) and free at r = b: radial moment R'' + nu (R'/r - R/r^2) = 0 and
Kirchhoff shear u' - (1 - nu)/r^2 (R' - R/r) = 0 (N_r(b) = 0, so the spin leaves these unchanged).

Splitting the fourth-order operator into two second-order ones keeps the collocation matrices at
O(n^4) instead of O(n^8): the fundamental eigenvalue is then accurate to ~1e-10 rather than ~1e-8.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import eig, toeplitz


def chebyshev_derivatives(n: int, order: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """Chebyshev-Lobatto points x_j = cos(pi j / n) and derivative matrices 1..order.

    Weideman & Reddy (2000): trigonometric differences, flipping trick and recursion instead of
    matrix powers, which all reduce rounding error.
    """
    size = n + 1
    k = np.arange(size)
    x = np.sin(np.pi * np.arange(n, -n - 1, -2) / (2 * n))
    half = np.tile(k * np.pi / (2 * n), (size, 1)).T
    dx = 2 * np.sin(half.T + half) * np.sin(half.T - half)
    top = size // 2
    dx = np.vstack([dx[:top], -np.flipud(np.fliplr(dx[: size - top]))])
    diag = np.diag_indices(size)
    dx[diag] = 1.0
    c = toeplitz((-1.0) ** k)
    c[0, :] *= 2
    c[-1, :] *= 2
    c[:, 0] /= 2
    c[:, -1] /= 2
    z = 1.0 / dx
    z[diag] = 0.0
    d = np.eye(size)
    out = []
    for ell in range(1, order + 1):
        d = ell * z * (c * np.tile(np.diag(d), (size, 1)).T - d)
        d[diag] = -d.sum(axis=1)
        out.append(d)
    return x, out


def _resultants(r, a, b, rho, h, nu, omega_spin):
    """Appendix A stress resultants (N_r, N_theta) and dN_r/dr at spin omega_spin (rad/s)."""
    denominator = (1 + nu) * b**2 + (1 - nu) * a**2
    c1 = ((1 + nu) * (3 + nu) * b**4 + (1 - nu**2) * a**4) / denominator
    c2 = b**2 * a**2 * ((1 - nu) * (3 + nu) * b**2 - (1 - nu**2) * a**2) / denominator
    k = rho * h * omega_spin**2 / 8.0
    n_r = k * (-(3 + nu) * r**2 + c1 + c2 / r**2)
    n_theta = k * (-(1 + 3 * nu) * r**2 + c1 - c2 / r**2)
    dn_r = k * (-2 * (3 + nu) * r - 2 * c2 / r**3)
    return n_r, n_theta, dn_r


def spinning_plate_frequencies(a, b, h, rho, E, nu, omega_spin, n_modes, n_points=36):
    """Lowest ``n_modes`` one-nodal-diameter natural frequencies (rad/s, disk-fixed frame).

    Solved in s = r / b with eigenvalue lambda = omega^2 rho h b^4 / D (= beta^4) on ``n_points`` + 1
    Chebyshev-Lobatto nodes; unknowns are R and u = del^2 R at the nodes.
    """
    D = E * h**3 / (12 * (1 - nu**2))
    eps = a / b
    x, (d1, d2) = chebyshev_derivatives(n_points, 2)
    d1, d2 = d1 * (2 / (1 - eps)), d2 * (2 / (1 - eps)) ** 2
    s = eps + 0.5 * (1 - eps) * (x + 1)  # s[0] = 1 (rim), s[-1] = a/b (hub)
    size = n_points + 1
    eye, zero = np.eye(size), np.zeros((size, size))

    n_r, n_theta, dn_r = _resultants(s * b, a, b, rho, h, nu, omega_spin)
    # Non-dimensionalised by D / b^2; dN_r/ds = b dN_r/dr.
    n_r, n_theta, dn_r = n_r * b**2 / D, n_theta * b**2 / D, dn_r * b**3 / D

    laplacian = d2 + np.diag(1 / s) @ d1 - np.diag(1 / s**2)
    membrane = -(np.diag(n_r) @ d2 + np.diag(dn_r + n_r / s) @ d1) + np.diag(n_theta / s**2)
    # Rows 0..n: u - del^2 R = 0; rows n+1..2n+1: del^2 u + membrane R = lambda R.
    A = np.block([[-laplacian, eye], [membrane, laplacian]])
    B = np.block([[zero, zero], [eye, zero]])

    rim, hub = 0, n_points
    e_hub, e_rim = eye[hub], eye[rim]
    conditions = {
        hub: np.concatenate([e_hub, zero[0]]),  # R(a) = 0
        rim: np.concatenate([d2[rim] + nu * (d1[rim] / s[rim] - e_rim / s[rim] ** 2), zero[0]]),  # moment
        size + hub: np.concatenate([d1[hub], zero[0]]),  # R'(a) = 0
        size + rim: np.concatenate([-(1 - nu) / s[rim] ** 2 * (d1[rim] - e_rim / s[rim]), d1[rim]]),  # shear
    }
    for row, condition in conditions.items():
        A[row] = condition
        B[row] = 0.0

    lam = eig(A, B, right=False)
    lam = lam[np.isfinite(lam)]
    lam = lam[(np.abs(lam.imag) <= 1e-8 * np.abs(lam.real)) & (lam.real > 0)].real
    lam = np.sort(lam)[:n_modes]
    if lam.size < n_modes:
        raise RuntimeError(f"only {lam.size} real positive eigenvalues found")
    return np.sqrt(lam * D / (rho * h * b**4))
