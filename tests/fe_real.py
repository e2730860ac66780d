"""Independent reference in real coordinates: a finite-element Timoshenko rotor on 2x2 bearings
(does not import torchrotor's solver; the converter `from_rotor` reads a Rotor's numbers).

Each plane has its own nodal coordinates: X = [x_0, psi_x0, x_1, psi_x1, ...] in the x-z plane,
Y likewise in the y-z plane (psi the cross-section's rotation, positive with the slope), q = [X; Y].
Per element, the interdependent-interpolation Timoshenko shapes of tests/fe_reference.py
(element_matrices: M_e, G_e, K_e of one plane).  The Lagrangian, in real coordinates:

    L = 1/2 X'^T M X' + 1/2 Y'^T M Y' + (Omega/2) (X'^T G Y - Y'^T G X) - 1/2 X^T K X - 1/2 Y^T K Y

(G = int 2 rho I Npsi^T Npsi, plus each rigid body's polar inertia J_p on its rotations), and
each bearing's force on the translations of its node, F = -K_b [x; y] - C_b [x'; y'] with its
2x2 matrices [[k_xx, k_xy], [k_yx, k_yy]], [[c_xx, c_xy], [c_yx, c_yy]].  Lagrange's equations:

    diag(M, M) q'' + (C_b + Omega [[0, G], [-G, 0]]) q' + (diag(K, K) + K_b) q = F(t).

The gyroscopic sign: a forward whirl X = cos w t, Y = sin w t of a disk's tilt gives
k_tilt = J_d w^2 - Omega J_p w, which stiffens with speed (checked in tests/test_fe_real.py).
Rigid disks and point masses add m to both translations, J_d to both rotations, J_p to G.
A mode q ~ e^{lambda t}, lambda = -sigma + j w (w > 0), has the orbit x + j y = f e^{j w t} + g e^{-j w t}
at each node, f = (x + j y)/2, g = (conj x + j conj y)/2 of its translation phasors: forward where
|f| > |g|.  Convergence: the element's shear strain is constant, so eigenvalues converge like h^2.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from fe_reference import element_matrices
from threadpoolctl import threadpool_limits


@dataclass
class RealFERotor:
    """sections (start, end, EI, kGA, rhoA, rhoI); bodies (x, m, J_d, J_p): rigid disks and point
    masses; bearings (x, K (2, 2), C (2, 2)) in N/m and N s/m."""

    sections: list
    bodies: list = field(default_factory=list)
    bearings: list = field(default_factory=list)

    def mesh(self, h: float, refine: int = 1) -> np.ndarray:
        """Nodes at every section end, body and bearing, elements no longer than h (m), each then
        split into `refine` equal ones (refine 1, 2, 4: nested meshes, halving every element)."""
        knots = sorted(
            {round(p, 12) for s in self.sections for p in s[:2]}
            | {round(b[0], 12) for b in self.bodies}
            | {round(b[0], 12) for b in self.bearings}
        )
        nodes = [knots[0]]
        for a, b in zip(knots[:-1], knots[1:]):
            n = refine * max(1, int(np.ceil((b - a) / h - 1e-9)))
            nodes.extend(a + (b - a) * np.arange(1, n + 1) / n)
        return np.array(nodes)

    def matrices(self, h: float, omega: float, refine: int = 1):
        """(M2, D2, K2) (2n, 2n) real at spin omega (rad/s), and the nodes; q = [X; Y]."""
        x = self.mesh(h, refine)
        n = 2 * len(x)
        M, G, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
        for e in range(len(x) - 1):
            mid = (x[e] + x[e + 1]) / 2
            sec = next(s for s in self.sections if s[0] <= mid <= s[1])
            Me, Ge, Ke = element_matrices(x[e + 1] - x[e], *sec[2:])
            d = slice(2 * e, 2 * e + 4)
            M[d, d] += Me
            G[d, d] += Ge
            K[d, d] += Ke
        for p, m, Jd, Jp in self.bodies:
            i = self.node(x, p)
            M[2 * i, 2 * i] += m
            M[2 * i + 1, 2 * i + 1] += Jd
            G[2 * i + 1, 2 * i + 1] += Jp
        Z = np.zeros((n, n))
        M2 = np.block([[M, Z], [Z, M]])
        D2 = omega * np.block([[Z, G], [-G, Z]])
        K2 = np.block([[K, Z], [Z, K]])
        for p, Kb, Cb in self.bearings:
            i = self.node(x, p)
            t = [2 * i, n + 2 * i]  # the node's x and y translations
            K2[np.ix_(t, t)] += np.asarray(Kb, float)
            D2[np.ix_(t, t)] += np.asarray(Cb, float)
        return M2, D2, K2, x

    @staticmethod
    def node(x: np.ndarray, p: float) -> int:
        return int(np.argmin(np.abs(x - p)))

    def modes(self, omega: float, h: float, refine: int = 1):
        """(lam, V, nodes): every eigenvalue with Im >= 0 (one of each conjugate pair), by Im, and
        its eigenvector's displacements V (2n, modes) = [X; Y]."""
        M2, D2, K2, x = self.matrices(h, omega, refine)
        n2 = len(M2)
        with threadpool_limits(1):  # one LAPACK thread: many times faster than several on a busy machine
            A = np.block([[np.zeros((n2, n2)), np.eye(n2)], [-np.linalg.solve(M2, K2), -np.linalg.solve(M2, D2)]])
            lam, V = scipy.linalg.eig(A)
        keep = lam.imag >= 0
        order = np.argsort(lam.imag[keep])
        return lam[keep][order], V[:n2, keep][:, order], x

    def forward_fraction(self, V: np.ndarray, omega: float, h: float, refine: int = 1) -> np.ndarray:
        """|f|_M^2 / (|f|_M^2 + |g|_M^2) of modes V (2n, m): the forward circle's share of the
        kinetic-energy-weighted motion over every coordinate."""
        M2 = self.matrices(h, omega, refine)[0]
        n = len(M2) // 2
        f, g = orbit_circles(V[:n], V[n:])
        ef, eg = (np.einsum("im,ij,jm->m", v.conj(), M2[:n, :n], v).real for v in (f, g))
        return ef / (ef + eg)

    @staticmethod
    def whirl(V: np.ndarray, least: float = 0.01) -> np.ndarray:
        """(modes,) +1 where every node whose orbit is at least `least` of the largest whirls
        forward (|f| > |g| of its translation), -1 where every such node whirls backward, 0 (mixed)
        otherwise."""
        n = len(V) // 2
        f, g = orbit_circles(V[0:n:2], V[n::2])
        size = np.abs(f) + np.abs(g)
        seen = size >= least * size.max(0)
        forward = np.abs(f) > np.abs(g)
        return np.where((forward | ~seen).all(0), 1, np.where((~forward | ~seen).all(0), -1, 0))

    def response(self, omega: float, h: float, forces, w: float | None = None, refine: int = 1):
        """Phasors (nodes, 2) of x and y at every node for harmonic forces [(x_m, f_x, f_y)]
        (complex phasors, N) at frequency w (rad/s; default the spin, synchronous)."""
        w = omega if w is None else w
        M2, D2, K2, x = self.matrices(h, omega, refine)
        n = len(M2) // 2
        F = np.zeros(2 * n, complex)
        for p, fx, fy in forces:
            i = self.node(x, p)
            F[2 * i] += fx
            F[n + 2 * i] += fy
        q = np.linalg.solve(K2 - w**2 * M2 + 1j * w * D2, F)
        return np.stack([q[0:n:2], q[n::2]], -1), x


def orbit_circles(qx: np.ndarray, qy: np.ndarray):
    """The forward and backward circles f = (x + j y)/2, g = (conj x + j conj y)/2 of phasors."""
    return (qx + 1j * qy) / 2, (qx.conj() + 1j * qy.conj()) / 2


def from_rotor(rotor) -> RealFERotor:
    """The FE model of a torchrotor Rotor with rigid disks, point masses and 2x2 bearings: its
    numbers read from the rotor file's fields (the bearing's defaults as the file documents them:
    k_yy = k, k_yx = -k_cross, c_yy = c, c_yx = -c_cross)."""
    kappa = rotor.shear_coefficients()
    sections = []
    for i, s in enumerate(rotor.sections):
        m = rotor.section_material(i)
        A, I = s.area, s.second_moment
        sections.append(
            (s.start, s.end, m.youngs_modulus * I, kappa[i] * m.shear_modulus * A, m.density * A, m.density * I)
        )
    bodies = [
        (d.position, rotor.disk_mass(i), rotor.disk_diametral_inertia(i), rotor.disk_polar_inertia(i))
        for i, d in enumerate(rotor.disks)
    ]
    bodies += [(m.position, m.mass, m.transverse_inertia, m.polar_inertia) for m in rotor.masses]

    def pick(value, default):
        return default if value is None else value

    bearings = []
    for b in rotor.bearings:
        K = [[b.k, b.k_cross], [pick(b.k_yx, -b.k_cross), pick(b.k_yy, b.k)]]
        C = [[b.c, b.c_cross], [pick(b.c_yx, -b.c_cross), pick(b.c_yy, b.c)]]
        bearings.append((b.position, K, C))
    return RealFERotor(sections, bodies, bearings)
