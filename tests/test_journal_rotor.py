"""Journal bearings from their geometry in a rotor (analyses/journals.py): the joint equilibrium
against the bearing formulas at a known load, against a beam's compatibility closed form solved by
scipy for a statically indeterminate rotor, the tables' modes against constant coefficients,
the oil-whip onset of the whole pipeline against Lund's threshold, and bad input by name."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq, fsolve

import torchrotor as tr
import torchrotor.substructures.finite_journal as fj
import torchrotor.substructures.journal as jb
from torchrotor.analyses.journals import resolved
from torchrotor.units import STANDARD_GRAVITY, rad_s_to_rpm, rpm_to_rad_s

ROOT = Path(__file__).resolve().parents[1]
STEEL = tr.Material(density=7800.0, youngs_modulus=2.0e11, poisson_ratio=0.3)
JOURNAL = tr.Journal(diameter=0.1, length=0.03, radial_clearance=1e-4, viscosity=0.1)
SPEEDS = (600.0, 1500.0, 3000.0)


def journal_rotor(
    journal=JOURNAL, positions=(0.0, 1.0), length=1.0, radius=0.05, mass=50.0, rpm=SPEEDS, basis=None, **bearing
):
    """A uniform shaft with a point mass at its middle on identical journal bearings (basis: the
    rotor's, None the default)."""
    return tr.Rotor(
        material=STEEL,
        sections=(tr.Section(start=0.0, end=length, outer_radius=radius),),
        bearings=tuple(tr.Bearing(position=x, journal=journal, rpm=rpm, **bearing) for x in positions),
        masses=(tr.PointMass(position=length / 2, mass=mass),) if mass else (),
        **({} if basis is None else {"basis": basis}),
    )


def _weight(rotor) -> float:
    s = rotor.sections[0]
    shaft = STEEL.density * math.pi * (s.outer_radius**2 - s.inner_radius**2) * s.length
    return STANDARD_GRAVITY * (shaft + sum(m.mass for m in rotor.masses))


def test_a_symmetric_rotor_tabulates_the_short_bearing_at_half_its_weight():
    """Each bearing carries W / 2 (statically determinate): its table at each speed is the short
    bearing's eight coefficients at that load (1e-9), and the shaft sits where the film puts it."""
    rotor = journal_rotor()
    tables = resolved(rotor)
    for b in tables.bearings:
        assert b.journal is None and b.rpm == SPEEDS
        for i, rpm in enumerate(SPEEDS):
            want = jb.short_bearing(JOURNAL, _weight(rotor) / 2, rpm_to_rad_s(rpm)).coefficients()
            got = dict(k_xx=b.k, k_xy=b.k_cross, k_yx=b.k_yx, k_yy=b.k_yy, c_xx=b.c, c_xy=b.c_cross, c_yx=b.c_yx)
            got["c_yy"] = b.c_yy
            for name, value in got.items():
                assert value[i] == pytest.approx(want[name], rel=1e-9), (name, rpm)
    st = tr.static(rotor, rpm=1500.0)
    assert set(st.journals) == {0, 1}
    for b, film in st.journals.items():
        assert film.load_n == pytest.approx(_weight(rotor) / 2, rel=1e-10)
        np.testing.assert_allclose(st.bearing_deflection_m[b], film.journal_position_m, rtol=1e-9, atol=1e-15)
        np.testing.assert_allclose(st.reactions_n[b], [0.0, _weight(rotor) / 2], rtol=1e-10, atol=1e-8)


def test_the_finite_model_in_a_rotor_is_the_finite_bearing_at_its_load():
    journal = tr.Journal(diameter=0.1, length=0.03, radial_clearance=1e-4, viscosity=0.1, model="finite", n_theta=24)
    journal = tr.Journal(**{**journal.__dict__, "n_z": 6})
    rotor = journal_rotor(journal, rpm=(1500.0, 3000.0))
    want = fj.finite_bearing(journal, _weight(rotor) / 2, rpm_to_rad_s(1500.0), n_theta=24, n_z=6).coefficients()
    b = resolved(rotor).bearings[1]
    # the rotor's load is W / 2 to 1e-8 (its static solve); the finite film is smooth to 1e-6 in it
    assert b.k[0] == pytest.approx(want["k_xx"], rel=1e-5) and b.k_yx[0] == pytest.approx(want["k_yx"], rel=1e-5)
    assert b.c_yy[0] == pytest.approx(want["c_yy"], rel=1e-5)


def test_three_journal_bearings_share_the_load_as_the_beams_compatibility_says():
    """A uniform Timoshenko shaft on three identical journal bearings at 0, a and 2a under its own
    weight w: the middle one's reaction R2 solves d(R2) - d((-W - R2)/2) = c_w w + c_P R2, the
    midspan deflection of the simply supported span 2a relative to its ends (c_w = 5 (2a)^4 /
    (384 EI) + (2a)^2 / (8 kGA), c_P = (2a)^3 / (48 EI) + 2a / (4 kGA)), d the film's journal
    position under the load it carries, solved here by scipy's fsolve, in both directions (the
    films' attitude angles push the journals sideways)."""
    span, r = 1.2, 0.04
    rotor = journal_rotor(positions=(0.0, span / 2, span), length=span, radius=r, mass=0.0)
    area, inertia = math.pi * r**2, math.pi * r**4 / 4
    kga = rotor.shear_coefficients()[0] * STEEL.shear_modulus * area
    ei = STEEL.youngs_modulus * inertia
    c_w = 5 * span**4 / (384 * ei) + span**2 / (8 * kga)
    c_p = span**3 / (48 * ei) + span / (4 * kga)
    w = np.array([0.0, -STEEL.density * area * STANDARD_GRAVITY])  # N/m
    total = w * span
    speed = rpm_to_rad_s(1500.0)

    def position(reaction):  # the journal carries the load -reaction
        size, angle = _load(-reaction)
        return jb.short_bearing(JOURNAL, size, speed, angle).journal_position_m

    def residual(r2):
        r1 = (-total - r2) / 2
        return position(r2) - position(r1) - (c_w * w + c_p * r2)

    r2 = fsolve(residual, -total / 2, xtol=1e-13)
    st = tr.static(rotor, rpm=1500.0)
    np.testing.assert_allclose(st.reactions_n[1], r2, rtol=1e-7, atol=1e-7 * np.abs(total).max())
    np.testing.assert_allclose(st.reactions_n[0], (-total - r2) / 2, rtol=1e-7, atol=1e-7 * np.abs(total).max())
    assert abs(st.reactions_n[1, 0]) > 1e-3 * abs(st.reactions_n[1, 1])  # the sideways part is there and checked
    assert st.reactions_n[1, 1] != pytest.approx(5 / 8 * -total[1] * 2, rel=1e-3)  # not the rigid supports' 5/4 wL


def _load(vector) -> tuple[float, float]:
    """(size N, angle rad) of a load vector."""
    return float(np.hypot(*vector)), math.atan2(vector[1], vector[0])


def test_the_stationary_modes_at_a_table_speed_are_those_of_its_constant_coefficients():
    rotor = journal_rotor()
    row = 1
    constants = [
        tr.Bearing(
            position=b.position,
            k=b.k[row],
            k_cross=b.k_cross[row],
            c=b.c[row],
            c_cross=b.c_cross[row],
            k_yy=b.k_yy[row],
            k_yx=b.k_yx[row],
            c_yy=b.c_yy[row],
            c_yx=b.c_yx[row],
        )
        for b in resolved(rotor).bearings
    ]
    got = tr.stationary_modes(rotor, rpm=[SPEEDS[row]], cutoff_hz=None).eigenvalues.numpy().ravel()
    want = tr.stationary_modes(rotor.replace(bearings=tuple(constants)), rpm=[SPEEDS[row]], cutoff_hz=None)
    want = want.eigenvalues.numpy().ravel()
    # the modes of the model (below 1e5 rad/s), not the two overdamped ones of ~1e6 rad/s that
    # the shaft's stiffest functions and the films' damping make, which round-off moves
    got, want = got[np.abs(got) < 1e5], want[np.abs(want) < 1e5]
    assert len(got) == len(want) > 20
    np.testing.assert_allclose(got, want, rtol=1e-9)


def test_the_whole_pipeline_whips_where_lund_says():
    """A short, stiff shaft (its bending 1e3 x the films' stiffness) on two short bearings: the
    speed where the stationary Campbell sweep first goes unstable against Lund's rigid-rotor
    threshold from the same bearing's coefficients, m = half the rotor's mass (2e-3: the shaft's
    flexibility and the table's interpolation; measured 5e-4)."""
    journal = tr.Journal(diameter=0.05, length=0.015, radial_clearance=5e-5, viscosity=0.02)
    table = tuple(np.linspace(4000.0, 16000.0, 25))
    rotor = journal_rotor(journal, positions=(0.0, 0.2), length=0.2, radius=0.03, mass=0.0, rpm=table)
    half = _weight(rotor) / STANDARD_GRAVITY / 2

    def growth(speed: float) -> float:
        r = jb.short_bearing(journal, half * STANDARD_GRAVITY, speed)
        a = np.block([[np.zeros((2, 2)), np.eye(2)], [-r.stiffness / half, -r.damping / half]])
        return float(np.linalg.eigvals(a).real.max())

    lund = brentq(growth, rpm_to_rad_s(4000.0), rpm_to_rad_s(16000.0), xtol=1e-10)
    near = rad_s_to_rpm(lund) * np.array([0.9, 0.95, 1.0, 1.05, 1.1])
    sweep = tr.campbell(rotor.with_basis(tolerance=1e-3, modes=4), rpm=near)
    onset = sweep.instability_onset_rpm()
    assert onset is not None and rpm_to_rad_s(onset) == pytest.approx(lund, rel=2e-3)


def test_bad_journal_input_is_refused_by_name():
    with pytest.raises(ValueError, match=r"k = 1000000\.0: a journal bearing's coefficients come from its geometry"):
        tr.Bearing(position=0.0, k=1e6, journal=JOURNAL, rpm=SPEEDS)
    with pytest.raises(ValueError, match=r"rpm: a journal bearing needs the speeds"):
        tr.Bearing(position=0.0, journal=JOURNAL)
    with pytest.raises(ValueError, match=r"rpm = 0\.0: a journal bearing carries its load only while it turns"):
        tr.Bearing(position=0.0, journal=JOURNAL, rpm=(0.0, 1000.0))
    with pytest.raises(ValueError, match=r"k: missing: give the bearing's stiffness k \(N/m\), or its geometry"):
        tr.Bearing(position=0.0)
    with pytest.raises(ValueError, match=r"pedestal.mass = 0\.0: a journal bearing is damped"):
        tr.Bearing(position=0.0, journal=JOURNAL, rpm=SPEEDS, pedestal=tr.Pedestal(k=1e9))
    with pytest.raises(ValueError, match=r"model = 'long': must be one of short, finite"):
        tr.Journal(0.1, 0.03, 1e-4, 0.1, model="long")
    with pytest.raises(ValueError, match=r"gravity = \[0, 'down'\]: must be \[a_x, a_y\]"):
        journal_rotor().replace(gravity=[0, "down"])
    heavy = journal_rotor(mass=1e6)  # 4.9e6 N on each bearing: it carries 2.1e6 N at 600 rpm
    with pytest.raises(ValueError, match=r"bearings\[0\] \(a journal bearing\) at 600 rpm: load_n = .* N: more than"):
        tr.campbell(heavy, rpm=[600.0, 1500.0])
    with pytest.raises(ValueError, match=r"rotors\[0\]\.bearings\[0\] = 'journal': a journal bearing's coefficients"):
        tr.RotorBatch.stack(journal_rotor())
    with pytest.raises(ValueError, match=r"rpm = 0: bearings\[0\] is a journal bearing"):
        tr.static(journal_rotor())


def test_a_journal_rotor_file_round_trips(tmp_path):
    rotor = journal_rotor().replace(gravity=(1.0, -9.0))
    rotor.to_toml(tmp_path / "r.toml")
    text = (tmp_path / "r.toml").read_text()
    assert "[bearings.journal]" in text and "gravity" in text and "k =" not in text
    assert tr.Rotor.from_toml(tmp_path / "r.toml") == rotor
    assert "gravity" not in journal_rotor().to_toml_string()  # the default is left out: old files unchanged


def test_journal_numbers_in_the_wrong_units_are_flagged_by_name(tmp_path):
    shipped = ROOT / "data" / "turbine_generator_journal.toml"
    tr.Rotor.from_toml(shipped)  # plausible
    text, path = shipped.read_text(), tmp_path / "r.toml"
    for old, new, field in (
        ("viscosity = 0.02", "viscosity = 20.0", "bearings[0].journal.viscosity = 20 Pa s: oils are"),
        ("radial_clearance = 0.0005", "radial_clearance = 5e-7", "bearings[0].journal.radial_clearance = 5e-07 m"),
        ("length = 0.4", "length = 400.0", "bearings[0].journal.length = 400 m: L / D = 800"),
    ):
        path.write_text(text.replace(old, new, 1))
        with pytest.raises(tr.RotorValidationError, match=re.escape(field)):
            tr.Rotor.from_toml(path)
