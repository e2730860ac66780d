"""Bearing coefficients tabulated against speed (issue 16, item 1): the table's checks, its
interpolation, and eq. (17) at every speed in the solve (full and reduced), the real 2N form,
Campbell critical speeds, the unbalance response and the critical speed map, each against the
rotor FROZEN at that speed (constant coefficients equal to the table's values there: an
independent route through the constant-coefficient code)."""

import numpy as np
import pytest
import torch
from real_form import real_form

import torchrotor as tr
from torchrotor import Bearing
from torchrotor.units import RAD_S_PER_RPM

RPM_TABLE = [0.0, 1000.0, 2000.0, 3600.0]


@pytest.fixture(scope="module")
def tabulated(paper_rotor):
    """The paper's rotor with two bearings from a bearing code's table: k and c rising and
    falling with speed on bearing 0, cross-coupling growing with speed on bearing 2."""
    return paper_rotor.with_values(
        {
            "bearings[0].rpm": RPM_TABLE,
            "bearings[0].k": [1.0e9, 1.6e9, 2.4e9, 3.0e9],
            "bearings[0].c": [4e5, 5e5, 7e5, 6e5],
            "bearings[2].rpm": RPM_TABLE,
            "bearings[2].k_cross": [0.0, 1e7, 3e7, 5e7],
            "bearings[2].c_cross": [0.0, 1e3, 2e3, 1e3],
        }
    )


def frozen(rotor, rpm: float):
    """The rotor with each tabulated bearing's coefficients at `rpm` as constants."""
    changes = {}
    for i, b in enumerate(rotor.bearings):
        if b.tabulated:
            k, kx, c, cx = b.table()(np.array([rpm]))[:, 0]
            changes |= {f"bearings[{i}].rpm": None, f"bearings[{i}].outside": None}
            changes |= {f"bearings[{i}].k": k, f"bearings[{i}].k_cross": kx, f"bearings[{i}].c": c}
            changes |= {f"bearings[{i}].c_cross": cx}
    return rotor.with_values(changes)


# --- the table -------------------------------------------------------------------------------


def test_the_interpolant_passes_through_the_table_and_never_overshoots():
    b = Bearing(1.0, k=[1e9, 1.1e9, 3e9, 3.05e9], c=[1e5, 4e5, 4e5, 2e5], rpm=RPM_TABLE)
    k, _, c, _ = b.table()(np.asarray(RPM_TABLE))
    np.testing.assert_allclose(k, b.k, rtol=1e-14)
    np.testing.assert_allclose(c, b.c, rtol=1e-14)
    fine = np.linspace(0, 3600, 3601)
    k, kx, c, cx = b.table()(fine)
    assert (np.diff(k) >= 0).all()  # a rising table stays rising (a cubic spline would not)
    assert c.max() <= 4e5 * (1 + 1e-12) and c.min() >= 1e5 * (1 - 1e-12)  # flat stays flat, no overshoot
    assert (kx == 0).all() and (cx == 0).all()  # the constants
    assert b.reference == pytest.approx((np.mean(b.k), 0.0, np.mean(b.c), 0.0))


def test_the_batch_evaluates_each_table_in_torch_as_scipys_pchip(tabulated):
    """RotorBatch.bearing_coefficient_changes (torch, every bearing of every member at once) equals
    scipy's PchipInterpolator of each table less its mean, to 1e-12 of the coefficient: a batch of
    two members with tables of different lengths, the constant bearings (change 0) and speeds held
    at the ends (outside = 'hold')."""
    from scipy.interpolate import PchipInterpolator

    other = tabulated.with_values(
        {
            "bearings[0].rpm": [0.0, 1200.0, 4000.0],
            "bearings[0].k": [2.0e9, 1.0e9, 2.5e9],
            "bearings[0].c": [3e5, 3e5, 8e5],
            "bearings[0].outside": "hold",
            "bearings[2].outside": "hold",
        }
    )
    batch = tr.RotorBatch.stack([tabulated, other])
    rpm = np.array([[0.0, 1.0, 1000.0, 1777.7, 3000.0], [0.0, 1200.0, 2999.0, 3500.0, 4000.0]])
    got = batch.bearing_coefficient_changes(torch.as_tensor(rpm * RAD_S_PER_RPM)).numpy()  # (2, 5, 4, 4)
    for m, rotor in enumerate((tabulated, other)):
        for i, b in enumerate(rotor.bearings):
            for j, name in enumerate(("k", "k_cross", "c", "c_cross")):
                v = getattr(b, name)
                if isinstance(v, tuple):
                    r = np.clip(rpm[m], b.rpm[0], b.rpm[-1])
                    want = PchipInterpolator(np.array(b.rpm), np.array(v))(r) - np.mean(v)
                else:
                    want = np.zeros(rpm.shape[1])
                scale = max(np.abs(v).max() if isinstance(v, tuple) else abs(v), 1.0)
                assert np.abs(got[m, :, i, j] - want).max() <= 1e-12 * scale, (m, i, name)


@pytest.mark.parametrize(
    "kwargs, field, rule",
    [
        (dict(k=[1e9, 2e9]), "k", "needs its speeds"),
        (dict(k=1e9, rpm=[0.0, 0.0]), "rpm", "repeats a speed"),
        (dict(k=1e9, rpm=[100.0, 0.0]), "rpm", "is not sorted"),
        (dict(k=1e9, rpm=[100.0]), "rpm", "at least two"),
        (dict(k=1e9, rpm=[-1.0, 100.0]), "rpm", "not be negative"),
        (dict(k=[1e9, 2e9, 3e9], rpm=[0.0, 100.0]), "k", "3 values for the 2 speeds"),
        (dict(k=1e9, c=[1e5, -1.0], rpm=[0.0, 100.0]), "c[1]", "not be negative"),
        (dict(k=[1e9, float("nan")], rpm=[0.0, 100.0]), "k[1]", "finite"),
        (dict(k=[1e9, 1e20], rpm=[0.0, 100.0]), "k[1]", "at most"),
        (dict(k=1e9, rpm=[0.0, 100.0], outside="clamp"), "outside", "one of"),
    ],
)
def test_bad_tables_are_refused_by_name(kwargs, field, rule):
    with pytest.raises(tr.RotorValidationError) as err:
        Bearing(1.0, **kwargs)
    assert err.value.field == field and rule in str(err.value)


def test_a_table_in_the_rotor_file_reads_back_and_is_named_on_error(paper_rotor, tabulated):
    assert tr.Rotor.from_toml_string(tabulated.to_toml_string()) == tabulated
    text = paper_rotor.to_toml_string().replace("k = 2000000000.0", "rpm = [0, 10, 10]\nk = [1e9, 2e9, 3e9]", 1)
    with pytest.raises(tr.RotorValidationError, match=r"bearings\[0\]\.rpm.*repeats a speed"):
        tr.Rotor.from_toml_string(text)
    assert "outside" not in paper_rotor.to_toml_string()  # constant bearings' files are unchanged


def test_speeds_outside_the_table_are_refused_before_any_work_or_held(tabulated):
    with pytest.raises(ValueError, match=r"bearings\[0\] at x = 1.203 m: speed 4000 rpm is outside its table"):
        tr.solve(tabulated, rpm=[1000.0, 4000.0])
    with pytest.raises(ValueError, match="outside its table"):
        tr.unbalance_response(tabulated, tr.Unbalance(0.01, disk=1), [1000.0, 4000.0])
    held = tabulated.with_values({"bearings[0].outside": "hold", "bearings[2].outside": "hold"})
    top = tr.solve(held, rpm=[4000.0], cutoff_hz=None).eigenvalues
    end = tr.solve(frozen(held, 3600.0), rpm=[4000.0], cutoff_hz=None).eigenvalues
    torch.testing.assert_close(top, end, rtol=1e-10, atol=0.0)


# --- eq. (17) at every speed -------------------------------------------------------------------


def test_a_constant_table_is_the_constant_bearing(paper_rotor):
    flat = paper_rotor.with_values({"bearings[1].rpm": [0.0, 3600.0], "bearings[1].k": [2e9, 2e9]})
    a = tr.solve(flat, rpm=[0.0, 1500.0, 3000.0]).eigenvalues
    b = tr.solve(paper_rotor, rpm=[0.0, 1500.0, 3000.0]).eigenvalues
    torch.testing.assert_close(a, b, rtol=1e-12, atol=0.0)


@pytest.mark.parametrize("cutoff", [None, "auto"])
def test_the_solve_uses_the_table_at_every_speed(tabulated, cutoff):
    speeds = [300.0, 1500.0, 3100.0]
    modes = tr.solve(tabulated, rpm=speeds, cutoff_hz=cutoff).lowest(12)
    for s, r in enumerate(speeds):
        ref = tr.solve(frozen(tabulated, r), rpm=[r], cutoff_hz=None).lowest(12).eigenvalues[0, 0]
        err = float((modes.eigenvalues[0, s] - ref).abs().max() / ref.abs().max())
        if cutoff is None:
            assert err < 1e-10
        else:  # the reduction's basis is made at the tables' means: within its own error estimate
            assert err < float(modes.error_estimate()[0, s].max())


def test_real_and_complex_forms_agree_with_tables(tabulated):
    rotor = tabulated.with_basis(family="paper", bending=12, shear=4, disk=2)
    system = tr.discretise(rotor)
    rpm = torch.tensor([300.0, 2500.0])
    lam = tr.solve(system, rpm=rpm).eigenvalues[0].numpy()
    M, C, K = (t.numpy() for t in real_form(system, rpm * RAD_S_PER_RPM))
    key = lambda z: z[np.lexsort((z.real.round(6), z.imag.round(6)))]  # noqa: E731
    for s in range(len(rpm)):
        n = M.shape[-1]
        A = np.block(
            [[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M[0, s], K[0, s]), -np.linalg.solve(M[0, s], C[0, s])]]
        )
        both = key(np.concatenate([lam[s], lam[s].conj()]))
        # 3e-9: the two forms' round-off at this basis (the constant paper rotor gives 1.6e-9 at 2500 rpm)
        assert np.abs(key(np.linalg.eigvals(A)) - both).max() < 3e-9 * np.abs(both).max()


def test_critical_speeds_of_a_tabulated_rotor_are_crossings_at_their_own_stiffness(tabulated):
    c = tr.campbell(tabulated, np.linspace(0, 3600, 25))
    crit = [cs for cs in c.critical_speeds() if cs.whirl == "forward"][:3]
    assert len(crit) == 3
    for cs in crit:  # the frozen rotor at the critical speed has a mode whirling at exactly that speed
        f = tr.solve(frozen(tabulated, cs.rpm), rpm=[cs.rpm]).shaft_view_hz[0, 0].numpy()
        assert np.abs(np.abs(f) - cs.rpm / 60).min() < 1e-6 * cs.rpm / 60


def test_the_response_uses_the_table_at_every_speed(tabulated):
    speeds = [500.0, 1200.0, 2500.0]
    u = tr.Unbalance(0.01, disk=1)
    resp = tr.unbalance_response(tabulated, u, speeds)
    for s, r in enumerate(speeds):
        ref = tr.unbalance_response(frozen(tabulated, r), u, [r]).response[0, 0]
        np.testing.assert_allclose(resp.response[0, s], ref, rtol=1e-9)


def test_the_critical_speed_map_draws_a_tabulated_bearing_and_reads_it(tabulated):
    ucs = tr.critical_speed_map(tabulated, np.logspace(8.5, 10, 31), n_modes=3, bearings=[0, 1, 2, 3])
    assert list(ucs.bearing_curves) == [0, 2]  # bearing 2's table is its cross-coupling: its k is flat
    rpm, k = ucs.bearing_curves[0]
    assert rpm[0] == 0 and rpm[-1] == 3600 and k[0] == pytest.approx(1e9) and k[-1] == pytest.approx(3e9)
    for k_at, r in ucs.actual():
        if k_at not in ucs.bearing_stiffness.values():  # a point on bearing 0's curve: k(r) there
            assert k_at == pytest.approx(float(tabulated.bearings[0].table()(np.array([r]))[0, 0]), rel=1e-3)
            assert np.abs(ucs.at_stiffness(k_at) - r).min() < 1e-3 * r
    with pytest.raises(ValueError, match=r"bearings\[0\] is tabulated against speed or anisotropic but not swept"):
        tr.critical_speed_map(tabulated, bearings=[1])


def test_sensitivities_of_a_tabulated_rotor_match_finite_differences_of_full_solves(tabulated):
    """The complex form with tables (isotropic: the matrices at each speed, tables included): a
    disk's thickness, a table's entry (bearings[0].c[2]) and a table's scale (bearings[2].k_cross)
    against Richardson-extrapolated central differences of full solves, 1e-5 where the
    normalised frequency sensitivity is at least 1e-3."""
    from torchrotor.analyses.discretise import with_mesh_of
    from torchrotor.model.design_numbers import number_at, with_numbers

    rpm = [1000.0, 2500.0]
    paths = ["disks[0].thickness", "bearings[0].c[2]", "bearings[0].k"]
    computed = tr.sensitivities(tabulated, paths, rpm=rpm, n_modes=8)
    frozen = with_mesh_of(tabulated, tr.solve(tabulated, rpm=rpm).system)
    checked = 0
    for j, path in enumerate(paths):
        v = number_at(tabulated, path)

        def central(h):
            plus, minus = (
                tr.solve(with_numbers(frozen, {path: v + sign * h}), rpm=rpm, cutoff_hz=None).lowest(8).shaft_view_hz
                for sign in (1, -1)
            )
            return ((plus - minus) / (2 * h))[0].numpy()

        reference = (4 * central(1.5e-3 * abs(v)) - central(3e-3 * abs(v))) / 3
        mine = computed.df_dp[..., j]
        check = (np.abs(v * reference) >= 1e-3 * np.abs(computed.shaft_view_hz)) & ~np.isnan(mine)
        checked += int(check.sum())
        assert np.abs(mine / reference - 1)[check].max(initial=0) < 1e-5, path
    assert checked >= 8


def test_a_design_space_scales_a_table_and_its_rows_solve_it(tabulated, tmp_path):
    space = tr.DesignSpace.from_dict(
        {
            "base": "tabulated.toml",
            "parameters": [{"name": "k0_scale", "paths": ["bearings[0].k"], "low": 0.8, "high": 1.25, "scale": True}],
            "speed": {"rpm_low": 500.0, "rpm_high": 3000.0, "count": 3},
            "outputs": {"modes": 4},
        },
        base=tabulated,
    )
    assert space.rotor_at([1.1], as_solved=False).bearings[0].k == pytest.approx(
        [1.1 * k for k in tabulated.bearings[0].k]
    )
    tr.generate(space, 2, tmp_path / "d", shard_size=2, progress=False)
    rows = tr.read_dataset(tmp_path / "d").to_pandas()
    assert (rows["status"] == "ok").all()
    for sample in (0, 1):
        mine = rows[rows["sample"] == sample]
        rotor = space.rotor_at([float(mine["k0_scale"].iloc[0])])
        want = tr.solve(rotor, rpm=mine["rpm"].to_numpy(), cutoff_hz=space.cutoff_hz).lowest(4).shaft_view_hz[0]
        np.testing.assert_allclose(mine[[f"f{k}_hz" for k in range(1, 5)]].to_numpy(), want.numpy(), rtol=1e-9)
    with pytest.raises(tr.RotorValidationError, match=r"parameters\[0\]\.scale"):
        tr.DesignSpace.from_dict(
            {
                "base": "x",
                "parameters": [{"name": "s", "paths": ["bearings[0].k"], "low": 0.8, "high": 1.2, "scale": "yes"}],
                "speed": {"rpm_low": 0.0, "rpm_high": 3000.0, "count": 3},
            },
            base=tabulated,
        )


def _anisotropic_tables(paper_rotor, rows: dict) -> tr.Rotor:
    """The paper rotor (its own basis: a small full solve) with bearings[0] tabulated in all eight
    coefficients (rows: name -> values at RPM_AT) and the others as they are."""
    import dataclasses

    base = paper_rotor.with_basis(**tr.PAPER_BASIS)
    b0 = dataclasses.replace(base.bearings[0], rpm=tuple(RPM_AT), **rows)
    return base.replace(bearings=(b0, *base.bearings[1:]))


RPM_AT = [0.0, 1200.0, 2400.0, 3600.0]
ROWS = dict(
    k=(1.0e9, 1.4e9, 2.0e9, 2.2e9),
    k_cross=(0.0, 1e8, 3e8, 4e8),
    c=(4e5, 5e5, 6e5, 6.5e5),
    c_cross=(0.0, 1e4, 2e4, 3e4),
    k_yy=(2.0e9, 2.4e9, 3.0e9, 3.6e9),
    k_yx=(0.0, -2e8, -5e8, -6e8),
    c_yy=(5e5, 6e5, 7e5, 8e5),
    c_yx=(0.0, -1e4, -3e4, -2e4),
)


def test_anisotropic_tables_equal_constant_bearings_at_their_speeds(paper_rotor):
    """Issue 26 / 28: all eight coefficients tabulated against speed.  At each table speed the
    stationary form's modes equal those of constant anisotropic coefficients from that row (1e-10);
    between them the stationary stiffness follows scipy's PCHIP of each raw coefficient (1e-12)."""
    import dataclasses

    from scipy.interpolate import PchipInterpolator

    from torchrotor.solve.stationary import stationary_real_form

    rotor = _anisotropic_tables(paper_rotor, ROWS)
    assert rotor.bearings[0].anisotropic and tr.campbell(rotor, rpm=[0.0, 600.0]).form == "stationary"
    system = tr.discretise(rotor)
    for i, rpm in enumerate(RPM_AT[1:], start=1):
        row = {name: values[i] for name, values in ROWS.items()}
        constant = rotor.replace(
            bearings=(dataclasses.replace(rotor.bearings[0], rpm=None, **row), *rotor.bearings[1:])
        )
        a = tr.stationary_modes(system, rpm=[rpm], vectors=False).eigenvalues
        b = tr.stationary_modes(constant, rpm=[rpm], vectors=False).eigenvalues
        assert ((a - b).abs() / b.abs().clamp_min(1.0)).max() < 1e-10, rpm
    between = 1800.0
    row = {name: float(PchipInterpolator(RPM_AT, values)(between)) for name, values in ROWS.items()}
    constant = rotor.replace(bearings=(dataclasses.replace(rotor.bearings[0], rpm=None, **row), *rotor.bearings[1:]))
    omega = torch.tensor([[between * RAD_S_PER_RPM]], dtype=torch.float64)
    K_table = stationary_real_form(system, omega)[2]
    K_constant = stationary_real_form(tr.discretise(constant), omega)[2]
    assert (K_table - K_constant).abs().max() <= 1e-12 * K_constant.abs().max()


def test_static_loads_on_anisotropic_tables_sum_to_the_weight(paper_rotor):
    rotor = _anisotropic_tables(paper_rotor, ROWS)
    loads = tr.static(rotor, rpm=1800.0)
    assert abs(loads.reactions_n.sum(0) + loads.total_load_n).max() < 1e-9 * loads.weight_n
