"""Independent reference: a finite-element Timoshenko rotor (does not import torchrotor).

Stationary frame, complex form: per node U = V + j W (deflection) and S = psi_V + j psi_W
(cross-section rotation, positive with the slope in each plane).  Two-node Timoshenko
elements with the interdependent interpolation of Friedman & Kosmatka (1993), the shape
functions of Nelson (1980): cubic w and quadratic psi that solve the static element exactly,
with phi = 12 E I / (k G A L^2).  Consistent matrices by Gauss quadrature of the shapes:

  M_e = int rho A Nw^T Nw + rho I Npsi^T Npsi,   G_e = int 2 rho I Npsi^T Npsi,
  K_e = int E I Npsi'^T Npsi' + k G A (Nw' - Npsi)^T (Nw' - Npsi).

Rigid disks add m to U and J_y to S in M and J_x to S in G; a bearing's force
-(k - j k_x) U - (c - j c_x) U' adds to K and C.  With a spin Omega the equations are

  M q'' + (C - j Omega G) q' + K q = 0,

the sign for which a spinning disk's forward tilt whirl stiffens with speed (J_d w^2 - Omega J_p w
= k_tilt for q ~ e^{j w t}).  Eigenvalues lambda of q ~ e^{lambda t}: Im > 0 forward whirl.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg


def shape_functions(xi: np.ndarray, L: float, phi: float):
    """Nw, Nw', Npsi, Npsi' (4, n) at xi = x / L in [0, 1], dofs [w1, psi1, w2, psi2]."""
    c = 1.0 / (1.0 + phi)
    x2, x3 = xi**2, xi**3
    Nw = c * np.array(
        [
            2 * x3 - 3 * x2 - phi * xi + 1 + phi,
            L * (x3 - (2 + phi / 2) * x2 + (1 + phi / 2) * xi),
            -(2 * x3 - 3 * x2 - phi * xi),
            L * (x3 - (1 - phi / 2) * x2 - phi / 2 * xi),
        ]
    )
    dNw = (
        c
        / L
        * np.array(
            [
                6 * x2 - 6 * xi - phi,
                L * (3 * x2 - (4 + phi) * xi + 1 + phi / 2),
                -(6 * x2 - 6 * xi - phi),
                L * (3 * x2 - (2 - phi) * xi - phi / 2),
            ]
        )
    )
    Np = c * np.array(
        [6 / L * (x2 - xi), 3 * x2 - (4 + phi) * xi + 1 + phi, -6 / L * (x2 - xi), 3 * x2 - (2 - phi) * xi]
    )
    dNp = c / L * np.array([6 / L * (2 * xi - 1), 6 * xi - 4 - phi, -6 / L * (2 * xi - 1), 6 * xi - 2 + phi])
    return Nw, dNw, Np, dNp


def element_matrices(L: float, EI: float, kGA: float, rhoA: float, rhoI: float):
    """Mass, gyroscopic and stiffness matrices (4, 4) of one element."""
    phi = 12 * EI / (kGA * L**2)
    t, w = np.polynomial.legendre.leggauss(8)
    xi, w = (t + 1) / 2, w * L / 2
    Nw, dNw, Np, dNp = shape_functions(xi, L, phi)
    gram = lambda a, b: (a * w) @ b.T  # noqa: E731
    gamma = dNw - Np
    M = rhoA * gram(Nw, Nw) + rhoI * gram(Np, Np)
    G = 2 * rhoI * gram(Np, Np)
    K = EI * gram(dNp, dNp) + kGA * gram(gamma, gamma)
    return M, G, K


@dataclass
class FERotor:
    """Sections (start, end, EI, kGA, rhoA, rhoI), disks (x, m, J_y, J_x), bearings (x, k, k_x, c, c_x)."""

    sections: list
    disks: list = field(default_factory=list)
    bearings: list = field(default_factory=list)

    def mesh(self, max_element_length: float) -> np.ndarray:
        """Nodes at every section end, disk and bearing, elements no longer than asked."""
        knots = sorted(
            {round(p, 12) for s in self.sections for p in s[:2]}
            | {round(d[0], 12) for d in self.disks}
            | {round(b[0], 12) for b in self.bearings}
        )
        nodes = [knots[0]]
        for a, b in zip(knots[:-1], knots[1:]):
            n = max(1, int(np.ceil((b - a) / max_element_length)))
            nodes.extend(a + (b - a) * np.arange(1, n + 1) / n)
        return np.array(nodes)

    def matrices(self, max_element_length: float):
        """Global M, G (real) and K, C (complex), dofs [U_0, S_0, U_1, S_1, ...]."""
        x = self.mesh(max_element_length)
        n = 2 * len(x)
        M, G = np.zeros((n, n)), np.zeros((n, n))
        K, C = np.zeros((n, n), complex), np.zeros((n, n), complex)
        for e in range(len(x) - 1):
            mid = (x[e] + x[e + 1]) / 2
            sec = next(s for s in self.sections if s[0] <= mid <= s[1])
            Me, Ge, Ke = element_matrices(x[e + 1] - x[e], *sec[2:])
            d = slice(2 * e, 2 * e + 4)
            M[d, d] += Me
            G[d, d] += Ge
            K[d, d] += Ke
        node = lambda p: int(np.argmin(np.abs(x - p)))  # noqa: E731
        for p, m, Jy, Jx in self.disks:
            i = node(p)
            M[2 * i, 2 * i] += m
            M[2 * i + 1, 2 * i + 1] += Jy
            G[2 * i + 1, 2 * i + 1] += Jx
        for p, k, kx, c, cx in self.bearings:
            i = node(p)
            K[2 * i, 2 * i] += k - 1j * kx
            C[2 * i, 2 * i] += c - 1j * cx
        return M, G, K, C

    def eigenvalues(self, omega: float, max_element_length: float = 0.05) -> np.ndarray:
        """All stationary-frame eigenvalues lambda (1/s) at spin speed omega (rad/s)."""
        M, G, K, C = self.matrices(max_element_length)
        n = len(M)
        Minv_K, Minv_C = np.linalg.solve(M, np.hstack([K, C - 1j * omega * G])).reshape(n, 2, n).transpose(1, 0, 2)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv_K, -Minv_C]])
        return scipy.linalg.eigvals(A, overwrite_a=True, check_finite=False)


def whirl_hz(lam: np.ndarray, n: int, whirl: str, min_hz: float = 1e-2) -> np.ndarray:
    """The n lowest signed whirl frequencies Im(lambda)/2pi of one direction, by magnitude.

    Frequencies under min_hz (a free rotor's rigid-body modes, zero up to round-off) are left out.
    """
    f = lam.imag / (2 * np.pi)
    keep = np.abs(f) > np.maximum(min_hz, 1e-6 * np.abs(lam))
    f = f[keep & ((f > 0) if whirl == "forward" else (f < 0))]
    return f[np.argsort(np.abs(f))][:n]


def extrapolated_whirl_hz(rotor: FERotor, omega: float, n: int, h: float = 0.1) -> dict:
    """Richardson extrapolation in the element length of the n lowest forward and backward
    frequencies: the element's shear strain is constant, so the error falls like h^2."""
    coarse, fine = (rotor.eigenvalues(omega, size) for size in (h, h / 2))
    return {w: (4 * whirl_hz(fine, n, w) - whirl_hz(coarse, n, w)) / 3 for w in ("forward", "backward")}
