"""Plain journal bearings (torchrotor/substructures/journal.py, finite_journal.py, reynolds.py) against references
no one here wrote: the short bearing's pressure integrated here, the published closed forms and
Friswell et al.'s worked example, the long bearing's closed form, Someya's tables, Lund's
stability threshold."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import torch
from scipy.integrate import quad
from scipy.optimize import brentq

import torchrotor.substructures.finite_journal as fj
import torchrotor.substructures.journal as jb
from torchrotor.model import Journal

PI = math.pi
G = Journal(diameter=0.1, length=0.03, radial_clearance=1e-4, viscosity=0.1)


def _short_force(g: Journal, speed: float, q, q_dot) -> np.ndarray:
    """The short bearing's force on the journal at q (m) moving at q_dot (m/s), any frame with
    the spin from its first axis to its second: d/dz (h^3 dp/dz) = 6 mu Omega dh/dtheta + 12 mu
    dh/dt, p = 0 at z = +-L/2 and where that is negative; integrated here by quad."""
    mu, r, length = g.viscosity, g.radius, g.length
    (x, y), (xd, yd) = q, q_dot
    # source = a sin(theta) + b cos(theta) = rho sin(theta + beta): negative on (pi - beta, 2 pi - beta)
    a, b = 6 * mu * speed * x - 12 * mu * yd, -6 * mu * speed * y - 12 * mu * xd
    beta = math.atan2(b, a)

    def integrand(theta: float, axis: int) -> float:
        h = g.radial_clearance - x * math.cos(theta) - y * math.sin(theta)
        source = a * math.sin(theta) + b * math.cos(theta)
        # int p dz over the length = -source L^3 / (12 h^3); force = -int int p n R dtheta dz
        return r * source * length**3 / (12 * h**3) * (math.cos(theta), math.sin(theta))[axis]

    arc = (PI - beta, 2 * PI - beta)
    tol = 1e-14 * r * length**3 * math.hypot(a, b) / (12 * (g.radial_clearance - math.hypot(x, y)) ** 3)
    return np.array([quad(integrand, *arc, args=(i,), epsabs=tol, epsrel=1e-13, limit=200)[0] for i in range(2)])


def test_short_bearing_load_capacity_against_its_integrated_pressure_field():
    """W(epsilon) and phi(epsilon) of the closed form against the pressure field integrated on a
    Gauss-Legendre grid (theta over the positive arc, z exactly for the parabola)."""
    speed = 150.0
    t, wt = np.polynomial.legendre.leggauss(200)
    z, wz = np.polynomial.legendre.leggauss(4)
    for e in (0.1, 0.5, 0.9):
        psi = 1.5 * PI + 0.5 * PI * t  # pressure where the film converges: pi < psi < 2 pi from the thinnest
        z_m, w_z = z * G.length / 2, wz * G.length / 2
        h = G.radial_clearance * (1 - e * np.cos(psi))
        dh = G.radial_clearance * e * np.sin(psi)
        p = 3 * G.viscosity * speed * dh[:, None] / h[:, None] ** 3 * (z_m[None, :] ** 2 - G.length**2 / 4)
        area = (0.5 * PI * wt)[:, None] * w_z[None, :] * G.radius
        f_r, f_t = -(p * area * np.cos(psi)[:, None]).sum(), -(p * area * np.sin(psi)[:, None]).sum()
        assert p.min() >= 0
        assert jb.short_bearing_load_capacity(G, e, speed) == pytest.approx(math.hypot(f_r, f_t), rel=1e-10)
        assert jb.short_bearing_attitude_angle(e) == pytest.approx(math.atan2(f_t, -f_r), rel=1e-10)


@pytest.mark.parametrize("e", [0.2, 0.5, 0.8])
def test_short_bearing_coefficients_against_finite_differences_of_its_force(e):
    """The eight closed-form coefficients (load frame) against central differences of the force
    integrated here, in the journal's position and velocity: to 1e-5 (relative, each entry)."""
    speed = 200.0
    load = jb.short_bearing_load_capacity(G, e, speed)
    r = jb.short_bearing(G, load, speed)
    assert r.eccentricity_ratio == pytest.approx(e, rel=1e-10)
    at = e * G.radial_clearance * np.array([math.cos(r.attitude_angle_rad), math.sin(r.attitude_angle_rad)])
    np.testing.assert_allclose(_short_force(G, speed, at, (0, 0)), [-load, 0], atol=1e-9 * load)  # equilibrium
    dq, dv = 1e-4 * G.radial_clearance, 1e-4 * G.radial_clearance * speed
    k, c = np.empty((2, 2)), np.empty((2, 2))
    for j in range(2):
        s = np.eye(2)[j]
        k[:, j] = -(_short_force(G, speed, at + dq * s, (0, 0)) - _short_force(G, speed, at - dq * s, (0, 0))) / (
            2 * dq
        )
        c[:, j] = -(_short_force(G, speed, at, dv * s) - _short_force(G, speed, at, -dv * s)) / (2 * dv)
    np.testing.assert_allclose(r.stiffness_load_frame, k, rtol=1e-5)
    np.testing.assert_allclose(r.damping_load_frame, c, rtol=1e-5)


def _friswell_a_b(e: float) -> tuple[np.ndarray, np.ndarray]:
    """Friswell, Penny, Garvey & Lees, Dynamics of Rotating Machines (2010), section 5.5: the short
    bearing's a_ij, b_ij, written out here from the published formulas (their frame: u horizontal,
    v vertical, the load along -v)."""
    h0 = 1 / (PI**2 * (1 - e**2) + 16 * e**2) ** 1.5
    s = math.sqrt(1 - e**2)
    a = h0 * np.array(
        [
            [4 * (PI**2 * (2 - e**2) + 16 * e**2), PI * (PI**2 * (1 - e**2) ** 2 - 16 * e**4) / (e * s)],
            [
                -PI * (PI**2 * (1 - e**2) * (1 + 2 * e**2) + 32 * e**2 * (1 + e**2)) / (e * s),
                4 * (PI**2 * (1 + 2 * e**2) + 32 * e**2 * (1 + e**2) / (1 - e**2)),
            ],
        ]
    )
    cross = -8 * (PI**2 * (1 + 2 * e**2) - 16 * e**2)
    b = h0 * np.array(
        [
            [2 * PI * s * (PI**2 * (1 + 2 * e**2) - 16 * e**2) / e, cross],
            [cross, 2 * PI * (PI**2 * (1 - e**2) ** 2 + 48 * e**2) / (e * s)],
        ]
    )
    return a, b


def test_textbook_values_of_the_short_bearing():
    """At epsilon = 0.5 the dimensionless coefficients against Friswell et al.'s formulas (section
    5.5), and their Example 5.5.1 (p. 200): D = 100 mm, L = 30 mm, c = 0.1 mm, mu = 0.1 Pa s, 525 N
    at 1500 rpm give K = [[12.81, 16.39], [-25.06, 8.815]] MN/m and C = [[232.9, -81.92], [-81.92,
    294.9]] kN s/m (read from the transcription in github.com/TuubaLord/UJO, test_compute_K_C.py,
    not from the book itself); with the load along -y our fixed frame is theirs."""
    a, b = _friswell_a_b(0.5)
    k, c = jb.short_bearing_dimensionless(0.5)  # load frame: u = -y, v = +x
    np.testing.assert_allclose(jb.load_frame_to_fixed(k), a, rtol=1e-13)
    np.testing.assert_allclose(jb.load_frame_to_fixed(c), b, rtol=1e-13)
    r = jb.short_bearing(G, 525.0, 1500 * PI / 30)
    np.testing.assert_allclose(r.stiffness / 1e6, [[12.81, 16.39], [-25.06, 8.815]], rtol=5e-4)
    np.testing.assert_allclose(r.damping / 1e3, [[232.9, -81.92], [-81.92, 294.9]], rtol=5e-4)
    assert r.coefficients()["k_yx"] == pytest.approx(-25.06e6, rel=5e-4)
    # S_s = mu Omega D L^3 / (8 W c^2) and its closed form in epsilon (Friswell et al.)
    e = r.eccentricity_ratio
    closed = (1 - e**2) ** 2 / (PI * e * math.sqrt(1 + (16 / PI**2 - 1) * e**2))
    assert r.modified_sommerfeld_number == pytest.approx(closed, rel=1e-10)
    assert r.modified_sommerfeld_number == pytest.approx(0.1 * 1500 * PI / 30 * 0.1 * 0.03**3 / (8 * 525 * 1e-8))
    assert r.min_film_thickness_m == pytest.approx(1e-4 * (1 - e))


@pytest.mark.parametrize(("e", "ld", "tol"), [(0.3, 0.1, 0.01), (0.5, 0.1, 0.02), (0.5, 0.05, 0.01)])
def test_the_finite_bearing_tends_to_the_short_one(e, ld, tol):
    """Reynolds' equation (240 x 20 grid, Swift-Stieber) against the closed forms as L/D -> 0: the
    load and the eight coefficients at the same epsilon.  The finite-length correction is about
    1.8 (L/D)^2 at epsilon = 0.5, so 2 % at L/D = 0.1, 1 % at 0.05; 0.8 % at epsilon = 0.3, L/D = 0.1."""
    g = Journal(0.1, 0.1 * ld, 1e-4, 0.1)
    grid = {"n_theta": 240, "n_z": 20}
    load, phi = fj.finite_bearing_load_capacity(g, e, 100.0, **grid)
    short = jb.short_bearing(g, jb.short_bearing_load_capacity(g, e, 100.0), 100.0)
    assert load == pytest.approx(short.load_n, rel=tol)
    assert phi == pytest.approx(short.attitude_angle_rad, abs=tol)
    r = fj.finite_bearing(g, load, 100.0, **grid)
    assert r.eccentricity_ratio == pytest.approx(e, abs=1e-9)
    for mine, closed in ((r.stiffness, short.stiffness), (r.damping, short.damping)):
        assert np.abs(mine - closed).max() <= tol * np.abs(closed).max()


def test_the_finite_bearing_tends_to_the_long_one():
    """Half-Sommerfeld film against the long bearing's closed form (Sommerfeld substitution):
    W = 6 mu Omega R^3 L / c^2 * epsilon sqrt(pi^2 - epsilon^2 (pi^2 - 4)) / ((2 + epsilon^2)(1 -
    epsilon^2)), tan(phi) = pi sqrt(1 - epsilon^2) / (2 epsilon).  At epsilon = 0.5 the load ratio
    rises with L/D (end leakage): 0.785 at L/D = 4, 0.94 at 16; the attitude within 1 deg at 4."""
    e, speed = 0.5, 100.0
    ratios = []
    for ld in (1, 2, 4, 16):
        g = Journal(0.1, 0.1 * ld, 1e-4, 0.1)
        load, phi = fj.finite_bearing_load_capacity(g, e, speed, cavitation="half_sommerfeld")
        long = 6 * g.viscosity * speed * g.radius**3 * g.length / g.radial_clearance**2
        long *= e * math.sqrt(PI**2 - e**2 * (PI**2 - 4)) / ((2 + e**2) * (1 - e**2))
        ratios.append(load / long)
        if ld == 4:
            assert ratios[-1] == pytest.approx(0.785, abs=0.01)
            assert math.degrees(phi) == pytest.approx(
                math.degrees(math.atan2(PI * math.sqrt(1 - e**2), 2 * e)), abs=1.1
            )
    assert all(a < b for a, b in zip(ratios, ratios[1:])) and ratios[-1] == pytest.approx(1.0, abs=0.065)


#: Someya (ed.), Journal-Bearing Databook (Springer 1989), two-axial-groove bearing, L/D = 0.5, p. 14
#: (transcribed in github.com/VictorLier/Tribology, Assignment2/Someya.py): epsilon -> S, phi (deg),
#: K = k c / W, B = c c Omega / W with x along the load
SOMEYA = {
    0.3: (1.24, 64.1, [[2.07, 4.27], [-2.56, 2.34]], [[8.50, 2.32], [2.32, 4.73]]),
    0.5: (0.517, 51.1, [[2.89, 3.57], [-0.924, 2.03]], [[6.81, 2.10], [2.10, 2.60]]),
    0.6: (0.323, 44.7, [[3.65, 3.62], [-0.427, 1.92]], [[6.81, 2.08], [2.08, 2.06]]),
}


@pytest.mark.parametrize("e", sorted(SOMEYA))
def test_someya_two_axial_groove_table_at_l_over_d_one_half(e):
    """Our plain 360 deg bearing (60 x 20, Swift-Stieber) against Someya's two-axial-groove one: the
    Sommerfeld number within 2 %; the grooves (+-90 deg from the load) start the film later there,
    so the attitude is within 6 deg and each coefficient within 20 % of its matrix's largest."""
    s, phi, k, b = SOMEYA[e]
    g = Journal(0.1, 0.05, 1e-4, 0.1)
    r = fj.finite_bearing(g, fj.finite_bearing_load_capacity(g, e, 100.0)[0], 100.0)
    assert r.sommerfeld_number == pytest.approx(s, rel=0.02)
    assert math.degrees(r.attitude_angle_rad) == pytest.approx(phi, abs=6.0)
    assert np.abs(r.dimensionless_stiffness - k).max() <= 0.2 * np.abs(k).max()
    assert np.abs(r.dimensionless_damping - b).max() <= 0.2 * np.abs(b).max()


def _lund_critical_mass(k: np.ndarray, c: np.ndarray) -> tuple[float, float]:
    """Lund's threshold of a rigid rotor on its bearings (Lund 1966; as in Childs 1993, ch. 3, and
    the COMSOL Rotordynamics guide): K_eq = (k_xx c_yy + k_yy c_xx - k_xy c_yx - k_yx c_xy) / (c_xx +
    c_yy), nu^2 = ((K_eq - k_xx)(K_eq - k_yy) - k_xy k_yx) / (c_xx c_yy - c_xy c_yx), m_crit = K_eq / nu^2."""
    k_eq = (k[0, 0] * c[1, 1] + k[1, 1] * c[0, 0] - k[0, 1] * c[1, 0] - k[1, 0] * c[0, 1]) / (c[0, 0] + c[1, 1])
    nu2 = ((k_eq - k[0, 0]) * (k_eq - k[1, 1]) - k[0, 1] * k[1, 0]) / (c[0, 0] * c[1, 1] - c[0, 1] * c[1, 0])
    return k_eq / nu2, math.sqrt(nu2)


def test_oil_whip_onset_of_a_rigid_rotor_on_two_short_bearings():
    """A symmetric rigid rotor, m per bearing, W = m g on each: the speed where the least damped
    eigenvalue of [[0, I], [-K/m, -C/m]] crosses zero against Lund's closed form from the same
    coefficients (1e-6), and the whirl ratio there within 0.005 of 1/2 at this light load (epsilon 0.075)."""
    g = Journal(0.05, 0.015, 5e-5, 0.02)
    m = 5.0
    load = m * 9.81

    def growth(speed: float) -> tuple[float, float]:
        r = jb.short_bearing(g, load, speed)
        a = np.block([[np.zeros((2, 2)), np.eye(2)], [-r.stiffness / m, -r.damping / m]])
        lam = np.linalg.eigvals(a)
        top = lam[np.argmax(lam.real)]
        return float(top.real), abs(float(top.imag))

    threshold = brentq(lambda w: growth(w)[0], 50.0, 5000.0, xtol=1e-10)
    whirl = growth(threshold)[1] / threshold

    def excess_mass(speed: float) -> float:
        r = jb.short_bearing(g, load, speed)
        return _lund_critical_mass(r.stiffness, r.damping)[0] - m

    lund = brentq(excess_mass, 50.0, 5000.0, xtol=1e-10)
    assert threshold == pytest.approx(lund, rel=1e-6)
    r = jb.short_bearing(g, load, threshold)
    assert whirl == pytest.approx(_lund_critical_mass(r.stiffness, r.damping)[1] / threshold, rel=1e-6)
    assert r.eccentricity_ratio < 0.1 and whirl == pytest.approx(0.5, abs=0.005)  # light load: half-frequency whirl
    assert growth(0.9 * threshold)[0] < 0 < growth(1.1 * threshold)[0]


def test_inputs_of_any_kind_and_bad_input_refused_by_name():
    g = Journal(np.float32(0.1), torch.tensor(0.03, dtype=torch.float64), 1e-4, np.array(0.1))
    assert type(g.length) is float and g.length == 0.03
    r = jb.short_bearing(g, torch.tensor(525.0), np.float64(1500 * PI / 30))
    assert r.stiffness.dtype == np.float64 and r.stiffness[1, 0] == pytest.approx(-25.06e6, rel=5e-4)
    with pytest.raises(ValueError, match=r"radial_clearance = 0\.05: must be less than the journal's radius 0\.05 m"):
        Journal(0.1, 0.03, 0.05, 0.1)
    with pytest.raises(ValueError, match=r"viscosity = -0\.1: must be positive"):
        Journal(0.1, 0.03, 1e-4, -0.1)
    with pytest.raises(ValueError, match=r"length = nan: must be finite"):
        Journal(0.1, float("nan"), 1e-4, 0.1)
    capacity = jb.short_bearing_load_capacity(G, 0.99, 100.0)
    with pytest.raises(
        ValueError,
        match=r"load_n = 1e\+07 N: more than the bearing carries at this speed, " + re.escape(f"{capacity:g} N"),
    ):
        jb.short_bearing(G, 1e7, 100.0)
    with pytest.raises(ValueError, match=r"load_n = 525 N at speed_rad_s = 0: .* capacity, .* is 0 N"):
        jb.short_bearing(G, 525.0, 0.0)
    with pytest.raises(ValueError, match=r"load_n = 1e\+07 N: more than the bearing carries"):
        fj.finite_bearing(G, 1e7, 100.0)
    with pytest.raises(ValueError, match=r"speed_rad_s = -1\.0: must be finite and >= 0"):
        jb.short_bearing(G, 525.0, -1.0)
    with pytest.raises(ValueError, match=r"cavitation = 'elrod'"):
        fj.finite_bearing(G, 525.0, 100.0, cavitation="elrod")
    unloaded = jb.short_bearing(G, 0.0, 100.0)  # epsilon = 0: K = mu Omega R L^3 / c^3 [[0, pi/4], [-pi/4, 0]]
    scale = G.viscosity * 100.0 * G.radius * G.length**3 / G.radial_clearance**3
    np.testing.assert_allclose(unloaded.stiffness_load_frame / scale, [[0, PI / 4], [-PI / 4, 0]], atol=1e-15)
    np.testing.assert_allclose(unloaded.damping_load_frame * 100.0 / scale, [[PI / 2, 0], [0, PI / 2]], atol=1e-15)
