"""The paper's shaft admissible functions (section 4.1)."""

import numpy as np
import pytest
import torch

from torchrotor.basis.paper import CosineShear, FreeFreeBending, free_free_roots


def _gauss(n_sub=80, order=24):
    t, w = np.polynomial.legendre.leggauss(order)
    x = ((np.arange(n_sub)[:, None] + (t + 1) / 2) / n_sub).ravel()
    return torch.tensor(x), torch.tensor(np.tile(w / 2 / n_sub, n_sub))


def test_free_free_roots_match_the_known_values():
    # Blevins, Formulas for natural frequency and mode shape, table 8-1: 4.73004074, 7.85320462, 10.9956078
    np.testing.assert_allclose(free_free_roots(3), [4.73004074486, 7.85320462410, 10.9956078380], rtol=1e-11)
    roots = np.array(free_free_roots(40))
    # for large i, lambda_i -> (i + 1/2) pi with error ~ 2 e^{-lambda}: 1e-30 by i = 40
    assert abs(roots[-1] - 40.5 * np.pi) < 1e-12
    assert np.all(np.abs(np.cos(roots) * np.cosh(roots) - 1) < 1e-12 * np.cosh(roots))


def test_first_40_bending_functions_are_orthonormal_without_cancellation():
    x, w = _gauss()
    Y = FreeFreeBending(40)(x)
    assert torch.isfinite(Y).all() and Y.abs().max() < 2.0 + 1e-9  # |Y_i| <= 2 for the elastic ones
    gram = (Y * w) @ Y.T
    assert (gram - torch.eye(40, dtype=torch.float64)).abs().max() < 1e-10


def test_bending_functions_are_free_at_both_ends():
    ends = torch.tensor([0.0, 1.0], dtype=torch.float64)
    b = FreeFreeBending(40)
    lam = torch.tensor(free_free_roots(38), dtype=torch.float64)
    # moment Y'' and shear Y''' vanish; scaled by lambda^k to compare with O(1)
    assert (b(ends, 2)[2:] / lam[:, None] ** 2).abs().max() < 1e-12
    assert (b(ends, 3)[2:] / lam[:, None] ** 3).abs().max() < 1e-12


@pytest.mark.parametrize("k", [1, 2, 3])
def test_bending_derivatives_match_finite_differences(k):
    b = FreeFreeBending(12)
    x = torch.linspace(0.05, 0.95, 7, dtype=torch.float64)
    h = 1e-5
    fd = (b(x + h, k - 1) - b(x - h, k - 1)) / (2 * h)
    lam = max(free_free_roots(10))
    assert (fd - b(x, k)).abs().max() < 1e-6 * lam**k


def test_shear_functions_are_orthonormal_cosines():
    x, w = _gauss()
    S = CosineShear(15)(x)
    assert ((S * w) @ S.T - torch.eye(15, dtype=torch.float64)).abs().max() < 1e-12
    assert CosineShear(0)(x).shape == (0, x.numel())
