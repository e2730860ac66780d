"""Independent reference: a rigid rotor in closed form (reads a rotor's numbers, no solver).

Two complex rigid-body coordinates q = [U(0), Theta] (deflection at x = 0 and slope) in the
stationary frame: M q'' + (C - j Omega G) q' + K q = 0, with every section and disk as a rigid
body (mass, diametral inertia about its centre, polar inertia G on the slope) and the bearings'
-(k - j k_x) U - (c - j c_x) U' at their positions.
"""

import numpy as np


def rigid_rotor_eigenvalues(rotor, omega):
    M = np.zeros((2, 2))
    G = np.zeros((2, 2))
    K = np.zeros((2, 2), complex)
    C = np.zeros((2, 2), complex)

    def body(m, xc, Jd, Jp):
        M[:] += m * np.array([[1, xc], [xc, xc * xc]]) + np.diag([0, Jd])
        G[1, 1] += Jp

    for i, s in enumerate(rotor.sections):
        rho = rotor.section_material(i).density
        A, I, ls = s.area, s.second_moment, s.length
        body(rho * A * ls, (s.start + s.end) / 2, rho * (A * ls**3 / 12 + I * ls), 2 * rho * I * ls)
    for i, d in enumerate(rotor.disks):
        body(rotor.disk_mass(i), d.position, rotor.disk_diametral_inertia(i), rotor.disk_polar_inertia(i))
    for b in rotor.bearings:
        e = np.array([1.0, b.position])
        K += (b.k - 1j * b.k_cross) * np.outer(e, e)
        C += (b.c - 1j * b.c_cross) * np.outer(e, e)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C - 1j * omega * G)]])
    return np.linalg.eigvals(A)
