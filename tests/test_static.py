"""Gravity and bearing loads (issue 26, item 3): the static deflection and the bearings' reactions
against beam theory's closed forms (Euler-Bernoulli bending plus Timoshenko shear, supports as
springs), the equilibrium of the shipped rotor, anisotropic supports, and the command line."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fe_reference import FERotor

import torchrotor as tr
from torchrotor import Basis, Bearing, Rotor, Section
from torchrotor.basis import PaperShaftBasis
from torchrotor.solve.static import rigid_translation
from torchrotor.testing import STEEL
from torchrotor.units import STANDARD_GRAVITY

ROOT = Path(__file__).resolve().parents[1]
PAPER_ROTOR = ROOT / "data" / "turbine_generator.toml"
TORCHROTOR = Path(sys.executable).parent / "torchrotor"
G = STANDARD_GRAVITY
BASIS = Basis(family="local", elements_per_span=1, disk=0)  # fixed: no modal solve to choose a mesh


def _beam(R: float):
    """EI, kappa G A and the weight per length w of a solid steel shaft of radius R, by textbook
    formulas (Cowper's kappa for a solid circle), not by torchrotor's."""
    nu = STEEL.poisson_ratio
    A, I = math.pi * R**2, math.pi * R**4 / 4
    kappa = 6 * (1 + nu) / (7 + 6 * nu)
    shear = STEEL.youngs_modulus / (2 * (1 + nu))
    return STEEL.youngs_modulus * I, kappa * shear * A, STEEL.density * A * G


def _rotor(R, length, bearings, disks=()):
    return Rotor(material=STEEL, sections=(Section(0.0, length, R),), disks=disks, bearings=bearings, basis=BASIS)


def test_three_equal_spans_give_the_three_moment_reactions():
    """A uniform beam on supports at 0, L, 2L: 3/8 wL, 5/4 wL, 3/8 wL (Clapeyron).  The model's
    Timoshenko shaft on springs k = 1e6 x 48 EI / L^3 differs from that by the springs
    (~1e-7) and by the shear flexibility, R_B = (5/4 wL)(1 + 2.4 e)/(1 + 3 e), e = EI/(kappa G A L^2)
    = 1.8e-5 here: 1.1e-5; so 3e-5.  Solved by superposition with both included, the reactions
    are exact to 1e-9."""
    R, L = 0.005, 1.0
    EI, kGA, w = _beam(R)
    k = 1e6 * 48 * EI / L**3
    rotor = _rotor(R, 2 * L, tuple(Bearing(x, k) for x in (0.0, L, 2 * L)))
    got = tr.static(rotor).reactions_n
    np.testing.assert_allclose(got[:, 0], 0.0, atol=1e-12 * w * L)
    np.testing.assert_allclose(got[:, 1], [3 / 8 * w * L, 5 / 4 * w * L, 3 / 8 * w * L], rtol=3e-5)
    # the middle support released: the 2L span's midspan sag under w and under R_B (bending +
    # shear), the end springs' settlement, the middle spring's: R_B / k = (W - R_B) / (2k) + D_w - R_B c_R
    D_w = 5 * w * L**4 / (24 * EI) + w * L**2 / (2 * kGA)
    c_R = L**3 / (6 * EI) + L / (2 * kGA)
    R_B = (w * L / k + D_w) / (3 / (2 * k) + c_R)
    np.testing.assert_allclose(got[:, 1], [(2 * w * L - R_B) / 2, R_B, (2 * w * L - R_B) / 2], rtol=1e-9)


def test_simply_supported_midspan_sag_includes_shear():
    """5 w L^4 / (384 EI) + w L^2 / (8 kappa G A), plus the springs' settlement w L / (2k); the end
    slope of the bending part (the sections' rotation) is w L^3 / (24 EI).  The local basis holds
    the exact quartic/quadratic solution, so this is round-off (the brief asks 1e-6)."""
    R, L = 0.05, 1.2
    EI, kGA, w = _beam(R)
    k = 1e6 * 48 * EI / L**3
    res = tr.static(_rotor(R, L, (Bearing(0.0, k), Bearing(L, k))), stations=[0.0, L / 2, L])
    sag = 5 * w * L**4 / (384 * EI) + w * L**2 / (8 * kGA) + w * L / (2 * k)
    assert res.deflection_m[1, 1] == pytest.approx(-sag, rel=1e-9)
    assert res.slope_rad[0, 1] == pytest.approx(-w * L**3 / (24 * EI), rel=1e-9)
    assert res.slope_rad[2, 1] == pytest.approx(w * L**3 / (24 * EI), rel=1e-9)
    assert np.abs(res.deflection_m[:, 0]).max() <= 1e-15 * sag
    np.testing.assert_allclose(res.reactions_n[:, 1], w * L / 2, rtol=1e-12)


def test_a_point_load_between_knots_gets_its_own():
    """F at midspan, no gravity: F L^3 / (48 EI) + F L / (4 kappa G A) + F / (2k), exact (the load's
    position is made a knot of the local basis: with one element per span it is not one)."""
    R, L, F = 0.05, 1.2, 2.0e4
    EI, kGA, _ = _beam(R)
    k = 1e3 * 48 * EI / L**3
    res = tr.static(_rotor(R, L, (Bearing(0.0, k), Bearing(L, k))), gravity=(0, 0), forces=[(L / 2, F, 0.0)])
    (mid,) = np.flatnonzero(np.isclose(res.x_m, L / 2))
    sag = F * L**3 / (48 * EI) + F * L / (4 * kGA) + F / (2 * k)
    assert res.deflection_m[mid, 0] == pytest.approx(sag, rel=1e-9)
    np.testing.assert_allclose(res.reactions_n, [[-F / 2, 0.0], [-F / 2, 0.0]], rtol=1e-12, atol=1e-12 * F)


def test_anisotropic_supports_use_each_directions_stiffness():
    """k_xx != k_yy: gravity along +x sags in x through k_xx, along -y in y through k_yy (the other
    direction stays at rest); with cross terms the bearings of a symmetric rotor carry W/2 each
    (statically determinate) and move by A^-1 (W a / 2)."""
    R, L = 0.05, 1.2
    EI, kGA, w = _beam(R)
    kxx, kyy = 2e8, 7e8
    rotor = _rotor(R, L, tuple(Bearing(x, kxx, k_yy=kyy) for x in (0.0, L)))
    beam = 5 * w * L**4 / (384 * EI) + w * L**2 / (8 * kGA)
    along_x = tr.static(rotor, gravity=(G, 0.0), stations=[L / 2])
    along_y = tr.static(rotor, stations=[L / 2])
    assert along_x.deflection_m[0, 0] == pytest.approx(beam + w * L / (2 * kxx), rel=1e-9)
    assert along_y.deflection_m[0, 1] == pytest.approx(-(beam + w * L / (2 * kyy)), rel=1e-9)
    assert abs(along_x.deflection_m[0, 1]) <= 1e-15 * beam and abs(along_y.deflection_m[0, 0]) <= 1e-15 * beam
    A = np.array([[kxx, 3e7], [-9e7, kyy]])
    cross = _rotor(R, L, tuple(Bearing(x, kxx, k_cross=A[0, 1], k_yx=A[1, 0], k_yy=kyy) for x in (0.0, L)))
    gravity = np.array([3.0, -8.0])
    res = tr.static(cross, gravity=gravity)
    W = w / G * L * gravity
    np.testing.assert_allclose(res.reactions_n, [-W / 2, -W / 2], rtol=1e-10)
    np.testing.assert_allclose(res.bearing_deflection_m, [np.linalg.solve(A, W / 2)] * 2, rtol=1e-10)


def test_the_paper_rotors_reactions_balance_its_weight(paper_rotor):
    """Four bearings (statically indeterminate), four disks: the reactions sum to minus the weight
    to round-off, and the weight is the shaft's and the disks' mass (from their dimensions) times g;
    so too at speed, with cross-coupled, anisotropic bearings and a point load."""
    res = tr.static(paper_rotor)
    shaft = sum(
        paper_rotor.material.density * math.pi * (s.outer_radius**2 - s.inner_radius**2) * (s.end - s.start)
        for s in paper_rotor.sections
    )
    disks = sum(
        paper_rotor.material.density * d.thickness * math.pi * (d.rim_radius**2 - d.hub_radius**2)
        for d in paper_rotor.disks
    )
    assert res.mass_kg == pytest.approx(shaft + disks, rel=1e-12)
    weight = (shaft + disks) * G
    np.testing.assert_allclose(res.reactions_n.sum(0), [0.0, weight], rtol=1e-10, atol=1e-10 * weight)
    assert (res.reactions_n[:, 1] > 0).all() and (res.disk_deflection_m[:, 1] < 0).all()
    changed = paper_rotor.with_values({"bearings[*].k_cross": 4e8, "bearings[1].k_yy": 5e9, "bearings[2].k_yx": 1e8})
    loaded = tr.static(changed, gravity=(2.0, -9.0), forces=[(16.0, 1e5, -3e5)], rpm=3000)
    np.testing.assert_allclose(loaded.reactions_n.sum(0), -loaded.total_load_n, rtol=1e-10, atol=1e-10 * weight)
    np.testing.assert_allclose(loaded.total_load_n, res.mass_kg * np.array([2.0, -9.0]) + [1e5, -3e5], rtol=1e-12)


def test_the_paper_rotors_reactions_match_an_independent_finite_element_model(paper_rotor):
    """tests/fe_reference.py (Timoshenko elements with interdependent interpolation, which solve
    the static element exactly: nodal values are exact under the consistent load M r g) on the same
    shaft, disks as their masses (a translation does not load the plates' modes), four bearings.
    Both are exact at the nodes, so they agree to round-off."""
    kappa = paper_rotor.shear_coefficients()
    sections = []
    for i, s in enumerate(paper_rotor.sections):
        m = paper_rotor.section_material(i)
        A, I = s.area, s.second_moment
        sections.append(
            (s.start, s.end, m.youngs_modulus * I, kappa[i] * m.shear_modulus * A, m.density * A, m.density * I)
        )
    disks = [(d.position, paper_rotor.disk_mass(i), 0.0, 0.0) for i, d in enumerate(paper_rotor.disks)]
    fe = FERotor(sections, disks, [(b.position, b.k, b.k_cross, b.c, b.c_cross) for b in paper_rotor.bearings])
    M, _, K, _ = fe.matrices(0.5)
    nodes = fe.mesh(0.5)
    translation = np.zeros(len(M))
    translation[0::2] = 1.0  # U = 1 at every node, the rotations 0
    U = np.linalg.solve(K, M @ translation * (-1j * G))  # gravity along -y: the imaginary part of U
    at = [int(np.argmin(np.abs(nodes - b.position))) for b in paper_rotor.bearings]
    want = np.array([-(b.k - 1j * b.k_cross) * U[2 * i] for b, i in zip(paper_rotor.bearings, at)])
    res = tr.static(paper_rotor)
    np.testing.assert_allclose(res.reactions_n[:, 1], want.imag, rtol=1e-9)  # measured: 1e-13
    np.testing.assert_allclose(res.reactions_n[:, 0], want.real, atol=1e-9 * abs(want).max())
    sag = [U[2 * int(np.argmin(np.abs(nodes - d.position)))].imag for d in paper_rotor.disks]
    np.testing.assert_allclose(res.disk_deflection_m[:, 1], sag, rtol=1e-9)


def test_bad_input_is_refused_by_name(paper_rotor):
    rotor = _rotor(0.05, 1.0, (Bearing(0.0, 1e8), Bearing(1.0, 1e8)))
    cases = [
        (dict(gravity=(1.0, 2.0, 3.0)), r"gravity = \(1.0, 2.0, 3.0\): must be \(a_x, a_y\)"),
        (dict(gravity=(float("nan"), 1.0)), r"gravity = .*NaN"),
        (dict(forces=[(3.0, 1.0, 0.0)]), r"forces\[0\] x = 3.0 m: off the shaft, which spans \[0, 1\] m"),
        (dict(forces=[(0.5, 1.0)]), r"forces\[0\] = \(0.5, 1.0\): must be \(x m, F_x N, F_y N\)"),
        (dict(stations=[0.5, 1.5]), r"stations x = 1.5 m: off the shaft"),
        (dict(rpm=-10.0), r"rpm = -10.0: must be finite and >= 0"),
    ]
    for kwargs, message in cases:
        with pytest.raises(ValueError, match=message):
            tr.static(rotor, **kwargs)
    with pytest.raises(ValueError, match=r"bearings = \[\]: this rotor has no bearings"):
        tr.static(rotor.replace(bearings=()))
    with pytest.raises(ValueError, match=r"bearings at x = \[0.5\] m .*do not hold the rotor"):
        tr.static(rotor.replace(bearings=(Bearing(0.5, 1e8),)))  # one bearing: the rotor tilts freely
    with pytest.raises(ValueError, match=r"bearings at x = \[0.0, 1.0\] m .*do not hold the rotor"):
        tr.static(rotor.replace(bearings=(Bearing(0.0, 1e8, k_yy=0.0), Bearing(1.0, 1e8, k_yy=0.0))))


class _NoConstant:
    """The paper's bending functions without Y_1 = 1: no combination of the rest is constant."""

    def __init__(self, basis):
        self.inner, self.family = basis, "paper-without-Y1"
        self.n_bending, self.n_shear = basis.n_bending - 1, basis.n_shear

    def bending(self, x, derivative=0):
        return self.inner.bending(x, derivative)[:, 1:]

    def quadrature(self, batch, order=None):
        return self.inner.quadrature(batch, order)


def test_a_basis_without_a_rigid_translation_is_refused_by_name():
    rotor = _rotor(0.05, 1.0, (Bearing(0.0, 1e8), Bearing(1.0, 1e8))).with_basis(family="paper", bending=8, shear=3)
    batch = tr.RotorBatch.stack(rotor)
    paper = PaperShaftBasis(8, 3, batch.length)
    r = rigid_translation(paper, batch, 11)
    assert float((paper.bending(batch.length[:, None] * 0.37).transpose(1, 2) @ r[:, :8, None] - 1).abs().max()) < 1e-12
    with pytest.raises(ValueError, match=r"basis.family = 'paper-without-Y1': .*cannot represent a rigid translation"):
        rigid_translation(_NoConstant(paper), batch, 10)


def test_the_commands_json_carries_the_reactions_tr_static_gives(paper_rotor):
    proc = subprocess.run(
        [str(TORCHROTOR), "static", str(PAPER_ROTOR), "--json"],
        capture_output=True,
        text=True,
        timeout=120,
        stdin=subprocess.DEVNULL,
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    want = tr.static(paper_rotor)
    got = np.array([[r["reaction_x_n"], r["reaction_y_n"]] for r in out["reactions"]])
    np.testing.assert_allclose(got, want.reactions_n, rtol=1e-12, atol=1e-6)
    assert out["weight_n"] == pytest.approx(want.weight_n, rel=1e-12) and out["files"] == []
    np.testing.assert_allclose(out["reactions_sum_n"], -np.asarray(out["total_load_n"]), rtol=1e-10)


def test_the_csv_files_and_the_figure(tmp_path, paper_rotor):
    res = tr.static(paper_rotor, gravity=(1.0, -9.0), forces=[(16.0, 0.0, -2e6)])
    paths = res.write_csv(tmp_path)
    assert [p.name for p in paths] == ["deflection.csv", "reactions.csv"]
    with open(tmp_path / "reactions.csv") as fh:
        rows = list(csv.DictReader(fh))
    np.testing.assert_allclose([[float(r["reaction_x_n"]), float(r["reaction_y_n"])] for r in rows], res.reactions_n)
    with open(tmp_path / "deflection.csv") as fh:
        line = list(csv.DictReader(fh))
    np.testing.assert_allclose([float(r["deflection_y_m"]) for r in line], res.deflection_m[:, 1])
    res.plot(tmp_path / "static.png")
    assert (tmp_path / "static.png").stat().st_size > 10_000
