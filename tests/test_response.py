"""Unbalance response, half-power amplification factors, API 684 margins and the undamped critical
speed map (issue 16), against closed forms and against the eigen-solution (campbell)."""

import dataclasses
import math

import numpy as np
import pytest

import torchrotor as tr
from torchrotor import Basis, Bearing, Disk, Material, Rotor, Section
from torchrotor.analyses.response_peaks import peak_margins, peak_rows
from torchrotor.testing import STEEL

STIFF = Material(7800.0, 2.1e17, 0.3)  # a rigid shaft: flexibility enters as (k / k_shaft) ~ 1e-10
L, R = 1.0, 0.05


def _rigid_rotor(k=1e5, zeta=0.01, disk=False):
    """A rigid shaft on two equal damped bearings at its ends: a Jeffcott rotor whose translational
    mode sqrt(2k/m) and tilt mode are known in closed form (c chosen for the damping ratio zeta
    of the translational mode)."""
    m = STIFF.density * math.pi * R**2 * L
    c = zeta * math.sqrt(2 * k * m)
    disks = (Disk(0.5 * L, R, 0.2, 0.01, material=STEEL),) if disk else ()
    return Rotor(
        material=STIFF,
        sections=(Section(0.0, L, R),),
        disks=disks,
        bearings=(Bearing(0.0, k, c=c), Bearing(L, k, c=c)),
        basis=Basis(8, 3, 0, "paper"),
        name="rigid",
    ), m


def test_jeffcott_response_matches_the_closed_form():
    rotor, m = _rigid_rotor()
    k, c = rotor.bearings[0].k, rotor.bearings[0].c
    rpm = np.linspace(50, 1500, 59)
    me = 1e-4
    resp = tr.unbalance_response(rotor, tr.Unbalance(me, position=L / 2), rpm, stations=[L / 2, 0.0])
    w = rpm * 2 * math.pi / 60
    z = me * w**2 / (2 * k - m * w**2 + 2j * c * w)  # m z'' + 2c z' + 2k z = m e W^2 e^{j W t}
    for p in range(2):  # a central force moves the rigid shaft without tilt: the same everywhere
        np.testing.assert_allclose(resp.response[0, :, p], z, rtol=1e-7)
    lag = np.degrees(np.angle(z.conj()))
    np.testing.assert_allclose(resp.phase_lag_deg[0, :, 0], np.where(lag < 0, lag + 360, lag), atol=1e-5)


def test_half_power_af_of_the_jeffcott_rotor():
    rotor, m = _rigid_rotor(zeta=0.01)
    resp = tr.unbalance_response(rotor, tr.Unbalance(1e-4, position=L / 2), np.linspace(50, 1500, 59), [L / 2])
    (peak,) = resp.peaks()
    wn = math.sqrt(2 * rotor.bearings[0].k / m)
    zeta = 0.01
    # |z| = r^2 / sqrt((1 - r^2)^2 + (2 zeta r)^2): peak at r = 1 / sqrt(1 - 2 zeta^2)
    assert peak.rpm == pytest.approx(wn / math.sqrt(1 - 2 * zeta**2) * 60 / (2 * math.pi), rel=1e-7)
    # the half-power points of that curve, solved exactly: (1 - r^2)^2 + (2 zeta r)^2 = 2 r^4 (1 - 2 zeta^2)...
    r = np.linspace(0.9, 1.1, 200001)
    amp = r**2 / np.sqrt((1 - r**2) ** 2 + (2 * zeta * r) ** 2)
    band = r[amp >= amp.max() / math.sqrt(2)]
    exact_af = r[np.argmax(amp)] / (band[-1] - band[0])
    assert peak.amplification_factor == pytest.approx(exact_af, rel=1e-4)
    assert peak.amplification_factor == pytest.approx(1 / (2 * zeta), rel=2e-3)  # the 1/(2 zeta) estimate


def test_half_power_af_agrees_with_the_damping_ratio_of_well_separated_modes():
    """An off-centre unbalance excites the translational and the tilt mode (1.7x apart): each peak's
    half-power AF equals 1 / (2 zeta) of the eigen-solution at the critical speed (campbell)."""
    rotor, _ = _rigid_rotor(zeta=0.01)
    resp = tr.unbalance_response(rotor, tr.Unbalance(1e-4, position=0.2 * L), np.linspace(50, 1500, 146), [0.0])
    peaks = resp.peaks()
    c = tr.campbell(rotor, np.linspace(0, 1500, 31))
    forward = [cs for cs in c.critical_speeds() if cs.whirl == "forward"]
    assert len(peaks) == len(forward) == 2
    for pk, cs in zip(peaks, forward):
        assert pk.rpm == pytest.approx(cs.rpm, rel=1e-3)
        assert pk.amplification_factor == pytest.approx(cs.amplification_factor, rel=0.02)


def test_margins_from_the_response_peaks():
    rotor, _ = _rigid_rotor(zeta=0.01)
    resp = tr.unbalance_response(rotor, tr.Unbalance(1e-4, position=L / 2), np.linspace(50, 1500, 59), [L / 2])
    peaks = resp.peaks()
    (margin,) = peak_margins(peaks, (600.0, 700.0))
    nc, af = peaks[0].rpm, peaks[0].amplification_factor
    assert margin.margin_percent == pytest.approx(100 * (600 - nc) / 600)
    assert margin.required_percent == pytest.approx(17 * (1 - 1 / (af - 1.5)))
    assert not margin.ok  # about 9 % below the range, AF 50 asks for about 16.6 %
    (row,) = peak_rows(peaks, (600.0, 700.0))
    assert row["ok"] is False and row["amplification_factor"] == pytest.approx(af)


def test_a_peak_outside_the_sweep_has_no_af():
    rotor, _ = _rigid_rotor(zeta=0.01)
    resp = tr.unbalance_response(rotor, tr.Unbalance(1e-4, position=L / 2), np.linspace(300, 546.5, 40), [L / 2])
    assert resp.peaks() == []  # the top of the sweep is not a peak
    resp = tr.unbalance_response(rotor, tr.Unbalance(1e-4, position=L / 2), np.linspace(300, 548, 60), [L / 2])
    (pk,) = resp.peaks()
    assert math.isnan(pk.rpm_half_power[1]) and math.isnan(pk.amplification_factor)
    assert peak_margins([pk], (600.0, 700.0)) == [None]


def test_unbalances_superpose_and_an_unbalance_at_a_disk_is_at_its_position():
    rotor, _ = _rigid_rotor(disk=True)
    rpm = [200.0, 600.0]
    a = tr.unbalance_response(rotor, tr.Unbalance(1e-4, 30.0, disk=0), rpm, [0.0, L])
    b = tr.unbalance_response(rotor, tr.Unbalance(2e-4, -60.0, position=0.1), rpm, [0.0, L])
    both = tr.unbalance_response(
        rotor, [tr.Unbalance(1e-4, 30.0, position=0.5 * L), tr.Unbalance(2e-4, -60.0, position=0.1)], rpm, [0.0, L]
    )
    np.testing.assert_allclose(both.response, a.response + b.response, rtol=1e-10, atol=1e-18)


def test_response_of_a_batch_equals_each_rotor_alone(paper_rotor):
    rotors = [paper_rotor.with_values({"bearings[*].k": k}) for k in (1.5e9, 2.5e9)]
    rpm = np.linspace(600, 1200, 7)
    u = tr.Unbalance(1e-2, disk=1)
    both = tr.unbalance_response(rotors, u, rpm)
    for i, r in enumerate(rotors):
        np.testing.assert_allclose(both.response[i], tr.unbalance_response(r, u, rpm).response[0], rtol=1e-9)
    assert both.station_names == ["disk 0", "disk 1", "disk 2", "disk 3"] + [f"bearing {i}" for i in range(4)]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(unbalances=tr.Unbalance(1e-4, position=2.0)), "off the shaft"),
        (dict(unbalances=tr.Unbalance(1e-4, disk=3)), "has disks"),
        (dict(rpm=[100.0, 50.0]), "increasing"),
        (dict(rpm=[-1.0, 50.0]), r"rpm = \[-1\.0, 50\.0\]: speeds must not be negative, got -1 rpm"),
        (dict(stations=[1.5]), "off the shaft"),
        (dict(unbalances=[]), "one or more"),
    ],
)
def test_bad_response_input_is_refused_by_name(kwargs, message):
    rotor, _ = _rigid_rotor(disk=True)
    args = dict(unbalances=tr.Unbalance(1e-4, position=0.5), rpm=[100.0, 200.0], stations=None) | kwargs
    with pytest.raises(ValueError, match=message):
        tr.unbalance_response(rotor, args["unbalances"], args["rpm"], args["stations"])


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(magnitude=0.0, position=0.1), "magnitude"),
        (dict(magnitude=1e-4), "exactly one"),
        (dict(magnitude=1e-4, position=0.1, disk=0), "exactly one"),
        (dict(magnitude=1e-4, disk=-1), "disk"),
        (dict(magnitude=1e-4, position=0.1, phase_deg=float("nan")), "phase_deg"),
    ],
)
def test_bad_unbalance_is_refused_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        tr.Unbalance(**kwargs)


# --- the undamped critical speed map --------------------------------------------------------------


def test_ucs_of_the_rigid_rotor_matches_the_closed_forms():
    rotor, m = _rigid_rotor()
    k = np.array([1e3, 1e4, 1e5])
    Jd = m * (L**2 / 12 + R**2 / 4)  # about mid-span
    Jp = m * R**2 / 2
    ucs = tr.critical_speed_map(rotor, stiffness=k, n_modes=2)
    rpm = 60 / (2 * math.pi)
    np.testing.assert_allclose(ucs.critical_rpm[:, 0], np.sqrt(2 * k / m) * rpm, rtol=1e-7)
    # forward synchronous tilt: (J_d - J_p) Omega^2 = k L^2 / 2
    np.testing.assert_allclose(ucs.critical_rpm[:, 1], np.sqrt(k * L**2 / 2 / (Jd - Jp)) * rpm, rtol=1e-7)
    planar = tr.critical_speed_map(rotor, stiffness=k, n_modes=2, gyroscopic=False)
    np.testing.assert_allclose(planar.critical_rpm[:, 1], np.sqrt(k * L**2 / 2 / Jd) * rpm, rtol=1e-7)


def test_ucs_of_a_thin_disk_rotor_has_no_forward_tilt_critical():
    rotor = Rotor(
        material=STIFF,
        sections=(Section(0.0, 0.4, 0.03),),
        disks=(Disk(0.2, 0.03, 0.5, 0.02, material=STEEL),),
        bearings=(Bearing(0.0, 1e7), Bearing(0.4, 1e7)),
        basis=Basis(8, 3, 0, "paper"),
    )
    ucs = tr.critical_speed_map(rotor, stiffness=[1e7], n_modes=3)
    # J_p > J_d: the conical mode never whirls forward at the spin; the next is the shaft's bending
    assert ucs.critical_rpm[0, 0] < 1e4 and ucs.critical_rpm[0, 1] > 1e5


def test_ucs_equals_the_forward_critical_speeds_of_the_campbell_sweep(paper_rotor):
    """Two independent routes: the synchronous eigenproblem against eigenvalue sweeps, tracked
    branches and refined crossings of the undamped rotor with all bearings at one stiffness."""
    k = 2.5e9
    rotor = paper_rotor.with_values(
        {"bearings[*].k": k, "bearings[*].c": 0.0, "bearings[*].k_cross": 0.0, "bearings[*].c_cross": 0.0}
    )
    ucs = tr.critical_speed_map(paper_rotor, stiffness=[k / 2, k, 2 * k], n_modes=4)
    c = tr.campbell(rotor, np.linspace(0, 3600, 37))
    forward = sorted(cs.rpm for cs in c.critical_speeds() if cs.whirl == "forward")[:4]
    np.testing.assert_allclose(ucs.critical_rpm[1], forward, rtol=2e-6)  # the sweep's reduced solve: ~1e-6
    assert ucs.bearing_stiffness == {0: 2e9, 1: 2e9, 2: 3e9, 3: 3e9}
    assert len(ucs.actual()) == 8  # two distinct stiffnesses x four modes


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(stiffness=[1e6, 1e5]), "increasing"),
        (dict(stiffness=[0.0, 1e5]), "> 0"),
        (dict(bearings=[4]), "bearings 0..3"),
        (dict(n_modes=0), "n_modes"),
        (dict(operating_rpm=(3000, 2000)), "operating_rpm"),
    ],
)
def test_bad_ucs_input_is_refused_by_name(paper_rotor, kwargs, message):
    with pytest.raises(ValueError, match=message):
        tr.critical_speed_map(paper_rotor, **kwargs)


def test_response_and_ucs_figures_and_files(tmp_path):
    rotor, _ = _rigid_rotor()
    resp = tr.unbalance_response(rotor, tr.Unbalance(1e-4, position=0.3), np.linspace(50, 1500, 59))
    resp.plot_bode(tmp_path / "bode.png", operating_rpm=(600, 700))
    resp.plot_polar(tmp_path / "polar.png")
    resp.write_csv(tmp_path / "response.csv")
    ucs = tr.critical_speed_map(rotor, n_modes=2)
    ucs.plot(tmp_path / "ucs.png")
    ucs.write_csv(tmp_path / "ucs.csv")
    for f in ("bode.png", "polar.png", "ucs.png"):
        assert (tmp_path / f).stat().st_size > 10_000
    lines = (tmp_path / "response.csv").read_text().splitlines()
    assert lines[0] == "rpm,station,x_m,amplitude_m,phase_deg,phase_lag_deg,amplitude_x_m,amplitude_y_m"
    assert len(lines) == 1 + 59 * 2
    assert (tmp_path / "ucs.csv").read_text().splitlines()[0] == "stiffness_n_per_m,mode_1_rpm,mode_2_rpm"


def _with_section_break(rotor, x):
    """The same rotor with its section at x cut in two there (the same properties either side)."""
    cut = []
    for s in rotor.sections:
        cut += [dataclasses.replace(s, end=x), dataclasses.replace(s, start=x)] if s.start < x < s.end else [s]
    return rotor.replace(sections=tuple(cut))


def test_an_unbalance_between_knots_is_made_a_knot_of_the_basis(paper_rotor):
    """Issue 24 item 11: an unbalance's position becomes a knot of the local basis. The reference
    is the same rotor with a section break there (a knot by its own geometry): the same response,
    at the load and elsewhere. A system assembled without that knot smears the load over its
    element: off at the load by ~1e-3 of the peak (elsewhere within 1e-5), and it warns."""
    rotor = paper_rotor.rigid_disks()
    x = 5.3  # inside the span between disk 0 (2.613 m) and the coupling (10.126 m)
    u = tr.Unbalance(1e-2, position=x)
    rpm, stations = np.linspace(500, 3500, 16), [x, 2.613, 12.0, 20.0]
    ref = tr.unbalance_response(_with_section_break(rotor, x), u, rpm, stations).xy[0]
    resp = tr.unbalance_response(rotor, u, rpm, stations)
    assert x in resp.system.shaft_basis.knots[0].tolist() and rotor.basis.extra_knots is None
    scale = np.abs(ref).max(axis=(0, 2))  # each station's largest amplitude
    np.testing.assert_array_less(np.abs(resp.xy[0] - ref).max(axis=(0, 2)), 1e-9 * scale)
    with pytest.warns(UserWarning, match=r"unbalance position = 5.3 m falls inside an element"):
        smeared = tr.unbalance_response(tr.discretise(rotor), u, rpm, stations).xy[0]
    error = np.abs(smeared - ref).max(axis=(0, 2)) / scale
    assert error[0] > 1e-4 and (error[1:] < 1e-5).all()
