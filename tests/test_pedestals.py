"""Flexible supports (issue 26, item 2): bearings on pedestals (a mass on a spring and a damper to
the ground, per direction), proven against the series of two springs, the two-mass closed form
of a Jeffcott rotor on pedestals, and the stationary form."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import torch

import torchrotor as tr
from torchrotor.model import Pedestal, PointMass
from torchrotor.testing import STEEL


def test_a_massless_pedestal_is_the_series_of_the_two_springs(paper_rotor):
    """Undamped: a bearing k on a massless pedestal k_p is the bearing k k_p / (k + k_p) (1e-12)."""
    undamped = paper_rotor.replace(
        bearings=tuple(dataclasses.replace(b, c=0.0, c_cross=0.0) for b in paper_rotor.bearings)
    )
    kp = 1.5e9
    on = undamped.replace(bearings=tuple(dataclasses.replace(b, pedestal=Pedestal(k=kp)) for b in undamped.bearings))
    series = undamped.replace(
        bearings=tuple(dataclasses.replace(b, k=b.k * kp / (b.k + kp)) for b in undamped.bearings)  # type: ignore[operator]
    )
    assert tr.discretise(on).layout.n_pedestals == 0  # condensed: no coordinates of its own
    a = tr.solve(on, rpm=[0.0, 3000.0]).lowest(10, "forward").shaft_view_hz
    b = tr.solve(series, rpm=[0.0, 3000.0]).lowest(10, "forward").shaft_view_hz
    assert ((a - b).abs() / b).max() < 1e-12


def _jeffcott_on_pedestals(k_bearing: float, pedestal: Pedestal) -> tuple[tr.Rotor, float]:
    """A point mass of 100 kg at midspan of a light pinned shaft (1e-5 of its mass), its two bearings
    on pedestals; and the shaft's midspan stiffness k_s (Timoshenko: bending and shear)."""
    L, r, m = 1.0, 0.01, 100.0
    material = dataclasses.replace(STEEL, density=1e-5 * m / (math.pi * r**2 * L))
    rotor = tr.Rotor(
        material=material,
        sections=(tr.Section(0.0, L, r),),
        bearings=(tr.Bearing(0.0, k=k_bearing, pedestal=pedestal), tr.Bearing(L, k=k_bearing, pedestal=pedestal)),
        masses=(PointMass(L / 2, m),),
        basis=tr.Basis(family="local", elements_per_span=6),
    )
    ei = STEEL.youngs_modulus * math.pi * r**4 / 4
    kappa = float(tr.RotorBatch.stack(rotor).section_shear_coefficient[0, 0])
    return rotor, 1.0 / (L**3 / (48 * ei) + L / (4 * kappa * STEEL.shear_modulus * math.pi * r**2))


def _two_mass_hz(m: float, k_connection: float, m_p: float, k_p: float) -> np.ndarray:
    """The symmetric modes of m on k_connection to both pedestals (2 m_p on 2 k_p to the ground):
    det [[k_c - m w^2, -k_c], [-k_c, k_c + 2 k_p - 2 m_p w^2]] = 0, Hz, ascending."""
    a, b, c = 2 * m * m_p, -(m * (k_connection + 2 * k_p) + 2 * m_p * k_connection), 2 * k_connection * k_p
    w2 = np.roots([a, b, c])
    return np.sort(np.sqrt(w2.real)) / (2 * math.pi)


def test_a_jeffcott_rotor_on_pedestals_meets_the_two_mass_closed_form():
    """The symmetric (translational) modes of a Jeffcott rotor whose bearings sit on pedestals are
    those of two masses: the rotor's m on the shaft and bearings in series, k_c = 1 / (1 / k_s +
    1 / (2 k_b)), to both pedestals (2 m_p on 2 k_p).  Both roots, at rest and at speed (a point mass
    has no gyroscopics), in x and y, to 1.5e-5 (the light shaft's own mass, 1e-5)."""
    k_b, m_p, k_p = 2e6, 20.0, 1e6
    rotor, k_s = _jeffcott_on_pedestals(k_b, Pedestal(k=k_p, mass=m_p))
    assert tr.discretise(rotor).layout.n_pedestals == 2
    want = _two_mass_hz(100.0, 1.0 / (1.0 / k_s + 1.0 / (2 * k_b)), m_p, k_p)
    for rpm in (0.0, 3000.0):
        f = tr.solve(rotor, rpm=[rpm], cutoff_hz=None).shaft_view_hz[0, 0].numpy()
        for w in want:
            for sign in (1, -1):  # a forward and a backward circle of each
                assert np.min(np.abs(f - sign * w)) < 1.5e-5 * w, (rpm, w, sign)


def test_anisotropic_pedestals_go_through_the_stationary_form():
    """Pedestals stiffer in y (k_yy = 3 k_p): the x modes are the two-mass roots with k_p, the y
    modes with k_yy; the complex form refuses them by name and a Campbell sweep takes the
    stationary form.  Isotropic pedestals: the stationary form equals the complex one (1e-9)."""
    k_b, m_p, k_p = 2e6, 20.0, 1e6
    rotor, k_s = _jeffcott_on_pedestals(k_b, Pedestal(k=k_p, mass=m_p, k_yy=3 * k_p))
    k_c = 1.0 / (1.0 / k_s + 1.0 / (2 * k_b))
    f = tr.stationary_modes(rotor, rpm=[0.0]).frequency_hz[0, 0].numpy()
    for w in (*_two_mass_hz(100.0, k_c, m_p, k_p), *_two_mass_hz(100.0, k_c, m_p, 3 * k_p)):
        assert np.min(np.abs(f - w)) < 1.5e-5 * w, w
    with pytest.raises(ValueError, match=r"bearings\[0\] is anisotropic"):
        tr.solve(rotor, rpm=[0.0])
    assert tr.campbell(rotor, rpm=[0.0, 1000.0]).form == "stationary"
    iso, _ = _jeffcott_on_pedestals(k_b, Pedestal(k=k_p, mass=m_p, c=50.0))
    a = tr.solve(iso, rpm=[3000.0], cutoff_hz=None).lowest(4, "forward").stationary_eigenvalues
    b = tr.stationary_modes(iso, rpm=[3000.0]).lowest(4, "forward").stationary_eigenvalues
    assert ((a - b).abs() / a.abs()).max() < 1e-9


def test_pedestals_keep_the_reduced_solve(paper_rotor):
    """Heavy damped pedestals under the paper rotor: the default reduced solve agrees with the full
    one within its error estimate, and the pedestals' springs count in the bearings' energy."""
    rotor = paper_rotor.replace(
        bearings=tuple(
            dataclasses.replace(b, pedestal=Pedestal(k=2e9, mass=5000.0, c=2e5)) for b in paper_rotor.bearings
        )
    )
    reduced = tr.solve(rotor, rpm=[0.0, 3000.0]).lowest(8, "forward")
    full = tr.solve(rotor, rpm=[0.0, 3000.0], cutoff_hz=None).lowest(8, "forward")
    err = (reduced.stationary_eigenvalues - full.stationary_eigenvalues).abs() / full.stationary_eigenvalues.abs()
    assert (err <= reduced.error_estimate()).all() and err.max() < 1e-6
    energy = full.strain_energy_fractions()
    assert torch.allclose(energy.sum(-1), torch.ones(()).to(energy), atol=1e-12) and (energy[..., 2] > 0).all()
    assert tr.Rotor.from_toml_string(rotor.to_toml_string()) == rotor


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: Pedestal(k=0.0, mass=10.0), "k"),
        (lambda: Pedestal(k=1e9, mass=-1.0), "mass"),
        (lambda: Pedestal(k=1e9, mass=0.0, c=1e4), "mass"),
        (lambda: tr.Bearing(1.0, k=1e9, c=1e4, pedestal=Pedestal(k=1e9)), "pedestal.mass"),
    ],
)
def test_a_bad_pedestal_is_refused_by_name(make, field):
    with pytest.raises(tr.RotorValidationError, match=field.replace(".", r"\.")):
        make()


def test_bearing_loads_on_pedestals_are_the_rotors_weight(paper_rotor):
    """Pedestals carry the bearings, so the shaft sags further (by about the pedestals' own
    deflection under the bearing loads, W_b / k_p), but the reactions (on the relative deflection)
    still sum to the rotor's weight (1e-10)."""
    rotor = paper_rotor.replace(
        bearings=tuple(dataclasses.replace(b, pedestal=Pedestal(k=2e9, mass=5000.0)) for b in paper_rotor.bearings)
    )
    on, ground = tr.static(rotor), tr.static(paper_rotor)
    assert abs(on.reactions_n[:, 1].sum() - ground.reactions_n[:, 1].sum()) < 1e-10 * ground.weight_n
    assert on.max_deflection()[1] > ground.max_deflection()[1] + 0.5 * ground.reactions_n[:, 1].min() / 2e9


def test_masses_and_pedestals_are_design_numbers_with_exact_derivatives():
    """Issue 26: their numbers are paths like any other; d f / d p through them equals central
    finite differences of full solves (1e-5 of the derivative's scale)."""
    machine = tr.Rotor.from_toml("data/turbine_generator_train.toml")
    paths = ["masses[0].mass", "bearings[1].pedestal.k"]
    s = tr.sensitivities(machine, paths, rpm=[3000.0], n_modes=4)
    for j, path in enumerate(paths):
        p = machine.get(path)
        h = 1e-4 * p
        up, down = (
            tr.solve(machine.with_value(path, p + d), rpm=[3000.0]).lowest(4).shaft_view_hz[0, 0].numpy()
            for d in (h, -h)
        )
        fd = (up - down) / (2 * h)
        assert np.abs(s.df_dp[0, :, j] - fd).max() < 1e-5 * np.abs(fd).max(), path
