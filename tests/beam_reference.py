"""Independent reference: exact Timoshenko beam frequencies (does not import torchrotor).

Uniform beam, one plane: k G A (w'' - psi') + rho A om^2 w = 0,
E I psi'' + k G A (w' - psi) + rho I om^2 psi = 0.  The state y = [w, w', psi, psi'] obeys
y' = A(om) y, so y(L) = expm(A L) y(0) exactly; the boundary conditions give a 2x2
determinant whose roots in om are the natural frequencies.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq


def _system(om, EI, kGA, rhoA, rhoI):
    return np.array(
        [[0, 1, 0, 0], [-rhoA * om**2 / kGA, 0, 0, 1], [0, 0, 0, 1], [0, -kGA / EI, (kGA - rhoI * om**2) / EI, 0]],
        dtype=float,
    )


def free_free_determinant(om, L, EI, kGA, rhoA, rhoI):
    # free end: shear force w' - psi = 0 and moment psi' = 0
    T = expm(_system(om, EI, kGA, rhoA, rhoI) * L)
    y0 = np.array([[1, 0], [0, 1], [0, 1], [0, 0]], dtype=float)  # w, w' = psi, psi' = 0
    yL = T @ y0
    return np.linalg.det(np.array([yL[1] - yL[2], yL[3]]))


def timoshenko_free_free_hz(n, L, EI, kGA, rhoA, rhoI, f_max_hz=None):
    """The n lowest elastic free-free frequencies (Hz)."""
    f = lambda hz: free_free_determinant(2 * np.pi * hz, L, EI, kGA, rhoA, rhoI)  # noqa: E731
    grid = np.linspace(1.0, f_max_hz or 5000.0, 20000)
    vals = np.array([f(g) for g in grid])
    roots = []
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
        if np.sign(fa) != np.sign(fb):
            roots.append(brentq(f, a, b, xtol=1e-12, rtol=1e-14))
            if len(roots) == n:
                break
    return np.array(roots)


def timoshenko_pinned_hz(n, L, EI, kGA, rhoA, rhoI):
    """Simply supported: w = sin(k x), psi = cos(k x), k = i pi / L; the lower root of the 2x2."""
    out = []
    for i in range(1, n + 1):
        k = i * np.pi / L
        # det [[kGA k^2 - rhoA om2, -kGA k], [-kGA k, EI k^2 + kGA - rhoI om2]] = 0, quadratic in om2
        a = rhoA * rhoI
        b = -(rhoA * (EI * k**2 + kGA) + rhoI * kGA * k**2)
        c = kGA * k**2 * (EI * k**2 + kGA) - (kGA * k) ** 2
        om2 = (-b - np.sqrt(b * b - 4 * a * c)) / (2 * a)
        out.append(np.sqrt(om2) / (2 * np.pi))
    return np.array(out)


def solid_beam_properties(R, material):
    """EI, kGA (Cowper's solid-circle k), rho A, rho I of a solid circular shaft of radius R."""
    nu = material.poisson_ratio
    A, I = np.pi * R**2, np.pi * R**4 / 4
    kappa = 6 * (1 + nu) / (7 + 6 * nu)
    return dict(
        EI=material.youngs_modulus * I,
        kGA=kappa * material.shear_modulus * A,
        rhoA=material.density * A,
        rhoI=material.density * I,
    )
