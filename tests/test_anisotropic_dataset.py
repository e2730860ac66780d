"""Datasets over anisotropic and tabulated bearings (issue 28, item 2): a space whose parameters
set k_yy, k_yx and a table's scale is solved in the stationary real form; its rows equal direct
stationary solves of the same rotors, carry the forward fraction, and say a design is unstable
(negative damping ratio) rather than fail."""

import numpy as np
import pandas as pd
import pytest
from conftest import PAPER_ROTOR, ROOT
from test_journal_rotor import journal_rotor

import torchrotor as tr
from torchrotor import dataset as ds

SPACE = f"""
name = "small_anisotropic"
base = "{PAPER_ROTOR.as_posix()}"

[basis]
bending = 8
shear = 3
disk = 1

[[parameters]]
name = "k_yy"
paths = ["bearings[*].k_yy"]
low = 6.0e8
high = 2.0e9

[[parameters]]
name = "k_yx"
paths = ["bearings[*].k_yx"]
low = -4.0e8
high = 0.0

[[parameters]]
name = "k_scale"
paths = ["bearings[*].k"]
low = 0.8
high = 1.2
scale = true

[speed]
rpm_low = 0.0
rpm_high = 3600.0
count = 3

[outputs]
modes = 6
views = ["shaft", "rotating"]

[sampling]
seed = 1
"""


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    folder = tmp_path_factory.mktemp("anisotropic")
    (folder / "space.toml").write_text(SPACE)
    ds.generate(folder / "space.toml", 6, folder / "out", shard_size=4, progress=False)
    return ds.DesignSpace.from_toml(folder / "space.toml"), pd.read_parquet(folder / "out")


def test_an_anisotropic_space_is_solved_in_the_stationary_form_with_forward_fractions(generated):
    space, df = generated
    assert space.outputs.form == "stationary"
    assert [f"forward{k}" for k in range(1, 7)] == [c for c in df.columns if c.startswith("forward")]
    assert (df.status == "ok").all() and len(df) == 18
    forward = df[[f"forward{k}" for k in range(1, 7)]].to_numpy()
    assert ((forward >= 0) & (forward <= 1)).all()


def test_rows_equal_a_direct_stationary_solve_of_the_same_rotor(generated):
    """Every quantity of 4 rows against tr.stationary_modes of the row's rotor (the table scaled
    as the parameter says), 1e-12 (damping 1e-12 absolute: its round-off is |lambda|'s)."""
    space, df = generated
    for i in np.random.default_rng(0).choice(len(df), 4, replace=False):
        row = df.iloc[i]
        rotor = space.rotor_at([row[name] for name in space.parameter_names])
        base = np.array(tr.Rotor.from_toml(PAPER_ROTOR).get("bearings[each].k"))
        np.testing.assert_allclose(rotor.get("bearings[each].k"), base * row["k_scale"])
        modes = tr.stationary_modes(rotor, rpm=[row["rpm"]], cutoff_hz=space.cutoff_hz).lowest(6)
        expected = {
            "f{}_hz": modes.shaft_view_hz,
            "f{}_rot_hz": modes.rotating_hz,
            "zeta{}": modes.damping_ratio,
            "forward{}": modes.forward_fraction,
        }
        for pattern, value in expected.items():
            got = row[[pattern.format(j) for j in range(1, 7)]].to_numpy(float)
            rtol, atol = (0, 1e-12) if pattern in ("zeta{}", "forward{}") else (1e-12, 0)
            np.testing.assert_allclose(got, value[0, 0].numpy(), rtol=rtol, atol=atol, err_msg=pattern)
        assert list(row[[f"whirl{j}" for j in range(1, 7)]]) == modes.whirl[0, 0].tolist()
        np.testing.assert_allclose(row["error_estimate"], modes.error_estimate()[0, 0].max().item(), rtol=1e-9)


def test_a_design_that_is_unstable_gives_rows_that_say_so(tmp_path):
    """Cross-coupling beyond the damping's reach: the rows solve (status ok) and carry the
    growing mode's negative damping ratio."""
    text = SPACE.replace("low = -4.0e8\nhigh = 0.0", "low = -3.0e9\nhigh = -2.0e9")
    (tmp_path / "space.toml").write_text(text)
    ds.generate(tmp_path / "space.toml", 2, tmp_path / "out", progress=False)
    df = pd.read_parquet(tmp_path / "out")
    assert (df.status == "ok").all()
    unstable = df[[f"zeta{k}" for k in range(1, 7)]].to_numpy().min(-1) < 0
    assert unstable.sum() >= 4 and df["sample"][unstable].nunique() == 2  # both geometries, at speed


def test_the_complex_form_on_anisotropic_parameters_is_refused_by_name(tmp_path):
    (tmp_path / "space.toml").write_text(SPACE.replace("modes = 6", 'modes = 6\nform = "complex"'))
    with pytest.raises(tr.RotorValidationError, match=r"outputs.form.*anisotropic"):
        ds.DesignSpace.from_toml(tmp_path / "space.toml")


def test_the_shipped_anisotropic_space_is_valid_and_stationary():
    space = ds.DesignSpace.from_toml(ROOT / "data" / "design_spaces" / "turbine_generator_anisotropic.toml")
    space.check()
    assert space.outputs.form == "stationary" and space.rotor.bearings[0].tabulated
    names = space.parameter_names
    assert {"bearing_k_yy", "bearing_k_xy", "bearing_k_yx", "bearing0_k_scale"} <= set(names)


def test_a_space_on_journal_bearings_finds_each_geometrys_coefficients_from_its_load(tmp_path):
    """A shaft with a mass on two short journal bearings, the mass varied: each row is the
    stationary solve of its own rotor, whose bearings' coefficients follow from that rotor's
    static equilibrium (the rows differ as the load does), 1e-12."""
    rotor = journal_rotor(basis=tr.Basis(elements_per_span=4))
    rotor.to_toml(tmp_path / "journal_rotor.toml")
    (tmp_path / "space.toml").write_text(
        '\nbase = "journal_rotor.toml"\n[[parameters]]\nname = "mass"\npaths = ["masses[0].mass"]\nlow = 30.0\n'
        "high = 80.0\n[speed]\nrpm_low = 1000.0\nrpm_high = 2500.0\ncount = 2\n[outputs]\nmodes = 4\n"
    )
    space = ds.DesignSpace.from_toml(tmp_path / "space.toml")
    assert space.outputs.form == "stationary"
    ds.generate(tmp_path / "space.toml", 3, tmp_path / "out", progress=False)
    df = pd.read_parquet(tmp_path / "out")
    assert (df.status == "ok").all() and df.f3_hz.nunique() == len(df)  # f1, f2: overdamped (0 Hz)
    for _, row in df.iloc[[0, 3]].iterrows():
        modes = tr.stationary_modes(space.rotor_at([row["mass"]]), rpm=[row["rpm"]], cutoff_hz=space.cutoff_hz)
        got = row[[f"f{k}_hz" for k in range(1, 5)]].to_numpy(float)
        np.testing.assert_allclose(got, modes.lowest(4).shaft_view_hz[0, 0].numpy(), rtol=1e-12)
