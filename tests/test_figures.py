"""Figures as an engineer would draw them (issue 24, item 7): what of them can be checked in numbers.

The Campbell diagram frames the crossings and marks the critical speeds on the operating band;
the response sweep resolves every resonance it draws; labels do not overlap; mode shapes are
paired by shape; the pass/fail marks use colours no other legend entry uses."""

from __future__ import annotations

import itertools
import math
from types import SimpleNamespace

import numpy as np
import pytest
import torch
from conftest import PAPER_ROTOR
from matplotlib.colors import to_rgba
from matplotlib.lines import Line2D

import torchrotor as tr
from torchrotor.analyses.campbell import campbell
from torchrotor.analyses.ucs import critical_speed_map
from torchrotor.plots.figures import CLEARS, FAILS, pair_by_shape, plot_campbell, plot_tune, plt

SMALL = dict(family="paper", bending=10, shear=4, disk=1)  # a cheap basis: these are checks of the figures
BAND = (2850.0, 3150.0)


@pytest.fixture(scope="module")
def sweep():
    return campbell(tr.Rotor.from_toml(PAPER_ROTOR).with_basis(**SMALL), np.linspace(0.0, 3600.0, 13))


@pytest.fixture(scope="module")
def response():
    """The paper's rotor, 0.01 kg m at disk 1's plane (4.399 m), on the CLI's default 0:3600:361 grid."""
    rotor = tr.Rotor.from_toml(PAPER_ROTOR)
    return tr.unbalance_response(rotor, tr.Unbalance(0.01, position=4.399), np.linspace(0.0, 3600.0, 361))


def _boxes(fig, texts):
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    return [t.get_window_extent(renderer) for t in texts]


def _assert_apart(fig, texts):
    """No two text boxes intersect (touching within half a pixel is allowed)."""
    for (a, ta), (b, tb) in itertools.combinations(zip(_boxes(fig, texts), texts), 2):
        overlap_x = min(a.x1, b.x1) - max(a.x0, b.x0)
        overlap_y = min(a.y1, b.y1) - max(a.y0, b.y0)
        assert overlap_x <= 0.5 or overlap_y <= 0.5, (ta.get_text(), tb.get_text())


# -- Campbell diagram -------------------------------------------------------------------------------


def test_the_default_window_frames_the_crossings_of_the_orders(sweep):
    orders = (1.0, 2.0)
    auto = sweep.auto_window_hz(orders)
    assert auto == pytest.approx(1.3 * 2.0 * 3600.0 / 60.0, rel=1e-12)  # 156 Hz, not +-300
    crit = sweep.critical_speeds(orders, refine=False)
    assert crit and max(c.frequency_hz for c in crit) < auto
    fig = plot_campbell(sweep, "shaft", orders)  # window_hz=None
    assert fig.axes[0].get_ylim() == pytest.approx((-auto, auto), rel=1e-12)
    assert (sweep.in_window(None, orders) == sweep.in_window(auto)).all()
    plt.close(fig)


def test_the_shaft_view_shades_the_band_and_marks_each_critical_speed_by_its_verdict(sweep):
    fig = plot_campbell(sweep, "shaft", (1.0,), operating_rpm=BAND)
    ax = fig.axes[0]
    margins = sweep.separation_margins(BAND)
    drawn = {}
    for line in ax.lines:
        if line.get_marker() in (CLEARS["marker"], FAILS["marker"]):
            drawn[line.get_marker()] = list(zip(line.get_xdata(), line.get_ydata()))
    ok = sorted(m.critical.rpm for m in margins if m.ok)
    bad = sorted(m.critical.rpm for m in margins if not m.ok)
    assert ok and bad  # this band has both
    assert sorted(r for r, _ in drawn[CLEARS["marker"]]) == pytest.approx(ok, rel=1e-12)
    assert sorted(r for r, _ in drawn[FAILS["marker"]]) == pytest.approx(bad, rel=1e-12)
    # each mark on its branch's side of zero: forward above, backward below
    for m in margins:
        r, f = next(p for p in drawn[CLEARS["marker"] if m.ok else FAILS["marker"]] if p[0] == m.critical.rpm)
        assert np.sign(f) == (1 if m.critical.whirl == "forward" else -1) and abs(f) == pytest.approx(
            m.critical.frequency_hz, rel=1e-12
        )
    spans = [p for p in ax.patches if p.get_label().startswith("operating range")]
    assert len(spans) == 1 and spans[0].get_x() == BAND[0] and spans[0].get_width() == pytest.approx(BAND[1] - BAND[0])
    plt.close(fig)


def test_the_legend_lists_only_what_the_diagram_has(sweep):
    """Rigid disks: every branch shaft-dominating, and a stable rotor: no coupled, disk-dominating or
    'unstable' entries; the elastic-disk sweep has all three types."""
    rigid = campbell(tr.Rotor.from_toml(PAPER_ROTOR).with_basis(**SMALL).rigid_disks(), np.linspace(0.0, 3600.0, 5))
    assert not rigid.unstable.any() and set(np.unique(rigid.mode_type)) == {0}
    for c, expected in (
        (rigid, {"shaft-dominating"}),
        (sweep, {"shaft-dominating", "shaft-disk coupled", "disk-dominating"}),
    ):
        fig = plot_campbell(c, "shaft", (1.0,))
        labels = {t.get_text() for t in fig.axes[0].get_legend().get_texts()}
        assert labels & {"shaft-dominating", "shaft-disk coupled", "disk-dominating", "unstable"} == expected, labels
        plt.close(fig)


def test_the_disk_view_draws_disk_plus_solid_and_disk_minus_dashed(sweep):
    fig = plot_campbell(sweep, "disk", (1.0,))
    styles = {line.get_linestyle() for ax in fig.axes for line in ax.lines if line.get_color() != "0.35"}
    assert {"-", "--"} <= styles
    labels = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert any(t.startswith("disk+") for t in labels) and any(t.startswith("disk\u2212") for t in labels)
    plt.close(fig)


def _colours(handle) -> set[tuple[float, ...]]:
    """The colours a legend entry shows (white and transparent fills do not count)."""
    if isinstance(handle, Line2D):
        out = {to_rgba(handle.get_color())} if handle.get_linestyle() not in ("None", "", " ") else set()
        if handle.get_marker() not in (None, "None", "", " "):
            out |= {to_rgba(handle.get_markeredgecolor()), to_rgba(handle.get_markerfacecolor())}
    else:  # a patch: the operating band
        out = {to_rgba(handle.get_facecolor())[:3] + (1.0,)}
    return {c for c in out if c[3] > 0 and c[:3] != (1.0, 1.0, 1.0)}


def _assert_marks_use_their_own_colours(legend):
    entries = dict(zip((t.get_text() for t in legend.get_texts()), legend.legend_handles))
    marks = {k: v for k, v in entries.items() if k.startswith("critical speed")}
    others = {k: v for k, v in entries.items() if not k.startswith("critical speed")}
    assert len(marks) == 2 and others
    clears, fails = (_colours(v) for v in marks.values())
    assert clears and fails and not clears & fails
    for name, handle in others.items():
        assert not (clears | fails) & _colours(handle), name


def test_the_tuned_campbells_pass_and_fail_marks_reuse_no_legend_colour(sweep):
    margins = sweep.separation_margins(BAND)
    verdicts = [(m.ok, 0.1) for m in margins]
    result = SimpleNamespace(
        operating_rpm=BAND,
        sweeps=(sweep, sweep),
        margins_before=margins,
        margins_after=margins,
        verdicts=(verdicts, verdicts),
        orders=(1.0,),
        start=SimpleNamespace(name="small"),
        message="a test",
    )
    fig = plot_tune(result)
    _assert_marks_use_their_own_colours(fig.axes[1].get_legend())
    plt.close(fig)
    fig = plot_campbell(sweep, "shaft", (1.0,), operating_rpm=BAND)
    _assert_marks_use_their_own_colours(fig.axes[0].get_legend())
    plt.close(fig)


# -- unbalance response -------------------------------------------------------------------------------


def _deficit(resp, rpm, amp_um) -> list[float]:
    """Per peak of resp: 1 - (the largest of amp_um (S, P) at rpm (S,) within its half-power band) / (its peak)."""
    out = []
    for pk in resp.peaks():
        p = resp.station_names.index(pk.station)
        lo, hi = (np.nan_to_num(v, nan=d) for v, d in zip(pk.rpm_half_power, (0.0, math.inf)))
        inside = (rpm >= lo) & (rpm <= hi)
        out.append(1.0 - amp_um[inside, p].max() / (1e6 * pk.amplitude_m))
    return out


def test_every_peak_the_bode_plot_draws_is_within_one_percent_of_the_refined_peak(response):
    fig = response.plot_bode()
    lines = {line.get_label(): line for line in fig.axes[0].lines}
    rpm = lines[response.station_names[0]].get_xdata()
    drawn = np.stack([lines[name].get_ydata() for name in response.station_names], axis=1)
    plt.close(fig)
    deficit = _deficit(response, rpm, drawn)
    assert len(deficit) >= 20  # 4 disks and 4 bearings, 3-5 resonances each
    assert max(deficit) < 0.01 and min(deficit) > -1e-9  # drawn no higher than the peak (Brent's)
    # the check can fail: on the 10 rpm grid alone the 23 um peak at 923 rpm (8.6 rpm band) would be drawn at 17 um
    assert max(_deficit(response, response.rpm, 1e6 * response.amplitude_m[0])) > 0.2
    # the refined sweep holds the speeds asked for, and more between them; the response itself keeps the grid asked for
    refined = response.refined()
    assert refined.requested_rpm is response.rpm and np.isin(response.rpm, refined.rpm).all()
    assert (np.diff(refined.rpm) > 0).all() and len(response.rpm) == 361 and response.requested_rpm is None
    np.testing.assert_allclose(refined.at(refined.rpm[1::50]), refined.xy[0, 1::50], rtol=1e-9, atol=1e-18)


def test_the_bode_af_labels_do_not_overlap(response):
    fig = response.plot_bode(operating_rpm=BAND)
    labels = [t for t in fig.axes[0].texts if t.get_text().startswith("AF")]
    assert len(labels) >= 4  # one per resonance with both half-power points on the sweep
    _assert_apart(fig, labels)
    plt.close(fig)


def test_the_polar_plot_labels_do_not_overlap_and_mark_the_first_critical(response):
    fig = response.plot_polar()
    texts = fig.axes[0].texts
    assert any(t.get_text() == f"peak {response.peaks()[0].rpm:.0f} rpm" for t in texts)
    _assert_apart(fig, texts)
    plt.close(fig)


# -- critical speed map -------------------------------------------------------------------------------


def test_the_ucs_bearing_labels_do_not_overlap_even_for_near_stiffnesses():
    # bearings 0, 1 at 2e9 and 2.1e9, bearings 2, 3 at 3e9 and 3.1e9 N/m: four lines 2-5 % apart
    rotor = tr.Rotor.from_toml(PAPER_ROTOR).with_basis(**SMALL)
    rotor = rotor.with_values({"bearings[1].k": 2.1e9, "bearings[3].k": 3.1e9})
    ucs = critical_speed_map(rotor, np.logspace(8, 11, 9))
    fig = ucs.plot()
    labels = [t for t in fig.axes[0].texts if t.get_text().startswith("bearing")]
    assert len(labels) == 4
    _assert_apart(fig, labels)
    plt.close(fig)
    # equal stiffnesses share one line and one label
    fig = critical_speed_map(tr.Rotor.from_toml(PAPER_ROTOR).with_basis(**SMALL), np.logspace(8, 11, 9)).plot()
    assert sorted(t.get_text() for t in fig.axes[0].texts) == ["bearings 0, 1: 2e+09 N/m", "bearings 2, 3: 3e+09 N/m"]
    plt.close(fig)


# -- mode shapes ------------------------------------------------------------------------------------------


def test_pairing_by_mac_picks_the_partner_of_the_same_shape_not_the_same_index():
    x = np.linspace(0.0, 1.0, 200)
    ref = np.stack([np.sin(k * np.pi * x) for k in (1, 2, 3, 4)])
    # the other model: modes 2 and 3 swapped in frequency, a little changed, and a mode of its own (index 2)
    other = np.stack([ref[0], ref[2] + 0.1 * ref[3], np.cos(11 * np.pi * x) * x**3, ref[1], ref[3] * (1 + 0.2 * x)])
    rows = pair_by_shape([ref, other], [np.array([1.0, 2.0, 3.0, 4.0]), np.array([1.0, 2.2, 2.5, 2.8, 3.9])])
    pairs = {row[0][0]: row[1][0] for row in rows if row[0] is not None and row[1] is not None}
    assert pairs == {0: 0, 1: 3, 2: 1, 3: 4}
    alone = [row for row in rows if row[0] is None]
    assert len(alone) == 1 and alone[0][1][0] == 2 and math.isnan(alone[0][1][1])
    # rows by their lowest frequency: 1.0, 2.0 (ref 1 with its 2.8 Hz partner), 2.2, 2.5 (the mode of its own), 3.9
    assert [row[0][0] if row[0] else None for row in rows] == [0, 1, 2, None, 3]


def test_the_paper_rotors_rigid_and_elastic_disk_modes_pair_by_shape():
    # the rigid-disk model's 4th forward mode (50.84 Hz) is the elastic-disk model's 5th, its 5th the 4th
    rotor = tr.Rotor.from_toml(PAPER_ROTOR)
    x = torch.linspace(0.0, rotor.length, 300, dtype=torch.float64)
    models = [tr.solve(r, rpm=[0.0]).lowest(8, "forward") for r in (rotor.rigid_disks(), rotor)]
    shapes = [m.shaft_deflection(x)[0, 0].numpy() for m in models]
    freqs = [m.shaft_view_hz[0, 0].numpy() for m in models]
    pairs = {row[0][0]: row[1] for row in pair_by_shape(shapes, freqs) if row[0] is not None}
    assert pairs[3][0] == 4 and pairs[4][0] == 3 and min(pairs[3][1], pairs[4][1]) > 0.95
    assert freqs[0][3] == pytest.approx(freqs[1][4], rel=1e-3)  # the same shape at the same frequency
