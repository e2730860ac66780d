"""An independent reference for the disk-shaft coupling: a rigid shaft on two springs carrying
one elastic annular plate, written without torchrotor.

Kinetic energy from exact 3D kinematics, not from the package's energies: every mass point of
the shaft (a solid cylinder) and of the plate is placed by the rigid-body motion of the shaft
(translations v, w and rotations about the y and z axes, as in the paper's Figure 2) and, for the
plate, its axial deflection u = cos(theta) sum Qx_j R_j(r) + sin(theta) sum Qe_j R_j(r), all
turned by Omega t about the bearing axis.  T(q, q') is summed over a point cloud and its
quadratic part taken by automatic differentiation (torch.func.hessian), which yields the mass,
gyroscopic and centrifugal (-P) matrices with no hand-derived term.  The plate's strain energy
(Kirchhoff, one nodal diameter) and its centrifugal membrane stresses (Appendix A: the spinning
annulus free at the rim, fixed at the hub) use their own radial functions, R_j = s^2 P_j(s),
s = (r - a)/(b - a), P_j Legendre (clamped at the hub).  The result is the real 2n-coordinate
system in the rotating frame; its eigenvalues with positive imaginary part are the rotating-frame
frequencies |omega| the package reports (for the same model: rigid shaft, elastic disk).
"""

from __future__ import annotations

import numpy as np
import torch
from torch.func import hessian, jvp


def _gauss(n: int, lo: float, hi: float):
    t, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (hi - lo) * (t + 1) + lo, 0.5 * (hi - lo) * w


def _rot(axis: int, angle: torch.Tensor) -> torch.Tensor:
    c, s = torch.cos(angle), torch.sin(angle)
    o, z = torch.ones((), dtype=torch.float64), torch.zeros((), dtype=torch.float64)
    if axis == 0:
        rows = [[o, z, z], [z, c, -s], [z, s, c]]
    elif axis == 1:
        rows = [[c, z, s], [z, o, z], [-s, z, c]]
    else:
        rows = [[c, -s, z], [s, c, z], [z, z, o]]
    return torch.stack([torch.stack(r) for r in rows])


def rigid_shaft_plate_hz(
    omega: float,
    *,
    length,
    shaft_radius,
    shaft_density,
    disk_x,
    hub,
    rim,
    thickness,
    density,
    youngs,
    poisson,
    springs,
    n_radial: int = 10,
    n_theta: int = 48,
) -> np.ndarray:
    """Rotating-frame natural frequencies |omega_k| / 2 pi (Hz), ascending, at spin omega (rad/s).

    springs: ((x, k), ...) isotropic translational springs (N/m) on the rigid shaft at x (m).
    """
    a, b, h, nu = hub, rim, thickness, poisson
    D = youngs * h**3 / (12 * (1 - nu**2))
    r, wr = _gauss(80, a, b)
    s = (r - a) / (b - a)
    P = np.polynomial
    polys = [
        P.Polynomial([0, 0, 1]) * P.Legendre.basis(j, domain=[0, 1]).convert(kind=P.Polynomial) for j in range(n_radial)
    ]
    R0 = np.array([p(s) for p in polys])
    R1 = np.array([p.deriv(1)(s) / (b - a) for p in polys])
    R2 = np.array([p.deriv(2)(s) / (b - a) ** 2 for p in polys])

    def gram(f, g, weight=1.0):  # pi int f g weight r dr (the theta integral: pi)
        return np.pi * (f * (wr * r * weight)) @ g.T

    # Kirchhoff plate, cos/sin(theta) modes: curvatures u_rr and (u_r/r - u/r^2)
    Q = R1 / r - R0 / r**2
    lap = R2 + Q
    K_plate = D * (gram(lap, lap) - (1 - nu) * (gram(R2, Q) + gram(Q, R2)) + 2 * (1 - nu) * gram(Q, Q))
    # Appendix A: membrane forces per Omega^2 of the spinning annulus, fixed hub, free rim
    den = (1 + nu) * b**2 + (1 - nu) * a**2
    c1 = ((1 + nu) * (3 + nu) * b**4 + (1 - nu**2) * a**4) / den
    c2 = b**2 * a**2 * ((1 - nu) * (3 + nu) * b**2 - (1 - nu**2) * a**2) / den
    N_r = density * h / 8 * (-(3 + nu) * r**2 + c1 + c2 / r**2)
    N_t = density * h / 8 * (-(1 + 3 * nu) * r**2 + c1 - c2 / r**2)
    K_membrane = gram(R1, R1, N_r) + gram(R0 / r**2, R0, N_t)

    # point clouds: plate (r, theta), shaft cylinder (x, rho, theta), with their masses
    th = 2 * np.pi * np.arange(n_theta) / n_theta
    rr, tt = np.meshgrid(r, th, indexing="ij")
    m_plate = wr[:, None] * rr * (2 * np.pi / n_theta) * density * h
    radial = np.stack([np.broadcast_to(R0[j][:, None], rr.shape) for j in range(n_radial)])
    xs, wx = _gauss(40, 0.0, length)
    rs, wrs = _gauss(12, 0.0, shaft_radius)
    X, RR, TT = np.meshgrid(xs, rs, th, indexing="ij")
    m_shaft = wx[:, None, None] * wrs[None, :, None] * RR * (2 * np.pi / n_theta) * shaft_density
    as_t = lambda v: torch.tensor(np.ascontiguousarray(v), dtype=torch.float64)  # noqa: E731
    rr, tt, m_plate, radial, X, RR, TT, m_shaft = map(as_t, (rr, tt, m_plate, radial, X, RR, TT, m_shaft))
    n = 4 + 2 * n_radial

    def kinetic(state):
        q, qdot = state[:n], state[n:]

        def positions(tau):  # inertial positions at time tau along q + tau q'
            qq = q + tau * qdot
            v, w, tilt_v, tilt_w = qq[:4]
            Qx, Qe = qq[4 : 4 + n_radial], qq[4 + n_radial :]
            body = _rot(1, -tilt_w) @ _rot(2, tilt_v)
            centre = torch.stack([torch.zeros((), dtype=torch.float64), v, w])
            u = torch.cos(tt) * torch.einsum("j,jab->ab", Qx, radial) + torch.sin(tt) * torch.einsum(
                "j,jab->ab", Qe, radial
            )
            plate = torch.stack([u, rr * torch.cos(tt), rr * torch.sin(tt)])
            shaft = torch.stack([X - disk_x, RR * torch.cos(TT), RR * torch.sin(TT)])
            spin = _rot(0, omega * tau)
            p = torch.einsum("ij,jab->iab", spin, centre[:, None, None] + torch.einsum("ij,jab->iab", body, plate))
            c = torch.einsum(
                "ij,jabc->iabc", spin, centre[:, None, None, None] + torch.einsum("ij,jabc->iabc", body, shaft)
            )
            return p, c

        t0, dt = torch.zeros((), dtype=torch.float64), torch.ones((), dtype=torch.float64)
        _, (vp, vc) = jvp(positions, (t0,), (dt,))
        return 0.5 * (m_plate * (vp**2).sum(0)).sum() + 0.5 * (m_shaft * (vc**2).sum(0)).sum()

    H = hessian(kinetic)(torch.zeros(2 * n, dtype=torch.float64)).numpy()
    M, N, Pc = H[n:, n:], H[n:, :n], H[:n, :n]  # T = q'M q'/2 + q'N q + q P q / 2
    K = np.zeros((n, n))
    for x, k in springs:  # translation of the shaft at x: v + (x - d) tilt_v
        e = np.array([1.0, x - disk_x])
        K[np.ix_([0, 2], [0, 2])] += k * np.outer(e, e)
        K[np.ix_([1, 3], [1, 3])] += k * np.outer(e, e)
    for block in (slice(4, 4 + n_radial), slice(4 + n_radial, n)):
        K[block, block] += K_plate + omega**2 * K_membrane
    G, K_eff = N - N.T, K - Pc  # Lagrange: M q'' + (N - N^T) q' + (K - P) q = 0
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K_eff), -np.linalg.solve(M, G)]])
    lam = np.linalg.eigvals(A)
    return np.sort(lam.imag[lam.imag > 0]) / (2 * np.pi)
