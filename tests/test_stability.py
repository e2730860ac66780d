"""API 617 Level I stability (analyses/stability.py): Q_0 puts the first forward mode at zero
damping, the threshold of a Jeffcott rotor on damped supports in closed form, Q_A from the stages
by hand, the screening criteria, the rotor file's [[stages]], bad input by name."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import torchrotor as tr
from torchrotor.analyses.stability import MIN_LOG_DECREMENT, MIN_Q0_RATIO, level1_stability

STEEL = tr.Material(density=7800.0, youngs_modulus=2.0e11, poisson_ratio=0.3)


def _jeffcott(radius=0.015, length=1.0, mass=300.0, k=1e6, c=2e3, **extra) -> tr.Rotor:
    """A slender shaft with a point mass at its middle on two damped supports."""
    return tr.Rotor(
        material=STEEL,
        sections=(tr.Section(start=0.0, end=length, outer_radius=radius),),
        bearings=(tr.Bearing(position=0.0, k=k, c=c), tr.Bearing(position=length, k=k, c=c)),
        masses=(tr.PointMass(position=length / 2, mass=mass),),
        **extra,
    )


def test_q0_puts_the_first_forward_mode_at_zero_damping():
    rotor = _jeffcott()
    res = level1_stability(rotor, rpm=3000.0, qa_n_per_m=1e3)
    assert res.q0_n_per_m is not None and 0 < res.q0_n_per_m < res.q_n_per_m[-1]
    at_q0 = rotor.replace(bearings=(*rotor.bearings, tr.Bearing(position=0.5, k=0.0, k_cross=res.q0_n_per_m)))
    modes = tr.solve(at_q0, rpm=[3000.0]).lowest(12)
    hz, zeta = modes.shaft_view_hz[0, 0].numpy(), modes.damping_ratio[0, 0].numpy()
    first = np.argmin(np.where((hz > 0) & (zeta < 0.5), hz, np.inf))
    assert abs(zeta[first]) < 1e-6
    assert np.all(np.diff(res.q_n_per_m) > 0) and res.q_n_per_m[0] == 0.0
    assert res.log_decrement[0] > 0 > res.log_decrement[-1]


def test_the_threshold_of_a_jeffcott_rotor_on_damped_supports():
    """A disk m at the middle of a massless shaft k_s on supports K = 2 k, C = 2 c: with z_b =
    k_s z / (k_s + K + j w C) at the supports, -m w^2 + k_s (K + j w C) / (k_s + K + j w C) = j Q,
    whose real part fixes w and imaginary part Q_0.  The shaft's own mass enters as Rayleigh's
    17/35 of it at the disk; the model (distributed mass, Timoshenko) agrees to 2e-3 (1.0e-3
    measured; 3.4e-3 against the massless shaft)."""
    r, length, m, k, c = 0.015, 1.0, 300.0, 1e6, 2e3
    rotor = _jeffcott(r, length, m, k, c)
    ks = 48 * STEEL.youngs_modulus * math.pi * r**4 / 4 / length**3
    shaft = STEEL.density * math.pi * r**2 * length
    K, C, meq = 2 * k, 2 * c, m + 17 / 35 * shaft

    def support(w: float) -> complex:
        return ks * (K + 1j * w * C) / (ks + K + 1j * w * C)

    w = brentq(lambda w: meq * w**2 - support(w).real, 1.0, 1e4)
    q0 = support(w).imag
    res = level1_stability(rotor, rpm=3000.0, qa_n_per_m=1e3)
    assert res.q0_n_per_m == pytest.approx(q0, rel=2e-3)


def test_qa_from_the_stages_and_the_verdict():
    """q_A = B (P / Omega) / (D H) (rho_d / rho_s) per stage (B = 3 compressor, 1.5 turbine),
    summed; each stage's share of Q at its position; the two criteria as API 617 states them."""
    stages = (
        tr.Stage(position=0.4, power=2.0e5, diameter=0.3, width=0.02, density_ratio=1.4),
        tr.Stage(position=0.6, power=1.0e5, diameter=0.25, width=0.03, kind="turbine"),
    )
    rotor = _jeffcott(stages=stages)
    omega = 3000.0 * math.pi / 30
    q = [3.0 * 2.0e5 / omega / (0.3 * 0.02) * 1.4, 1.5 * 1.0e5 / omega / (0.25 * 0.03)]
    res = level1_stability(rotor, rpm=3000.0)
    assert res.qa_n_per_m == pytest.approx(sum(q), rel=1e-12)
    assert res.stations_m == (0.4, 0.6) and res.shares == pytest.approx((q[0] / sum(q), q[1] / sum(q)), rel=1e-12)
    assert res.qa_n_per_m in res.q_n_per_m
    i = int(np.nonzero(res.q_n_per_m == res.qa_n_per_m)[0][0])
    assert res.log_decrement_at_qa == res.log_decrement[i]
    dec_ok = res.log_decrement_at_qa >= MIN_LOG_DECREMENT
    ratio_ok = res.q0_n_per_m is None or res.q0_n_per_m / res.qa_n_per_m >= MIN_Q0_RATIO
    assert res.checks["log_decrement_at_qa"][2] is dec_ok and res.checks["q0_over_qa"][2] is ratio_ok
    assert res.passes is (dec_ok and ratio_ok)
    out = res.to_dict()
    assert out["qa_n_per_m"] == res.qa_n_per_m and len(out["curve"]) == len(res.q_n_per_m)


def test_stages_in_the_rotor_file_round_trip(tmp_path):
    rotor = _jeffcott(stages=(tr.Stage(position=0.5, power=1e5, diameter=0.3, width=0.02),))
    rotor.to_toml(tmp_path / "r.toml")
    assert "[[stages]]" in (tmp_path / "r.toml").read_text()
    assert tr.Rotor.from_toml(tmp_path / "r.toml") == rotor
    assert "stages" not in _jeffcott().to_toml_string()


def test_bad_stability_input_is_refused_by_name():
    with pytest.raises(ValueError, match=r"width = 0\.5: must be less than the diameter 0\.3 m"):
        tr.Stage(position=0.5, power=1e5, diameter=0.3, width=0.5)
    with pytest.raises(ValueError, match=r"kind = 'fan': must be one of compressor, turbine"):
        tr.Stage(position=0.5, power=1e5, diameter=0.3, width=0.02, kind="fan")
    with pytest.raises(ValueError, match=r"power = -1\.0: must be positive"):
        tr.Stage(position=0.5, power=-1.0, diameter=0.3, width=0.02)
    with pytest.raises(ValueError, match=r"qa_n_per_m = None: this rotor has no \[\[stages\]\]"):
        level1_stability(_jeffcott(), rpm=3000.0)
    with pytest.raises(ValueError, match=r"at = 2\.0 m: off the shaft"):
        level1_stability(_jeffcott(), rpm=3000.0, qa_n_per_m=1e3, at=[2.0])
    with pytest.raises(ValueError, match=r"rpm = 0\.0: must be finite and > 0"):
        level1_stability(_jeffcott(), rpm=0.0, qa_n_per_m=1e3)
    paper = tr.Rotor.from_toml("data/turbine_generator.toml")
    with pytest.raises(ValueError, match=r"at = None: this rotor has no \[\[stages\]\] and 4 bearings"):
        level1_stability(paper, rpm=3000.0, qa_n_per_m=1e6)


def test_the_command_prints_what_the_python_gives(tmp_path):
    """`torchrotor stability` as a console script: its --json is tr.level1_stability's, a rotor
    without stages and without --qa is refused in one line (exit 2)."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    exe = Path(sys.executable).parent / "torchrotor"
    rotor = _jeffcott(stages=(tr.Stage(position=0.5, power=1.0e3, diameter=0.3, width=0.02),))
    rotor.to_toml(tmp_path / "r.toml")
    _jeffcott().to_toml(tmp_path / "bare.toml")
    proc = subprocess.run(
        [str(exe), "stability", str(tmp_path / "r.toml"), "--rpm", "3000", "--json"],
        capture_output=True,
        text=True,
        timeout=300,
        stdin=subprocess.DEVNULL,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    want = level1_stability(rotor, rpm=3000.0)
    assert out["q0_n_per_m"] == pytest.approx(want.q0_n_per_m, rel=1e-9)
    assert out["qa_n_per_m"] == pytest.approx(want.qa_n_per_m, rel=1e-12) and out["passes"] is want.passes
    bad = subprocess.run(
        [str(exe), "stability", str(tmp_path / "bare.toml"), "--rpm", "3000"],
        capture_output=True,
        text=True,
        timeout=300,
        stdin=subprocess.DEVNULL,
        cwd=tmp_path,
    )
    assert bad.returncode == 2 and "qa_n_per_m = None" in bad.stderr and "Traceback" not in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1
