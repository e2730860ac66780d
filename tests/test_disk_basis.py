"""Tests for torchrotor.basis.disk: clamped-free one-nodal-diameter annular plate modes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from plate_reference import spinning_plate_frequencies

from torchrotor.basis.disk import DiskModes, centrifugal_stress_resultants, clamped_free_betas, disk_modes

# Paper section 4: hub radius, disk thickness and material of the turbine-generator disks.
A, H, RHO, E, NU = 0.38, 0.2, 7700.0, 1.9e11, 0.3
OUTER_RADII = (1.75, 1.55)


def paper_disk(b: float, n_modes: int) -> DiskModes:
    return disk_modes(A, b, H, RHO, E, NU, n_modes)


def reference(b: float, omega_spin: float, n_modes: int) -> np.ndarray:
    return spinning_plate_frequencies(A, b, H, RHO, E, NU, omega_spin, n_modes)


@pytest.mark.parametrize(("b", "paper_hz"), [(1.75, 79.26), (1.55, 110.09)])
def test_paper_fundamental_frequency(b, paper_hz):
    # The paper (Figure 5, section 5) quotes 4 significant figures: rounding error <= 6.3e-5.
    modes = paper_disk(b, 1)
    assert modes.frequencies_hz[0] == pytest.approx(paper_hz, rel=1e-4)


@pytest.mark.parametrize("b", OUTER_RADII)
def test_betas_match_strong_form_collocation(b):
    # Collocation of the ODE is accurate to ~1e-9 in omega (self-convergence), so 1e-7 on beta
    # (beta ~ sqrt(omega)) leaves two orders of margin while still catching a wrong root or BC.
    modes = paper_disk(b, 5)
    omega_ref = reference(b, 0.0, 5)
    beta_ref = (omega_ref**2 * RHO * H * b**4 / modes.flexural_rigidity) ** 0.25
    np.testing.assert_allclose(modes.betas, beta_ref, rtol=1e-7)
    np.testing.assert_allclose(clamped_free_betas(A / b, NU, 5), modes.betas, rtol=0, atol=0)


@pytest.mark.parametrize("b", OUTER_RADII)
def test_mass_identity_and_elastic_diagonal(b):
    # Exact eigenfunctions: orthonormal in mass and, because they satisfy all four BCs, the
    # energy stiffness equals diag(omega^2).  Only quadrature/rounding remain (~1e-14).
    modes = paper_disk(b, 5)
    mats = modes.matrices()
    omega2 = modes.omegas**2
    np.testing.assert_allclose(mats.mass, np.eye(5), rtol=0, atol=1e-10)
    assert np.max(np.abs(mats.elastic - np.diag(omega2))) <= 1e-10 * omega2.max()


def _bc_residuals(modes: DiskModes) -> np.ndarray:
    """The four BCs per mode, made dimensionless with x = beta r / b and the mode's peak |R|."""
    a, b, nu = modes.inner_radius, modes.outer_radius, modes.poisson_ratio
    ra = [modes.radial(a, k) for k in range(2)]
    rb = [modes.radial(b, k) for k in range(4)]
    moment = rb[2] + nu * (rb[1] / b - rb[0] / b**2)
    shear = rb[3] + rb[2] / b - (3 - nu) * rb[1] / b**2 + (3 - nu) * rb[0] / b**3
    length = b / modes.betas  # one unit of x
    peak = np.abs(modes.radial(np.linspace(a, b, 2001))).max(axis=1)
    return np.stack([ra[0], ra[1] * length, moment * length**2, shear * length**3]) / peak


@pytest.mark.parametrize("b", OUTER_RADII)
def test_modes_satisfy_boundary_conditions(b):
    residuals = _bc_residuals(paper_disk(b, 6))
    assert np.max(np.abs(residuals)) < 1e-9


@pytest.mark.parametrize("b", OUTER_RADII)
def test_mode_n_has_n_nodal_circles(b):
    # Guards against a root skipped by the sign-change scan: mode n must have n interior zeros.
    modes = paper_disk(b, 6)
    r = np.linspace(A, b, 4001)[1:]
    values = modes.radial(r)
    sign_changes = np.count_nonzero(np.diff(np.signbit(values), axis=1), axis=1)
    np.testing.assert_array_equal(sign_changes, np.arange(6))
    assert np.all(modes.matrices().moment > 0.0)  # documented sign convention


@pytest.mark.parametrize("b", OUTER_RADII)
def test_default_quadrature_converged(b):
    # 64 Gauss-Legendre points vs 200: the default is exact to rounding for up to 6 modes.
    modes = paper_disk(b, 6)
    coarse, fine = modes.matrices(), modes.matrices(200)
    for name in ("mass", "elastic", "centrifugal", "moment"):
        x, y = getattr(coarse, name), getattr(fine, name)
        assert np.max(np.abs(x - y)) <= 1e-12 * np.max(np.abs(y)), name


@pytest.mark.parametrize("b", OUTER_RADII)
def test_stress_resultants(b):
    scale = RHO * H * b**2  # size of N per Omega^2
    n_r_a, n_t_a = centrifugal_stress_resultants(A, A, b, RHO, H, NU)
    n_r_b, _ = centrifugal_stress_resultants(b, A, b, RHO, H, NU)
    assert abs(n_r_b) < 1e-13 * scale  # traction-free rim
    assert abs(n_t_a - NU * n_r_a) < 1e-13 * scale  # u_r(a) = r (N_theta - nu N_r) / (E h) = 0
    assert n_r_a > 0 and n_t_a > 0

    # Radial equilibrium d(r N_r)/dr - N_theta + rho h r^2 = 0; 5-point stencil error ~ step^4.
    r = np.linspace(A, b, 7)[1:-1]
    step = 1e-3

    def r_n_r(x):
        return x * centrifugal_stress_resultants(x, A, b, RHO, H, NU)[0]

    derivative = (r_n_r(r - 2 * step) - 8 * r_n_r(r - step) + 8 * r_n_r(r + step) - r_n_r(r + 2 * step)) / (12 * step)
    _, n_theta = centrifugal_stress_resultants(r, A, b, RHO, H, NU)
    np.testing.assert_allclose(derivative - n_theta + RHO * H * r**2, 0.0, atol=1e-9 * scale)


@pytest.mark.parametrize("b", OUTER_RADII)
@pytest.mark.parametrize("omega_spin", [100.0, 300.0])
def test_centrifugal_stiffening_matches_spinning_plate(b, omega_spin):
    # Rayleigh-Ritz with 6 stationary modes converges from above (observed +1e-8 at 100 rad/s,
    # +1e-6 at 300 rad/s for the fundamental); 1e-4 bounds that truncation comfortably.
    mats = paper_disk(b, 6).matrices()
    ritz = np.sqrt(np.linalg.eigvalsh(mats.elastic + omega_spin**2 * mats.centrifugal))
    exact = reference(b, omega_spin, 1)[0]
    assert ritz[0] == pytest.approx(exact, rel=1e-4)
    assert ritz[0] >= exact * (1 - 1e-8)  # upper bound, up to collocation error
    assert ritz[0] > paper_disk(b, 1).omegas[0]  # spin stiffens


def test_zero_modes():
    modes = paper_disk(1.75, 0)
    assert modes.betas.shape == (0,) and modes.coefficients.shape == (0, 4)
    assert modes.omegas.shape == (0,) and modes.frequencies_hz.shape == (0,)
    assert modes.radial(np.linspace(A, 1.75, 5), 2).shape == (0, 5)
    mats = modes.matrices()
    assert mats.mass.shape == mats.elastic.shape == mats.centrifugal.shape == (0, 0)
    assert mats.moment.shape == (0,)
    assert clamped_free_betas(A / 1.75, NU, 0).shape == (0,)


@pytest.mark.parametrize("derivative", [1, 2, 3])
def test_radial_derivatives_match_finite_differences(derivative):
    # 4th-order central differences with step 1e-4 m: truncation ~1e-14, rounding ~1e-11 relative.
    modes = paper_disk(1.75, 5)
    r = np.linspace(0.4, 1.7, 11)
    step = 1e-4

    def f(x):
        return modes.radial(x, derivative - 1)

    fd = (f(r - 2 * step) - 8 * f(r - step) + 8 * f(r + step) - f(r + 2 * step)) / (12 * step)
    exact = modes.radial(r, derivative)
    scale = np.abs(exact).max(axis=1, keepdims=True)
    np.testing.assert_allclose(fd / scale, exact / scale, rtol=0, atol=1e-7)


def test_radial_accepts_scalars_and_rejects_bad_derivative():
    modes = paper_disk(1.55, 3)
    assert modes.radial(1.0).shape == (3,)
    np.testing.assert_allclose(modes.radial(A), 0.0, atol=1e-12 * np.abs(modes.radial(1.55)).max())
    with pytest.raises(ValueError):
        modes.radial(1.0, 4)


def test_root_cache_is_prefix_consistent():
    # The scan grid is independent of n_modes, so fewer modes give bit-identical roots.
    ratio = A / 1.75
    many = clamped_free_betas(ratio, NU, 8)
    np.testing.assert_array_equal(clamped_free_betas(ratio, NU, 3), many[:3])
    assert np.all(np.diff(many) > 0)
    many[0] = -1.0  # returned arrays are copies, not the cache
    assert clamped_free_betas(ratio, NU, 8)[0] > 0


@pytest.mark.parametrize(
    "args",
    [
        (0.38, 0.38, H, RHO, E, NU, 2),
        (0.5, 0.4, H, RHO, E, NU, 2),
        (0.0, 1.0, H, RHO, E, NU, 2),
        (0.38, 1.75, -H, RHO, E, NU, 2),
        (0.38, 1.75, H, RHO, E, 0.6, 2),
        (0.38, 1.75, H, RHO, E, NU, -1),
    ],
)
def test_invalid_inputs(args):
    with pytest.raises(ValueError):
        disk_modes(*args)


@settings(max_examples=25, deadline=None)
@given(ratio=st.floats(min_value=0.1, max_value=0.9), nu=st.floats(min_value=0.0, max_value=0.49))
def test_orthonormal_for_any_geometry(ratio, nu):
    # Scaled Bessel columns keep the BC system well conditioned at every a/b: the basis stays
    # exactly orthonormal with diag(omega^2) stiffness and satisfies its BCs.
    modes = disk_modes(ratio, 1.0, 0.02, 7800.0, 2.1e11, nu, 6)
    mats = modes.matrices()
    omega2 = modes.omegas**2
    np.testing.assert_allclose(mats.mass, np.eye(6), rtol=0, atol=1e-10)
    assert np.max(np.abs(mats.elastic - np.diag(omega2))) <= 1e-10 * omega2.max()
    assert np.max(np.abs(_bc_residuals(modes))) < 1e-9
