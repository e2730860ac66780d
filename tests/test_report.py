"""The lateral-analysis report (issue 27 item 4): API 617's unbalance amounts and placements
against closed forms, and the page read back: every table's numbers equal the Python API's
(fresh calls, not the report's own objects), the JSON holds the same content, the command."""

import json
import math
import subprocess
from html.parser import HTMLParser

import numpy as np
import pytest
from conftest import ROOT

import torchrotor as tr
from torchrotor.report import lateral_report
from torchrotor.report.api617 import STANDARD_GRAVITY, journal_loads_kg, mass_beyond, placements
from torchrotor.report.content import response_speeds
from torchrotor.testing import STEEL

OPERATING = (6000.0, 9000.0)
#: the page prints 5 significant digits
PRINTED = 1e-4


def compressor():
    """The shipped example: a small between-bearing compressor (an elastic impeller, a rigid disk,
    a coupling mass overhung at the end, one stage for API 617's Q_A)."""
    return tr.Rotor.from_toml(ROOT / "data" / "compressor.toml")


def _uniform(length=2.0, radius=0.03, bearings=(0.0, 2.0)):
    return tr.Rotor(
        material=STEEL,
        sections=(tr.Section(0.0, length, radius),),
        bearings=tuple(tr.Bearing(x, 1e9) for x in bearings),
        basis=tr.Basis(modes=6),  # the mesh for the 6 lowest modes: these tests need the first few
        name="uniform",
    )


def test_api617_amounts_and_placements_of_a_uniform_shaft():
    """On stiff supports at the ends: the first mode gets one plane at midspan sized for both
    journals' loads (the shaft's weight), 4U = 4 x 6350 W / N; the second mode two planes at its
    crests near the quarter points, 180 degrees apart, each sized for the nearer journal's load."""
    rotor = _uniform()
    mass = STEEL.density * math.pi * 0.03**2 * 2.0
    np.testing.assert_allclose(journal_loads_kg(rotor), [mass / 2, mass / 2], rtol=1e-9)
    modes = tr.solve(rotor, rpm=[1000]).lowest(4, "forward")
    f1, f2 = (float(v) for v in modes.shaft_view_hz[0, 0, :2])
    (one,) = placements(rotor, 1000, f1, mcs_rpm=3000)
    assert one.x_m == pytest.approx(1.0, abs=2.0 / 400) and one.phase_deg == 0.0
    assert one.w_kg == pytest.approx(mass, rel=1e-9)
    assert one.u_g_mm == pytest.approx(4 * 6350 * mass / 3000, rel=1e-12)
    assert one.unbalance.magnitude == pytest.approx(one.u_g_mm * 1e-6, rel=1e-12)  # g mm -> kg m
    a, b = sorted(placements(rotor, 1000, f2, mcs_rpm=3000), key=lambda p: p.x_m)
    # the second mode of a pinned-pinned beam crests at L/4 and 3L/4 (sin 2 pi x / L)
    assert (a.x_m, b.x_m) == pytest.approx((0.5, 1.5), abs=0.02)
    assert {a.phase_deg, b.phase_deg} == {0.0, 180.0}
    assert a.w_kg == pytest.approx(mass / 2, rel=1e-9) and b.w_kg == pytest.approx(mass / 2, rel=1e-9)


def test_an_overhung_plane_is_sized_for_the_mass_beyond_its_bearing():
    rotor = _uniform(length=2.0, bearings=(0.0, 1.4))
    m_per_m = STEEL.density * math.pi * 0.03**2
    assert mass_beyond(rotor, 1.4, 1) == pytest.approx(0.6 * m_per_m, rel=1e-12)
    assert mass_beyond(rotor, 1.4, -1) == pytest.approx(1.4 * m_per_m, rel=1e-12)
    modes = tr.solve(rotor, rpm=[0]).lowest(6, "forward")
    for f in modes.shaft_view_hz[0, 0].tolist():
        for p in placements(rotor, 0.0, f, mcs_rpm=3000):
            if p.x_m > 1.4:  # the overhang
                assert p.w_kg == pytest.approx(0.6 * m_per_m, rel=1e-12)
                return
    pytest.fail("no mode of the overhung shaft crests on its overhang")


class Tables(HTMLParser):
    """Every <table id=...> of a page: id -> rows of cell texts (the header row first)."""

    def __init__(self, text: str):
        super().__init__()
        self.tables: dict[str, list[list[str]]] = {}
        self.images: list[str] = []
        self._id, self._row, self._cell = None, None, None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table" and "id" in a:
            self._id = a["id"]
            self.tables[self._id] = []
        elif tag == "tr" and self._id:
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = ""
        elif tag == "img":
            self.images.append(a["src"])

    def handle_endtag(self, tag):
        if tag == "table":
            self._id = None
        elif tag == "tr" and self._row is not None:
            self.tables[self._id].append(self._row)
            self._row = None
        elif tag in ("td", "th") and self._cell is not None:
            self._row.append(self._cell.strip())
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data

    def column(self, table: str, header: str) -> list[str]:
        head, *rows = self.tables[table]
        return [r[head.index(header)] for r in rows]


def _numbers(cells, scale=1.0):
    return [None if c == "-" else float(c) / scale for c in cells]


def _close(cells, want, scale=1.0, rel=PRINTED):
    got = _numbers(cells, scale)
    assert len(got) == len(want)
    for g, w in zip(got, want):
        if w is None or not math.isfinite(w):
            assert g is None
        else:
            assert g == pytest.approx(w, rel=rel, abs=1e-12), (cells, want)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    report = lateral_report(compressor(), OPERATING, progress=False)
    files = report.write(out)
    return report, Tables((out / "report.html").read_text()), out, files


def test_the_pages_numbers_are_the_apis(page):
    report, t, out, _ = page
    rotor = compressor()
    lo, hi = OPERATING
    c = tr.campbell(rotor, rpm=np.linspace(0.0, 1.25 * hi, 31))
    criticals = c.critical_speed_table(operating_rpm=OPERATING)
    assert len(criticals) >= 3 and t.column("critical_speeds", "mode") == [r["branch"] for r in criticals]
    for header, key in [
        ("critical speed (rpm)", "rpm"),
        ("frequency (Hz)", "frequency_hz"),
        ("damping ratio", "damping_ratio"),
        ("AF = 1/(2 zeta)", "amplification_factor"),
        ("required SM (%)", "required_percent"),
        ("actual SM (%)", "margin_percent"),
    ]:
        _close(t.column("critical_speeds", header), [r[key] for r in criticals])
    verdicts = t.column("critical_speeds", "")
    for row, cell in zip(criticals, verdicts):
        assert cell == ("not counted" if row["whirl"] == "backward" else ("PASS" if row["ok"] else "FAIL"))

    # API 617's response: the planes' amounts from the journals' static loads, the peaks from a fresh solve
    loads = np.linalg.norm(tr.static(rotor, gravity=(0, -STANDARD_GRAVITY)).reactions_n, axis=1) / STANDARD_GRAVITY
    forward = [r for r in criticals if r["whirl"] != "backward"]
    assert t.column("response_peaks", "mode") == [r["branch"] for r in forward]
    for i, row in enumerate(forward):
        planes = placements(rotor, row["rpm"], row["frequency_hz"], hi)
        if len(planes) == 1 and 0.1 < planes[0].x_m < 1.1:
            assert planes[0].w_kg == pytest.approx(loads.sum(), rel=1e-12)
        _close(t.column(f"planes_{i}", "plane x (m)"), [p.x_m for p in planes])
        _close(t.column(f"planes_{i}", "W (kg)"), [p.w_kg for p in planes])
        _close(t.column(f"planes_{i}", "4U = 4 x 6350 W/N (g mm)"), [4 * 6350 * p.w_kg / hi for p in planes])
        resp = tr.unbalance_response(rotor, [p.unbalance for p in planes], response_speeds(row["rpm"], 1.25 * hi))
        near = [r for r in resp.peak_table(OPERATING) if abs(r["rpm"] - row["rpm"]) <= 0.15 * row["rpm"]]
        best = max(near, key=lambda r: r["amplitude_m"])
        peak = {h: t.column("response_peaks", h)[i] for h in t.tables["response_peaks"][0]}
        assert peak["station"] == best["station"]
        _close([peak["peak (rpm)"]], [best["rpm"]])
        _close([peak["amplitude 0-pk (um)"]], [best["amplitude_m"]], scale=1e6)
        _close([peak["AF"]], [best["amplification_factor"]])
        _close([peak["actual SM (%)"]], [best["margin_percent"]])

    static = tr.static(rotor)
    _close(t.column("bearing_loads", "F_y (kN)"), list(static.reactions_n[:, 1]), scale=1e-3)
    _close(t.column("bearing_loads", "W (kg)"), list(loads))
    ucs = tr.critical_speed_map(rotor, operating_rpm=OPERATING)
    _close(t.column("ucs", "critical speed (rpm)"), [r for _, r in ucs.actual()])
    level1 = tr.level1_stability(rotor, hi)
    checks = dict(zip(t.column("stability", "criterion"), _numbers(t.column("stability", "value"))))
    assert checks["log decrement at Q_A"] == pytest.approx(level1.log_decrement_at_qa, rel=PRINTED)
    assert checks["Q_0 / Q_A"] == pytest.approx(level1.q0_n_per_m / level1.qa_n_per_m, rel=PRINTED)
    _close(t.column("disks", "mass (kg)"), [d.mass(STEEL) for d in rotor.disks])
    _close(t.column("bearings", "k_xx (MN/m)"), [2e7, 2e7], scale=1e-6)
    summary = dict(t.tables["summary"])
    assert summary["Level I stability (API 617)"] == ("PASS" if level1.passes else "FAIL")


def test_the_json_and_the_figures(page):
    report, t, out, files = page
    assert json.loads((out / "report.json").read_text()) == json.loads(report.to_json())
    content = json.loads(report.to_json())
    assert content["level1_stability"]["q0_n_per_m"] == pytest.approx(
        tr.level1_stability(compressor(), 9000).q0_n_per_m
    )
    pngs = sorted(p.name for p in out.glob("*.png"))
    n_modes = len(content["unbalance_response"])
    assert pngs == sorted(
        ["campbell_shaft.png", "campbell_disk.png", "ucs.png", "static.png", "stability.png"]
        + [f"response_{i}.png" for i in range(n_modes)]
    )
    assert len(t.images) == len(pngs) and all(src.startswith("data:image/png;base64,iVBOR") for src in t.images)


def test_bad_input_is_refused_by_name():
    with pytest.raises(ValueError, match=r"operating_rpm = \(0, 3000\): must be \(min, max\) rpm, 0 < min <= max"):
        lateral_report(compressor(), (0, 3000), progress=False)
    with pytest.raises(ValueError, match=r"operating_rpm = \(3000, 2000\)"):
        lateral_report(compressor(), (3000, 2000), progress=False)
    with pytest.raises(ValueError, match="rotor = 'x': give one torchrotor.Rotor"):
        lateral_report("x", OPERATING, progress=False)
    with pytest.raises(ValueError, match="format = 'pdf': the page embeds its figures as 'png' or 'svg'"):
        tr.LateralReport(*([None] * 7)).write("out", format="pdf")


def _approx(data):
    """JSON data with every float pytest.approx'ed (1e-9 relative)."""
    if isinstance(data, dict):
        return {k: _approx(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_approx(v) for v in data]
    return pytest.approx(data, rel=1e-9, abs=1e-15) if isinstance(data, float) else data


def test_the_command_prints_the_reports_content(page):
    """`torchrotor report --json` (the console script; no --out: nothing written) prints the
    content the page shows."""
    report = page[0]
    out = subprocess.run(
        ["torchrotor", "report", "data/compressor.toml", "--operating", "6000:9000", "--json", "--no-progress"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout)
    want = json.loads(report.to_json())
    assert got["files"] == []
    for key in ("critical_speeds", "unbalance_response", "bearing_loads", "level1_stability", "verdicts"):
        assert _approx(got[key]) == want[key]  # the same to round-off (another process: 1e-9)


def test_an_anisotropic_tabulated_rotor_is_reported_in_the_stationary_form(tmp_path):
    """Anisotropic bearings tabulated against speed: the stationary form throughout, each bearing's
    eight coefficients at the MCS from its table, and the figure of them against speed."""
    rotor = _uniform().replace(
        bearings=(
            tr.Bearing(0.0, k=(1e9, 1.2e9), k_yy=(2e9, 2.4e9), rpm=(0.0, 2000.0), outside="hold"),
            tr.Bearing(2.0, 1e9),
        )
    )
    report = lateral_report(rotor, (500.0, 1000.0), progress=False)
    model = report.content["model"]
    assert model["form"] == "stationary" and "reduction" in model["basis"]
    assert model["bearings"][0]["k_yy"] == pytest.approx(float(rotor.bearings[0].table().raw(np.array([1000.0]))[4, 0]))
    files = report.write(tmp_path)
    assert (tmp_path / "bearings.png") in files and (tmp_path / "report.html").exists()


def test_without_stages_level1_is_not_run_and_the_report_says_why():
    report = lateral_report(_uniform(), (500.0, 1000.0), progress=False)
    assert "no [[stages]]" in report.content["level1_stability"]["not_run"]
    assert report.content["verdicts"]["level1_stability"] is None
