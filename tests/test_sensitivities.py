"""Design sensitivities (issue 14, item 1) against central finite differences of the solver."""

import numpy as np
import pytest
from conftest import PAPER_ROTOR

import torchrotor as tr
from torchrotor.analyses.discretise import with_mesh_of

RPM = [0.0, 3000.0]
#: path -> relative step of the reference's differences (Richardson-extrapolated central
#: differences of full solves): large enough that the eigenvalues' round-off (~1e-9 of |lambda|
#: on this 284-state problem) stays below 1e-6 of the difference, small enough that no mode
#: changes place (a step of 1e-2 on a bearing position reorders modes)
STEPS = {
    "disks[0].thickness": 3e-3,
    "bearings[1].k": 1e-2,
    "sections[3].outer_radius": 3e-3,
    "bearings[0].position": 3e-3,
    "material.youngs_modulus": 3e-3,
    "bearings[3].k_cross": 3e-2,
    "bearings[2].c": 3e-2,
}


@pytest.fixture(scope="module")
def rotor():
    """The paper's rotor with cross-coupled bearings: damping, gyroscopics and cross terms."""
    return tr.Rotor.from_toml(PAPER_ROTOR).with_values({"bearings[*].k_cross": 3e8, "bearings[*].c_cross": 1e4})


@pytest.fixture(scope="module")
def computed(rotor):
    return tr.sensitivities(rotor, list(STEPS), rpm=RPM, n_modes=10)


def _finite_differences(rotor, path, rel):
    """d(shaft-view Hz)/dp and d(zeta)/dp (S, n) of full solves on the rotor's basis as solved:
    central differences at steps h and h/2, Richardson-extrapolated (error O(h^4))."""
    frozen = with_mesh_of(rotor, tr.solve(rotor, rpm=RPM).system)
    v = float(rotor.get(path))

    def central(h):
        plus = tr.solve(frozen.with_value(path, v + h), rpm=RPM, cutoff_hz=None).lowest(10)
        minus = tr.solve(frozen.with_value(path, v - h), rpm=RPM, cutoff_hz=None).lowest(10)
        return [
            ((getattr(plus, q) - getattr(minus, q)) / (2 * h))[0].numpy() for q in ("shaft_view_hz", "damping_ratio")
        ]

    h = rel * abs(v)
    (f1, z1), (f2, z2) = central(h), central(h / 2)
    return (4 * f2 - f1) / 3, (4 * z2 - z1) / 3


@pytest.mark.parametrize("path", list(STEPS))
def test_frequency_and_damping_derivatives_match_finite_differences(rotor, computed, path):
    """1e-5 relative on every mode and speed whose normalised sensitivity is at least 1e-3 for
    the frequency, 3e-2 for the damping ratio (below that a derivative is of no engineering use
    and the reference's differences carry 1e-5 of round-off or more: a damping ratio of 1e-3
    is the small real part of an eigenvalue; at 1.1e-2 a damping derivative of the bearing's
    position came out 5.7e-6 from the reference alone and 1.3e-5 late in the full suite, whose
    earlier tests change the round-off); NaN only where a reason says why."""
    j = computed.paths.index(path)
    df, dz = _finite_differences(rotor, path, STEPS[path])
    mine_f, mine_z = computed.df_dp[..., j], computed.dzeta_dp[..., j]
    value = computed.values[j]
    frequency, damping = np.abs(computed.shaft_view_hz), np.abs(computed.damping_ratio)
    for mine, ref, size, floor in ((mine_f, df, frequency, 1e-3), (mine_z, dz, damping, 3e-2)):
        check = (np.abs(value * ref) >= floor * size) & ~np.isnan(mine)
        assert check.sum() >= 2
        rel = np.abs(mine - ref)[check] / np.abs(ref)[check]
        assert rel.max() < 1e-5, (path, rel.max())
    nan = np.isnan(mine_f)
    assert all(
        (computed.reasons[s][k] is not None) == nan[s, k] for s in range(nan.shape[0]) for k in range(nan.shape[1])
    )


def test_near_degenerate_modes_are_nan_with_a_reason(computed):
    """The paper rotor's two pairs of equal disks give disk modes within 1 % of each other at
    speed: their derivatives are NaN and say why, never a number."""
    reasons = [r for row in computed.reasons for r in row if r is not None]
    assert reasons and all("near-degenerate" in r for r in reasons)
    assert np.isnan(computed.df_dp).any()


def test_each_expands_star_ties_and_bad_paths_are_refused_by_name(rotor):
    """'[each]' is one number per entry; '[*]' one number on every entry, whose derivative is the
    sum of the entries' (to 1e-6: both are central differences of the same assembly); a tied path
    whose entries differ is refused, naming the [each] form."""
    s = tr.sensitivities(rotor, ["bearings[each].k"], rpm=[1000.0], n_modes=4)
    assert s.paths == [f"bearings[{i}].k" for i in range(4)]
    assert s.df_dp.shape == (1, 4, 4) and s.normalized.shape == (1, 4, 4)
    tied = tr.sensitivities(rotor, ["disks[*].thickness", "disks[each].thickness"], rpm=[1000.0], n_modes=4)
    assert tied.paths == ["disks[*].thickness"] + [f"disks[{i}].thickness" for i in range(4)]
    ok = ~np.isnan(tied.df_dp[..., 0])
    assert ok.any()
    np.testing.assert_allclose(tied.df_dp[..., 0][ok], tied.df_dp[..., 1:].sum(-1)[ok], rtol=1e-6)
    with pytest.raises(tr.RotorValidationError, match=r"bearings\[\*\]\.k = .*these differ.*bearings\[each\]\.k"):
        tr.sensitivities(rotor, ["bearings[*].k"], rpm=[0.0])
    with pytest.raises(tr.RotorValidationError, match="bearings"):
        tr.sensitivities(rotor, ["bearings[9].k"], rpm=[0.0])
    with pytest.raises(tr.RotorValidationError, match=r"sections\[0\].shear_coefficient"):
        tr.sensitivities(rotor, ["sections[0].shear_coefficient"], rpm=[0.0])
    with pytest.raises(ValueError, match="must be a list of paths"):
        tr.sensitivities(rotor, "bearings[0].k", rpm=[0.0])


def test_cli_runs_as_a_console_script_and_refuses_a_bad_path():
    """`torchrotor sensitivities` in a subprocess: strict JSON with a row per (speed, mode, path);
    an unknown path exits 2 with one line naming it."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    exe = Path(sys.executable).parent / "torchrotor"
    ok = subprocess.run(
        [exe, "sensitivities", PAPER_ROTOR, "--paths", "disks[each].thickness", "--rpm", "0,3000", "-n", "3", "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert ok.returncode == 0, ok.stderr
    out = json.loads(ok.stdout, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    assert out["paths"] == [f"disks[{i}].thickness" for i in range(4)]
    assert len(out["rows"]) == 2 * 3 * 4
    bad = subprocess.run(
        [exe, "sensitivities", PAPER_ROTOR, "--paths", "disks[7].thickness"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert bad.returncode == 2 and "disks[7]" in bad.stderr and "Traceback" not in bad.stderr


def test_critical_speed_sensitivities_match_finite_differences_of_the_refined_critical_speeds():
    """d rpm*/dp from the implicit function f_branch(rpm*) = rpm* / 60 (1X) against central
    differences (step 3e-4 of p: truncation below 1e-5) of the refined critical speeds of re-swept
    rotors (full solves, 0-3000 rpm), to 1e-5 relative wherever the normalised sensitivity is
    at least 1e-3, for a disk's and a section's number (one sweep gives both)."""
    rotor = tr.Rotor.from_toml(PAPER_ROTOR)
    rpm = np.linspace(0, 3000, 16)
    paths = ["disks[0].thickness", "sections[3].outer_radius"]
    found = tr.critical_speed_sensitivities(rotor, paths, rpm)
    frozen = with_mesh_of(rotor, tr.solve(rotor, rpm=[0.0]).system)
    for j, path in enumerate(paths):
        v = float(rotor.get(path))

        def central(h):
            plus = tr.campbell(frozen.with_value(path, v + h), rpm).critical_speeds()
            minus = tr.campbell(frozen.with_value(path, v - h), rpm).critical_speeds()
            assert [c.branch for c in plus] == [c.branch for c in minus] == [c.critical.branch for c in found]
            return np.array([(a.rpm - b.rpm) / (2 * h) for a, b in zip(plus, minus)])

        reference = central(3e-4 * abs(v))
        mine = np.array([c.drpm_dp[j] for c in found])
        check = np.abs(v * reference / np.array([c.critical.rpm for c in found])) >= 1e-3
        assert check.sum() >= 5 and all(c.reason is None for c in found)
        assert np.abs(mine / reference - 1)[check].max() < 1e-5, path
