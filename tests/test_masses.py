"""Lumped parts (issue 26, item 1): point masses with their inertias, and rigid disks beside
elastic ones, proven against a rigid disk, the gyroscopic Jeffcott rotor's closed form and the
exact frequency equation of a simply supported beam carrying a central mass."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import torch
from scipy.optimize import brentq

import torchrotor as tr
from torchrotor.model import PointMass
from torchrotor.testing import STEEL
from torchrotor.units import rpm_to_rad_s


def _with_disk_as_mass(rotor: tr.Rotor, i: int) -> tr.Rotor:
    """The rotor with disks[i] replaced by a point mass of its mass and inertias."""
    d, mat = rotor.disks[i], rotor.disk_material(i)
    mass = PointMass(d.position, d.mass(mat), d.polar_inertia(mat), d.diametral_inertia(mat))
    return rotor.replace(disks=tuple(x for k, x in enumerate(rotor.disks) if k != i), masses=(mass,))


def test_a_point_mass_is_a_rigid_disk_of_the_same_mass_and_inertias(paper_rotor):
    """Disk 1 made rigid, and the same disk replaced by a point mass of its m, J_x, J_y: the same
    eq. (17) to round-off (every matrix, 1e-13 of its norm) and the same modes (1e-9)."""
    rotor = paper_rotor.with_basis(elements_per_span=2)
    rigid = rotor.replace(disks=tuple(dataclasses.replace(d, rigid=i == 1) for i, d in enumerate(rotor.disks)))
    assert rigid.layout().rigid_disks == (False, True, False, False)
    a, b = tr.discretise(rigid), tr.discretise(_with_disk_as_mass(rigid, 1))
    assert a.layout.n == tr.discretise(rotor).layout.n - a.layout.n_disk_modes  # disk 1's plate modes gone
    for name in ("mass", "gyroscopic", "stiffness", "stiffness_2"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x - y).abs().max() <= 1e-13 * x.abs().max(), name
    rpm = [0.0, 3000.0]
    fa = tr.solve(a, rpm=rpm, cutoff_hz=None).lowest(16).eigenvalues
    fb = tr.solve(b, rpm=rpm, cutoff_hz=None).lowest(16).eigenvalues
    assert ((fa - fb).abs() / fa.abs()).max() < 1e-9


def test_a_rigid_disk_keeps_its_place_in_the_results(paper_rotor):
    """A rigid disk among elastic ones: its strain-energy part is zero, its deflection is zero,
    the elastic disks' parts and shapes are where they were, and the mode types still read."""
    rotor = paper_rotor.replace(
        disks=tuple(dataclasses.replace(d, rigid=i == 2) for i, d in enumerate(paper_rotor.disks))
    )
    modes = tr.solve(rotor, rpm=[3000.0]).lowest(12)
    energy = modes.strain_energy_fractions()
    assert modes.part_names[3:] == ["disk_0", "disk_1", "disk_2", "disk_3"]
    assert energy[..., 5].abs().max() == 0.0  # disk_2 is rigid
    assert torch.allclose(energy.sum(-1), torch.ones(()).to(energy), atol=1e-12)
    r = torch.linspace(float(rotor.disks[2].hub_radius), float(rotor.disks[2].rim_radius), 5, dtype=torch.float64)
    assert modes.disk_deflection(2, r).abs().max() == 0.0
    assert modes.disk_deflection(3, torch.linspace(0.38, 1.75, 5, dtype=torch.float64)).abs().max() > 0
    assert set(modes.mode_types().unique().tolist()) <= {0, 1, 2}
    assert tr.Rotor.from_toml_string(rotor.to_toml_string()) == rotor  # `rigid = true` in [[disks]]


def _pinned_shaft(length: float, radius: float, density: float, supports: float) -> tr.Rotor:
    """A uniform solid shaft on two very stiff bearings at its ends (pinned: they do not resist tilt)."""
    material = dataclasses.replace(STEEL, density=density)
    ei = STEEL.youngs_modulus * math.pi * radius**4 / 4
    k = supports * 48 * ei / length**3
    return tr.Rotor(
        material=material,
        sections=(tr.Section(0.0, length, radius),),
        bearings=(tr.Bearing(0.0, k=k), tr.Bearing(length, k=k)),
        basis=tr.Basis(family="local", elements_per_span=6),
    )


def test_a_gyroscopic_rigid_disk_at_midspan_of_a_massless_simply_supported_shaft():
    """The classical Jeffcott rotor with gyroscopics: a point mass m, I_t, I_p at midspan of a
    massless pinned shaft translates at sqrt(k / m), 1 / k = L^3 / (48 EI) + L / (4 kappa G A), and
    tilts at I_t w^2 -/+ I_p Omega w = k_theta (forward / backward), 1 / k_theta = L / (12 EI) +
    1 / (L kappa G A) (Timoshenko statics: the shear terms are 2e-4 and 9e-4 of the bending ones
    here, and are checked, not neglected).  The shaft's mass is 1e-5 of the disk's and its bearings
    are 1e5 x k (a lighter shaft or stiffer bearings leave float64 too few digits: the shaft's own
    modes sit at 1e5 Hz): together they lower the frequencies by 5e-6 (translation) and 7e-6
    (tilt), measured on 4 and 8 elements per span alike, hence 1.5e-5."""
    L, r = 1.0, 0.01
    m, i_t, i_p = 100.0, 0.5, 1.0
    shaft = _pinned_shaft(L, r, density=1e-5 * m / (math.pi * r**2 * L), supports=1e5)
    rotor = shaft.replace(masses=(PointMass(L / 2, m, polar_inertia=i_p, transverse_inertia=i_t),))
    ei = STEEL.youngs_modulus * math.pi * r**4 / 4
    kappa = float(tr.RotorBatch.stack(rotor).section_shear_coefficient[0, 0])
    ga = STEEL.shear_modulus * math.pi * r**2
    k = 1.0 / (L**3 / (48 * ei) + L / (4 * kappa * ga))
    k_theta = 1.0 / (L / (12 * ei) + 1.0 / (L * kappa * ga))
    for rpm in (0.0, 3000.0):
        omega = rpm_to_rad_s(rpm)
        modes = tr.solve(rotor, rpm=[rpm], cutoff_hz=None)
        f = modes.shaft_view_hz[0, 0].numpy()
        want_translation = math.sqrt(k / m) / (2 * math.pi)
        root = math.sqrt((i_p * omega) ** 2 + 4 * i_t * k_theta)
        forward = (i_p * omega + root) / (2 * i_t) / (2 * math.pi)
        backward = (-i_p * omega + root) / (2 * i_t) / (2 * math.pi)
        expected = (
            (want_translation, 1, 1.5e-5),
            (want_translation, -1, 1.5e-5),
            (forward, 1, 1.5e-5),
            (backward, -1, 1.5e-5),
        )
        for want, sign, tol in expected:
            got = f[np.argmin(np.abs(f - sign * want))]
            assert abs(got - sign * want) < tol * want, (rpm, want, got)


def test_a_simply_supported_beam_with_a_central_mass_meets_its_frequency_equation():
    """Euler-Bernoulli, a pinned uniform beam of mass rho A L carrying a central point mass
    M = alpha rho A L: its symmetric modes solve alpha s (tan s - tanh s) = 2, s = beta L / 2,
    omega = beta^2 sqrt(EI / rho A) (derived in docs/theory.md; alpha -> 0 gives beta L = pi, and
    large alpha the static 48 EI / (M L^3)).  A slender shaft (L / r = 2500) on supports 1e7 x
    48 EI / L^3: shear and rotary inertia move the first mode by ~(beta r)^2 = 1e-6."""
    L, r = 5.0, 0.002
    shaft = _pinned_shaft(L, r, density=STEEL.density, supports=1e7)
    beam_mass = STEEL.density * math.pi * r**2 * L
    for alpha in (0.5, 2.0):
        rotor = shaft.replace(masses=(PointMass(L / 2, alpha * beam_mass),))
        s = brentq(lambda s: alpha * s * (math.tan(s) - math.tanh(s)) - 2.0, 1e-6, math.pi / 2 - 1e-12)
        beta = 2 * s / L
        want = beta**2 * math.sqrt(STEEL.youngs_modulus * math.pi * r**4 / 4 / (STEEL.density * math.pi * r**2))
        got = tr.solve(rotor, rpm=[0.0], cutoff_hz=None).lowest(1, "forward").shaft_view_hz[0, 0, 0]
        assert abs(float(got) * 2 * math.pi - want) < 3e-6 * want, (alpha, float(got) * 2 * math.pi, want)


@pytest.mark.parametrize(
    "change, field",
    [
        (dict(position=99.0), "masses[0].position"),
        (dict(mass=-1.0), "mass"),
        (dict(polar_inertia=-0.1), "polar_inertia"),
        (dict(transverse_inertia=float("nan")), "transverse_inertia"),
    ],
)
def test_a_bad_point_mass_is_refused_by_name(paper_rotor, change, field):
    good = dict(position=10.0, mass=100.0)
    with pytest.raises(tr.RotorValidationError, match=field.replace("[", r"\[").replace("]", r"\]")):
        paper_rotor.replace(masses=(PointMass(**{**good, **change}),))


def test_a_mass_is_a_knot_and_a_design_number(paper_rotor):
    """A mass's position is a knot of the local basis (the jump of the shear force lies on an
    element boundary), and its numbers are paths like any other."""
    rotor = paper_rotor.replace(masses=(PointMass(10.0, 500.0, 20.0, 10.0),))
    nodes = tr.discretise(rotor).shaft_basis.nodes  # type: ignore[attr-defined]
    assert (nodes - 10.0).abs().min() < 1e-12
    assert rotor.with_value("masses[0].mass", 800.0).masses[0].mass == 800.0
    heavier = tr.solve(rotor.with_value("masses[0].mass", 800.0), rpm=[0.0]).lowest(1, "forward").shaft_view_hz
    assert heavier < tr.solve(rotor, rpm=[0.0]).lowest(1, "forward").shaft_view_hz
