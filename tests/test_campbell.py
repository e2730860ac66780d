"""Campbell diagrams: tracking, critical speeds, margins, mode types (issue 4)."""

import csv
import json

import numpy as np
import pytest
from conftest import PAPER_ROTOR

import torchrotor as tr
from torchrotor import Basis, Bearing, Disk, Material, Rotor, Section
from torchrotor.analyses.campbell import campbell
from torchrotor.basis.disk import disk_modes
from torchrotor.cli import main
from torchrotor.modes.types import DISK, SHAFT, mode_types
from torchrotor.testing import STEEL

STIFF = Material(7800.0, 2.1e17, 0.3)


def _rigid_symmetric_rotor(L=0.4, b=0.5, k=1e7):
    """A big thin disk at mid-span of a very stiff short shaft on two equal bearings: its
    cylindrical and conical modes decouple by symmetry, and both are known in closed form."""
    return Rotor(
        material=STIFF,
        sections=(Section(0.0, L, 0.03),),
        disks=(Disk(L / 2, 0.03, b, 0.02, material=STEEL),),
        bearings=(Bearing(0.0, k), Bearing(L, k)),
        basis=Basis(8, 3, 0, "paper"),
    )


def _closed_form(rotor):
    """Total mass m, diametral J_d (about mid-span) and polar J_p of shaft + disk; bearing k."""
    s = rotor.sections[0]
    L = s.length
    m = STIFF.density * s.area * L + rotor.disk_mass(0)
    Jd = STIFF.density * (s.area * L**3 / 12 + s.second_moment * L) + rotor.disk_diametral_inertia(0)
    Jp = 2 * STIFF.density * s.second_moment * L + rotor.disk_polar_inertia(0)
    k = rotor.bearings[0].k
    return m, Jd, Jp, 2 * k, 2 * k * (L / 2) ** 2


def test_critical_speeds_of_a_rigid_rotor_match_the_closed_form_whirl_lines():
    rotor = _rigid_symmetric_rotor()
    m, Jd, Jp, kt, kr = _closed_form(rotor)
    c = campbell(rotor, np.linspace(0, 6000, 31))
    crit = c.critical_speeds((1.0,))
    cylindrical = 60 * np.sqrt(kt / m) / (2 * np.pi)  # speed-independent whirl
    conical_backward = 60 * np.sqrt(kr / (Jd + Jp)) / (2 * np.pi)  # J_d w^2 + J_p Omega w = k_r at w = Omega
    got = sorted(x.rpm for x in crit)
    # forward conical: (J_d - J_p) Omega^2 = k_r has no root for J_p > J_d (thin disk): three crossings
    assert Jp > Jd and len(got) == 3
    expected = sorted([conical_backward, cylindrical, cylindrical])
    # stiff-shaft flexibility enters as (f / f_bending)^2 ~ 1e-8; Brent refinement to 1e-10
    np.testing.assert_allclose(got, expected, rtol=1e-6)
    whirls = sorted((round(x.rpm), x.whirl) for x in crit)
    assert {w for r, w in whirls if abs(r - cylindrical) < 1} == {"forward", "backward"}


def test_branches_stay_continuous_through_a_crossing():
    rotor = _rigid_symmetric_rotor()
    m, Jd, Jp, kt, kr = _closed_form(rotor)
    rpm = np.linspace(0, 12000, 41)
    om = rpm * 2 * np.pi / 60
    cyl = np.sqrt(kt / m) / (2 * np.pi)
    conical_fwd = (Jp * om + np.sqrt((Jp * om) ** 2 + 4 * Jd * kr)) / (2 * Jd) / (2 * np.pi)
    assert conical_fwd[0] < cyl < conical_fwd[-1]  # the forward conical branch crosses
    c = campbell(rotor, rpm)
    f = c.shaft_view_hz
    k_cyl = int(np.argmin(np.abs(f[0] - cyl)))
    k_con = int(np.argmin(np.abs(f[0] - conical_fwd[0])))
    # each branch keeps its own closed form on both sides of the crossing
    np.testing.assert_allclose(f[:, k_cyl], cyl, rtol=1e-6)
    np.testing.assert_allclose(f[:, k_con], conical_fwd, rtol=1e-6)
    assert c.labels[k_cyl] != c.labels[k_con]


def test_forward_whirl_stiffens_and_backward_softens_with_gyroscopics():
    rotor = _rigid_symmetric_rotor()
    c = campbell(rotor, np.linspace(0, 6000, 13))
    m, Jd, Jp, kt, kr = _closed_form(rotor)
    f0 = np.sqrt(kr / Jd) / (2 * np.pi)
    k_f = int(np.argmin(np.abs(c.shaft_view_hz[0] - f0)))
    k_b = int(np.argmin(np.abs(c.shaft_view_hz[0] + f0)))
    assert c.whirl[0, k_f] > 0 and c.whirl[0, k_b] < 0
    assert np.all(np.diff(c.shaft_view_hz[:, k_f]) > 0)  # forward rises
    assert np.all(np.diff(np.abs(c.shaft_view_hz[:, k_b])) < 0)  # backward falls


def _one_disk_rotor(h, E_disk):
    disk_mat = Material(7800.0, E_disk, 0.3)
    return Rotor(
        material=STEEL,
        sections=(Section(0.0, 1.2, 0.05),),
        disks=(Disk(0.6, 0.05, 0.4, h, material=disk_mat),),
        bearings=(Bearing(0.0, 1e9), Bearing(1.2, 1e9)),
        basis=Basis(14, 4, 3, "paper"),
    )


def _plate_hz(rotor):
    d, mat = rotor.disks[0], rotor.disk_material(0)
    return disk_modes(
        d.hub_radius, d.rim_radius, d.thickness, mat.density, mat.youngs_modulus, mat.poisson_ratio, 1
    ).frequencies_hz[0]


def test_thin_soft_disk_gives_a_disk_dominating_mode_near_its_plate_frequency():
    rotor = _one_disk_rotor(h=0.004, E_disk=2e10)
    f_plate = _plate_hz(rotor)
    modes = tr.solve(rotor, rpm=[0.0]).lowest(8, "forward")
    types = mode_types(modes)[0, 0].numpy()
    f = modes.shaft_view_hz[0, 0].numpy()
    near = np.abs(f - f_plate) < 0.05 * f_plate
    assert near.any() and (types[near] == DISK).all()


def test_thick_stiff_disk_gives_no_disk_dominating_mode_below_its_plate_frequency():
    rotor = _one_disk_rotor(h=0.08, E_disk=2.1e12)
    f_plate = _plate_hz(rotor)
    modes = tr.solve(rotor, rpm=[0.0]).lowest(6, "forward")
    f = modes.shaft_view_hz[0, 0].numpy()
    types = mode_types(modes)[0, 0].numpy()
    below = f < f_plate
    assert below.sum() >= 4
    assert not (types[below] == DISK).any() and (types[below] == SHAFT).sum() >= 3


def test_paper_rotor_window_counts_and_the_disk_dominated_first_large_disk_mode():
    # the paper's figure, so the paper's basis (converged, 17 forward and 17 backward branches lie
    # within +-300 Hz: 26/10/2 puts two of each above)
    rotor = Rotor.from_toml(PAPER_ROTOR).with_basis(**tr.PAPER_BASIS)
    c = campbell(rotor, np.linspace(0, 3000, 7))
    win = c.in_window(300.0)
    fwd = sum(1 for k in np.nonzero(win)[0] if c.whirl[0, k] > 0)
    bwd = sum(1 for k in np.nonzero(win)[0] if c.whirl[0, k] < 0)
    # the paper's Fig. 6(b) key: 15 forward and 16 backward within +-300 Hz (our reading agrees)
    assert (fwd, bwd) == (15, 16)
    # the paper's mode (9): disk-dominating near the large disks' 79 Hz; ours at 77.73 Hz
    k = int(np.argmin(np.abs(c.shaft_view_hz[0] - 77.733)))
    assert c.mode_type[0, k] == DISK
    # disk-dominated branches stiffen with speed faster than the rest (centrifugal stiffening)
    rise = c.shaft_view_hz[-1] - c.shaft_view_hz[0]
    shaft_fwd = win & (c.whirl[0] > 0) & (c.mode_type[0] == SHAFT)
    assert rise[k] > 40.0 and np.median(rise[shaft_fwd]) < 5.0  # 62.9 Hz vs ~2-6 Hz


def test_separation_margins_follow_api_684():
    rotor = _rigid_symmetric_rotor()
    c = campbell(rotor, np.linspace(0, 6000, 16))
    crit = c.critical_speeds()
    lo = max(x.rpm for x in crit) * 1.3
    margins = c.separation_margins((lo, lo * 1.1))
    assert all(not m.inside_range for m in margins)
    for m in margins:
        assert m.margin_percent == pytest.approx(100 * (lo - m.critical.rpm) / lo)
        # undamped: AF is infinite, required margin 17 %
        assert m.required_percent == pytest.approx(17.0)
    with pytest.raises(ValueError, match="operating range"):
        c.separation_margins((100.0, 50.0))


def test_unstable_cross_coupled_rotor_is_flagged():
    rotor = _rigid_symmetric_rotor().replace(bearings=(Bearing(0.0, 1e7, 5e6, 10.0), Bearing(0.4, 1e7, 5e6, 10.0)))
    c = campbell(rotor, np.linspace(0, 3000, 4))
    assert c.instability_onset_rpm() == 0.0 and c.unstable.any()


# --- CLI -------------------------------------------------------------------------------------------


def test_cli_campbell_writes_its_files(tmp_path, capsys):
    out = tmp_path / "c"
    assert (
        main(
            [
                "campbell",
                str(PAPER_ROTOR),
                "--rpm",
                "0:3000:4",
                "--out",
                str(out),
                "--operating",
                "2850:3150",
                "--no-progress",
                "--json",
            ]
        )
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    for name in ("campbell.csv", "campbell_shaft.png", "campbell_disk.png", "critical_speeds.csv"):
        assert (out / name).stat().st_size > 100
    rows = list(csv.DictReader(open(out / "campbell.csv")))
    n_branches = tr.solve(Rotor.from_toml(PAPER_ROTOR), rpm=[0.0]).n_modes  # the reduced default: its modes
    assert len(rows) == 4 * n_branches and {"branch", "rpm", "shaft_view_hz", "mode_type", "whirl"} <= set(rows[0])
    assert all("margin_percent" in r for r in data["critical_speeds"])


def test_cli_shapes_converge_compare(tmp_path, capsys):
    assert main(["shapes", str(PAPER_ROTOR), "--out", str(tmp_path), "-n", "3", "--format", "svg"]) == 0
    assert (tmp_path / "shapes.svg").stat().st_size > 1000
    assert main(["converge", str(PAPER_ROTOR), "--bending", "10,12", "--shear", "4", "--disk", "1,2", "-n", "4"]) == 0
    out = capsys.readouterr().out
    assert "NS1" in out and "*" in out  # ND 1 -> 2 leaves digits unchanged
    assert main(["compare", str(PAPER_ROTOR), "-n", "10", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["modes"]
    notes = [r["note"] for r in rows]
    assert notes[:5] == ["present in both models"] * 5 and "only with elastic disks" in notes


@pytest.mark.parametrize(
    "argv",
    [
        ["campbell", str(PAPER_ROTOR), "--rpm", "0:3000"],
        ["campbell", str(PAPER_ROTOR), "--operating", "fast"],
        ["shapes", str(PAPER_ROTOR), "--format", "bmp"],
        ["modes", str(PAPER_ROTOR), "--rpm", "lots"],
    ],
)
def test_cli_bad_flags_exit_nonzero_with_a_message(argv, capsys):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2 and "error" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, says",
    [
        (["modes", str(PAPER_ROTOR), "--rpm", "-3000"], "'-3000': expected a spin speed in rpm, finite and >= 0"),
        (["modes", str(PAPER_ROTOR), "--rpm", "inf"], "'inf': expected a spin speed in rpm"),
        (["modes", str(PAPER_ROTOR), "-n", "-3"], "'-3': expected a positive integer"),
        (["compare", str(PAPER_ROTOR), "-n", "0"], "'0': expected a positive integer"),
        (["shapes", str(PAPER_ROTOR), "-n", "0"], "'0': expected a positive integer"),
        (
            ["campbell", str(PAPER_ROTOR), "--orders", "1,0"],
            "'1,0': expected a comma list of positive excitation orders",
        ),
        (["campbell", str(PAPER_ROTOR), "--window", "-5"], "'-5': expected a positive number"),
        (["campbell", str(PAPER_ROTOR), "--rpm", "0:-3000:4"], "speeds finite and >= 0"),
        (["campbell", str(PAPER_ROTOR), "--operating", "3150:2850"], "0 <= MIN <= MAX"),
        (["generate", "space.toml", "--samples", "0", "--out", "x"], "'0': expected a positive integer"),
    ],
)
def test_cli_refuses_out_of_range_flags_naming_them(argv, says, capsys):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2 and says in capsys.readouterr().err


def test_cli_unwritable_output_is_a_message_not_a_traceback(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert main(["shapes", str(PAPER_ROTOR), "-n", "2", "--out", str(blocker / "sub")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("torchrotor: ") and "a_file" in err and "Traceback" not in err


def test_cli_converge_checks_every_basis_before_solving(monkeypatch, capsys):
    import importlib

    solve_module = importlib.import_module("torchrotor.analyses.paper")  # where the study calls solve
    monkeypatch.setattr(solve_module, "solve", lambda *a, **k: pytest.fail("solved before checking"))
    assert main(["converge", str(PAPER_ROTOR), "--shear", "4,-1"]) == 2
    assert "shear = -1: must be at least 0" in capsys.readouterr().err


def test_cli_tables_json(capsys):
    assert main(["tables", str(PAPER_ROTOR), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    row = next(r for r in data["table_1"] if (r["bending"], r["shear"], r["disk"]) == (26, 10, 2))
    assert abs(row["ours_hz"][0] - 14.879) < 1e-3 and row["paper_hz"][0] == 15.100


def test_cli_campbell_bad_rotor_file(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("this is not = toml = at all")
    assert main(["campbell", str(bad), "--out", str(tmp_path)]) == 2
    assert "bad.toml" in capsys.readouterr().err


@pytest.mark.parametrize("damped_cross_coupled", [False, True])
def test_lockstep_crossing_refinement_finds_brents_roots(damped_cross_coupled):
    """Issue 17: all crossings refined together (cubic start, secant on arrays) land on the
    roots Brent's method finds on each bracket alone, to 1e-10 relative, on the paper rotor and
    on a damped, cross-coupled variant of it; and each root is a crossing: the re-solved branch
    frequency there equals order x rpm / 60 to 1e-9 relative."""
    from torchrotor.analyses.crossings import _Branch, refine_crossings

    rotor = Rotor.from_toml(PAPER_ROTOR)
    if damped_cross_coupled:
        rotor = rotor.with_values({"bearings[*].k_cross": 3e8, "bearings[*].c_cross": 1e4, "bearings[*].c": 2e6})
    sweep = campbell(rotor, np.linspace(0, 3000, 16))
    brackets = []
    for n in (1.0, 2.0):
        g = np.abs(sweep.shaft_view_hz) - n * sweep.spin_hz[:, None]
        brackets += [(int(k), int(s), n) for s, k in zip(*np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0))]
    assert len(brackets) >= 10
    roots = np.array(refine_crossings(sweep, brackets))
    ks, ss, orders = (np.array(v) for v in zip(*brackets))
    branch = _Branch(sweep, ks, ss, orders)
    brent = np.array([branch.bracketed(i) for i in range(len(brackets))])
    np.testing.assert_allclose(roots, brent, rtol=1e-10, atol=0)
    residual = branch(roots) / (orders * roots / 60.0)
    assert np.abs(residual).max() < 1e-9


def test_when_no_crossing_converges_in_lockstep_each_falls_back_to_brent(monkeypatch):
    """When every crossing fails the lockstep iteration at once (seen on a tuner's design),
    scipy's array newton raises instead of flagging them; each crossing then takes the bracketed
    safeguard and lands on Brent's root."""
    from torchrotor.analyses import crossings

    sweep = campbell(Rotor.from_toml(PAPER_ROTOR), np.linspace(0, 3000, 16))
    g = np.abs(sweep.shaft_view_hz) - sweep.spin_hz[:, None]
    brackets = [(int(k), int(s), 1.0) for s, k in zip(*np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0))]

    def newton_that_fails_for_all(func, x0, **options):  # scipy's behaviour then
        raise RuntimeError("all failed to converge after 12 iterations")

    monkeypatch.setattr(crossings, "newton", newton_that_fails_for_all)
    roots = np.array(crossings.refine_crossings(sweep, brackets))
    ks, ss, orders = (np.array(v) for v in zip(*brackets))
    branch = crossings._Branch(sweep, ks, ss, orders)
    np.testing.assert_allclose(roots, [branch.bracketed(i) for i in range(len(brackets))], rtol=1e-10)


def test_a_sweeps_chunking_changes_no_answer():
    """Issue 17: the default chunk (all 31 speeds in one eig call) gives what chunks of 8 did:
    the same branches, damping and mode types (1e-10), and the same critical speeds, on a damped
    cross-coupled paper rotor."""
    rotor = Rotor.from_toml(PAPER_ROTOR).with_values(
        {"bearings[*].k_cross": 3e8, "bearings[*].c_cross": 1e4, "bearings[*].c": 2e6}
    )
    rpm = np.linspace(0, 3000, 31)
    one, eights = campbell(rotor, rpm), campbell(rotor, rpm, chunk=8)
    assert one.labels == eights.labels
    np.testing.assert_allclose(one.shaft_view_hz, eights.shaft_view_hz, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(one.damping_ratio, eights.damping_ratio, rtol=1e-8, atol=1e-10)
    np.testing.assert_array_equal(one.mode_type, eights.mode_type)
    a, b = one.critical_speeds(), eights.critical_speeds()
    np.testing.assert_allclose([c.rpm for c in a], [c.rpm for c in b], rtol=1e-10)
