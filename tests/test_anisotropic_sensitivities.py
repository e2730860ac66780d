"""Design sensitivities through the stationary real form (issue 28, item 3): anisotropic,
cross-coupled, damped supports; a bearing table's scale and entries; journal bearings whose
coefficients follow from the static equilibrium; critical speeds and tune on such rotors.
Every derivative against Richardson-extrapolated central differences of full stationary solves
on the basis as solved (references no derivative code of ours computes), to 1e-5."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PAPER_ROTOR
from scipy.optimize import brentq
from test_journal_rotor import journal_rotor

import torchrotor as tr
from torchrotor.analyses.discretise import with_mesh_of
from torchrotor.model.design_numbers import number_at, with_numbers

RPM = [500.0, 3000.0]
#: the paper rotor on anisotropic, cross-coupled (k_xy != -k_yx), damped bearings
ANISOTROPIC = {
    "bearings[*].k_yy": 3e8,
    "bearings[*].k_cross": 1e8,
    "bearings[*].k_yx": -3e8,
    "bearings[*].c": 3e5,
    "bearings[*].c_yy": 6e5,
}

#: anisotropic in stiffness and damping, no cross terms
MILD = {"bearings[*].k_yy": 6e8, "bearings[*].c": 3e5, "bearings[*].c_yy": 6e5}


def _finite_differences(rotor, path, rel, rpm, n=10):
    """d(shaft-view Hz)/dp and d(zeta)/dp (S, n) of full stationary solves on the rotor's basis
    as solved, p set by `with_numbers` (a table's path: its scale): central differences at steps
    h and h/2, Richardson-extrapolated (error O(h^4))."""
    frozen = with_mesh_of(rotor, tr.stationary_modes(rotor, rpm=rpm).system)
    v = number_at(rotor, path)

    def central(h):
        plus = tr.stationary_modes(with_numbers(frozen, {path: v + h}), rpm=rpm, cutoff_hz=None).lowest(n)
        minus = tr.stationary_modes(with_numbers(frozen, {path: v - h}), rpm=rpm, cutoff_hz=None).lowest(n)
        return [
            ((getattr(plus, q) - getattr(minus, q)) / (2 * h))[0].numpy() for q in ("shaft_view_hz", "damping_ratio")
        ]

    h = rel * abs(v)
    (f1, z1), (f2, z2) = central(h), central(h / 2)
    return (4 * f2 - f1) / 3, (4 * z2 - z1) / 3


def _check(computed, j, reference, least=4):
    """1e-5 relative wherever the normalised sensitivity is at least 1e-3 (frequency) or 3e-2
    (damping ratio), as for the complex form (tests/test_sensitivities.py), and a 1 % change of p
    moves the damping ratio by at least 1e-5 (the reference's eig of the 4N real form gives zeta
    to ~1e-11 absolute, 1e-5 of a smaller difference), on at least `least` of them."""
    df, dz = reference
    value = computed.values[j]
    frequency, damping = np.abs(computed.shaft_view_hz), np.abs(computed.damping_ratio)
    floors = 1e-3 * frequency, np.maximum(3e-2 * damping, 1e-3)
    errors = []
    for mine, ref, floor in zip((computed.df_dp[..., j], computed.dzeta_dp[..., j]), (df, dz), floors):
        check = (np.abs(value * ref) >= floor) & (floor > 0) & ~np.isnan(mine)
        errors += list(np.abs(mine - ref)[check] / np.abs(ref)[check])
    assert len(errors) >= least
    assert max(errors) < 1e-5, max(errors)


#: path -> relative step of the reference (large enough for its round-off: 1e-2 on the cross terms)
STEPS = {"bearings[0].k_yy": 3e-3, "bearings[1].k_yx": 1e-2, "disks[0].thickness": 3e-3, "bearings[2].c_yy": 1e-2}


@pytest.fixture(scope="module")
def anisotropic():
    rotor = tr.Rotor.from_toml(PAPER_ROTOR).with_values(ANISOTROPIC)
    return rotor, tr.sensitivities(rotor, list(STEPS), rpm=RPM, n_modes=10)


@pytest.mark.parametrize("path", list(STEPS))
def test_anisotropic_derivatives_match_finite_differences_of_the_stationary_form(anisotropic, path):
    rotor, computed = anisotropic
    _check(computed, computed.paths.index(path), _finite_differences(rotor, path, STEPS[path], RPM))


def test_the_stationary_form_of_isotropic_supports_gives_the_complex_forms_derivatives():
    """Both forms of one isotropic rotor: the same derivatives (to 1e-6) wherever both have one;
    the stationary form also calls a forward and a backward mode within 1 % near-degenerate."""
    rotor = tr.Rotor.from_toml(PAPER_ROTOR)
    paths = ["bearings[0].k", "disks[0].thickness"]
    a = tr.sensitivities(rotor, paths, rpm=[1000.0, 2000.0], n_modes=6, form="complex")
    b = tr.sensitivities(rotor, paths, rpm=[1000.0, 2000.0], n_modes=6, form="stationary")
    order = np.argsort(a.shaft_view_hz, -1), np.argsort(b.shaft_view_hz, -1)
    fa, fb = (np.take_along_axis(s.df_dp, o[..., None], 1) for s, o in zip((a, b), order))
    both = ~np.isnan(fa) & ~np.isnan(fb)
    assert both.sum() >= 10
    np.testing.assert_allclose(fb[both], fa[both], rtol=1e-6, atol=1e-9 * np.abs(fa).max())


def _tabulated():
    """The paper rotor with bearing 0 anisotropic and tabulated against speed (PCHIP)."""
    rotor = tr.Rotor.from_toml(PAPER_ROTOR)
    return rotor.with_values(
        {
            "bearings[0].rpm": [0.0, 1500.0, 3000.0, 4500.0],
            "bearings[0].k": [1.0e9, 1.3e9, 1.8e9, 2.0e9],
            "bearings[0].k_yy": [6.0e8, 7.0e8, 1.1e9, 1.2e9],
            "bearings[0].c": [1e4, 1.2e4, 1.5e4, 1.6e4],
        }
    )


def test_a_tables_scale_and_entries_match_finite_differences_and_eulers_identity():
    """d f / d scale of a table (every entry times p, p = 1) and d f / d entry against finite
    differences, at speeds between the table's; and, PCHIP being homogeneous of degree one in
    its entries, Euler's identity d f / d scale = sum_i y_i d f / d y_i (to 1e-6)."""
    rotor = _tabulated()
    rpm = [1000.0, 2500.0]
    entries = [f"bearings[0].k[{i}]" for i in range(4)]
    computed = tr.sensitivities(rotor, ["bearings[0].k", "bearings[0].k[each]"], rpm=rpm, n_modes=8)
    assert computed.paths == ["bearings[0].k", *entries] and computed.values[0] == 1.0
    _check(computed, 0, _finite_differences(rotor, "bearings[0].k", 3e-3, rpm, 8))
    _check(computed, 2, _finite_differences(rotor, entries[1], 3e-3, rpm, 8), least=1)
    euler = (computed.df_dp[..., 1:] * computed.values[1:]).sum(-1)
    ok = ~np.isnan(euler)
    np.testing.assert_allclose(computed.df_dp[..., 0][ok], euler[ok], rtol=1e-6)


def test_journal_coefficients_follow_the_load_in_the_derivative():
    """A rotor on two short journal bearings: d f / d viscosity and d f / d (the mass it carries)
    include the coefficients' change through the static equilibrium, against differences of
    rotors whose equilibrium is solved again."""
    rotor = journal_rotor(basis=tr.Basis(elements_per_span=4))  # named: full solves, quick, on both sides
    paths = ["bearings[0].journal.viscosity", "masses[0].mass"]
    rpm = [1000.0, 2000.0]
    computed = tr.sensitivities(rotor, paths, rpm=rpm, n_modes=4)
    for j, path in enumerate(paths):
        _check(computed, j, _finite_differences(rotor, path, 3e-3, rpm, 4), least=1)


def _critical_rpm(rotor, frequency_hz, rpm):
    """The 1X critical speed near `rpm` of the branch at `frequency_hz` there, by brentq on
    f(N) - N / 60 of full stationary solves (eigenvalues alone; the branch: the frequency nearest
    the last one found), independent of the sweep's tracking and refinement."""
    last = [frequency_hz]

    def g(n):
        f = tr.stationary_modes(rotor, rpm=[n], cutoff_hz=None, vectors=False).frequency_hz[0, 0].numpy()
        last[0] = f[np.abs(f - last[0]).argmin()]
        return last[0] - n / 60

    return brentq(g, 0.98 * rpm, 1.02 * rpm, xtol=1e-12, rtol=1e-15)


def test_critical_speed_sensitivities_of_an_anisotropic_rotor_match_re_solved_criticals():
    """d rpm* / d p of an anisotropic rotor's 1X critical speeds in 1000-1700 rpm (the stationary
    sweep's, mixed whirl; the most sensitive of those at least 1e-3 in normalised terms) against
    Richardson-extrapolated central differences (steps 3e-3 and 1.5e-3 of p) of the critical
    speeds of the perturbed rotors, 1e-5.  On a named coarse basis
    (one element per span, four plate functions), so that both sides solve the full problem."""
    rotor = tr.Rotor.from_toml(PAPER_ROTOR).with_values({**ANISOTROPIC, "basis": {"elements_per_span": 1, "disk": 4}})
    path = "bearings[0].k_yy"
    found = tr.critical_speed_sensitivities(rotor, [path], np.linspace(1000, 1700, 4))
    assert len(found) >= 2 and all(c.reason is None for c in found)
    v = number_at(rotor, path)
    sensitive = [c for c in found if abs(c.normalized[0]) >= 1e-3]
    assert len(sensitive) >= 2
    for c in sorted(sensitive, key=lambda c: -abs(c.normalized[0]))[:1]:  # the most sensitive (each costs 40 solves)
        critical = c.critical

        def central(h):
            up, down = (
                _critical_rpm(rotor.with_value(path, v + sign * h), critical.frequency_hz, critical.rpm)
                for sign in (1, -1)
            )
            return (up - down) / (2 * h)

        reference = (4 * central(1.5e-3 * v) - central(3e-3 * v)) / 3
        assert abs(c.drpm_dp[0] / reference - 1) < 1e-5, critical.branch


def test_bad_table_paths_are_refused_by_name():
    rotor = _tabulated()
    with pytest.raises(tr.RotorValidationError, match=r"bearings\[0\]\.k\[7\].*no such entry"):
        tr.sensitivities(rotor, ["bearings[0].k[7]"], rpm=[1000.0])
    with pytest.raises(tr.RotorValidationError, match=r"bearings\[\*\]\.k.*tables and numbers"):
        tr.sensitivities(rotor, ["bearings[*].k"], rpm=[1000.0])
    with pytest.raises(tr.RotorValidationError, match=r"bearings\[1\]\.k\[0\].*not an array"):
        tr.sensitivities(rotor, ["bearings[1].k[0]"], rpm=[1000.0])


def test_tune_scales_an_anisotropic_table_until_the_mixed_critical_clears_the_band_by_the_margin():
    """Bearing 2 anisotropic and tabulated: M1 (1X, mixed whirl, 1099 rpm) sits 0.8 % above a
    1000-1090 rpm band; the scale of its k_yy table (the number that moves M1 most) is raised
    until M1 is exactly 2 % above (1e-4, verified by a fresh stationary sweep), the table every
    entry times that scale, the other criticals clear."""
    k_yy = [2e9, 2.4e9, 2.8e9]
    rotor = tr.Rotor.from_toml(PAPER_ROTOR).with_values(
        {"bearings[2].rpm": [0.0, 1500.0, 3000.0], "bearings[2].k": [2.5e9, 3e9, 3.5e9], "bearings[2].k_yy": k_yy}
    )
    result = tr.tune(rotor, {"bearings[2].k_yy": (0.5, 2.0)}, (1000.0, 1090.0), margin=0.02)
    assert result.success, result.message
    (change,) = result.changes()
    assert change["before"] == 1.0 and 1.0 < change["after"] < 2.0
    np.testing.assert_allclose(result.rotor.get("bearings[2].k_yy"), np.array(k_yy) * change["after"], rtol=1e-12)
    margins = [m.margin_percent for m in result.margins_after]
    assert min(margins) == pytest.approx(2.0, abs=1e-4) and all(m >= 2.0 - 1e-6 for m in margins)
    assert result.sweeps[1].form == "stationary"
