"""The report as one self-contained HTML page (its figures embedded, and written beside it) and
its JSON.  Every number on the page is a number of `LateralReport.content`, printed to FIGURES
significant digits; each table has an id (tests/test_report.py reads the page back)."""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from ..plots.bearings import plot_bearing_coefficients

if TYPE_CHECKING:
    from .content import LateralReport

#: significant digits of every number on the page
FIGURES = 5

STYLE = """
body { font-family: system-ui, -apple-system, 'Segoe UI', sans-serif; margin: 2em auto; max-width: 70em;
       color: #1d1d1f; line-height: 1.4; padding: 0 1em; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { border-bottom: 2px solid #ccd; padding-bottom: 0.2em; margin-top: 2em; }
h3 { margin-bottom: 0.3em; } .meta { color: #555; } .note { color: #555; font-size: 0.9em; max-width: 60em; }
table { border-collapse: collapse; margin: 0.6em 0 1em; font-size: 0.9em; }
th, td { border: 1px solid #ccd; padding: 0.25em 0.6em; text-align: right; }
th { background: #eef; } td.text, th.text { text-align: left; }
.pass { color: #0a6b2d; font-weight: 600; } .fail { color: #b00020; font-weight: 600; } .none { color: #777; }
.summary td { font-size: 1.05em; } figure { margin: 0.5em 0 1.5em; } img { max-width: 100%; border: 1px solid #eee; }
.pair { display: flex; flex-wrap: wrap; gap: 1em; } .pair figure { flex: 1 1 30em; }
figcaption { color: #555; font-size: 0.9em; }
"""


def number(value, scale: float = 1.0) -> str:
    """A number as the page prints it (FIGURES significant digits), '-' where there is none."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    v = float(value) * scale
    if v == 0:
        return "0"  # not -0
    exponent = math.floor(math.log10(abs(v)))
    if -3 <= exponent < 7:  # plain digits, at least FIGURES significant ones
        return f"{v:.{max(0, FIGURES - 1 - exponent)}f}"
    return f"{v:.{FIGURES - 1}e}"


def count(items: list, word: str) -> str:
    return f"{len(items)} {word}{'' if len(items) == 1 else ('es' if word.endswith('s') else 's')}"


def verdict(ok) -> str:
    if ok is None:
        return '<span class="none">not checked</span>'
    return '<span class="pass">PASS</span>' if ok else '<span class="fail">FAIL</span>'


def table(table_id: str, columns: Sequence[Column], rows: list[dict]) -> str:
    """columns: (key, header, scale): scale None for text, else the number times scale; key 'ok'
    is shown as a verdict."""
    head = "".join(f'<th class="{"text" if s is None else ""}">{html.escape(h)}</th>' for _, h, s in columns)
    body = []
    for row in rows:
        cells = []
        for key, _, scale in columns:
            value = row.get(key)
            if key == "ok":
                counted = row.get("counted", True)
                cells.append(f"<td>{verdict(value) if counted else '<span class=none>not counted</span>'}</td>")
            elif scale is None:
                cells.append(f'<td class="text">{html.escape(str(value))}</td>')
            else:
                cells.append(f"<td>{number(value, scale)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f'<table id="{table_id}"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table>'


def figure(path: Path, caption: str) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    kind = {"png": "png", "svg": "svg+xml"}.get(path.suffix[1:], "png")
    return (
        f'<figure><img src="data:image/{kind};base64,{data}" alt="{html.escape(caption)}">'
        f"<figcaption>{html.escape(caption)} ({html.escape(path.name)})</figcaption></figure>"
    )


#: a table's column: (content key, header, scale; None: text)
Column = tuple[str, str, float | None]
SECTIONS: list[Column] = [("start_m", "start (m)", 1.0), ("end_m", "end (m)", 1.0)]
SECTIONS += [("outer_diameter_m", "outer diameter (mm)", 1e3), ("inner_diameter_m", "bore (mm)", 1e3)]
DISKS: list[Column] = [("disk", "disk", 1.0), ("x_m", "x (m)", 1.0), ("rim_diameter_m", "rim diameter (mm)", 1e3)]
DISKS += [("thickness_m", "thickness (mm)", 1e3), ("mass_kg", "mass (kg)", 1.0), ("model", "model", None)]
BEARINGS: list[Column] = [("bearing", "bearing", 1.0), ("x_m", "x (m)", 1.0)]
BEARINGS += [
    (k, f"{k} ({'MN/m' if k[0] == 'k' else 'kN s/m'})", 1e-6 if k[0] == "k" else 1e-3)
    for k in ("k_xx", "k_yy", "k_xy", "k_yx", "c_xx", "c_yy", "c_xy", "c_yx")
]
CRITICALS: list[Column] = [("branch", "mode", None), ("whirl", "whirl", None), ("mode_type", "type", None)]
CRITICALS += [("rpm", "critical speed (rpm)", 1.0), ("frequency_hz", "frequency (Hz)", 1.0)]
CRITICALS += [("damping_ratio", "damping ratio", 1.0), ("amplification_factor", "AF = 1/(2 zeta)", 1.0)]
CRITICALS += [("required_percent", "required SM (%)", 1.0), ("margin_percent", "actual SM (%)", 1.0), ("ok", "", 1.0)]
PLANES: list[Column] = [("x_m", "plane x (m)", 1.0), ("phase_deg", "phase (deg)", 1.0), ("w_kg", "W (kg)", 1.0)]
PLANES += [("u_g_mm", "4U = 4 x 6350 W/N (g mm)", 1.0)]
PEAKS: list[Column] = [
    ("branch", "mode", None),
    ("critical_rpm", "critical speed (rpm)", 1.0),
    ("station", "station", None),
]
PEAKS += [("rpm", "peak (rpm)", 1.0), ("amplitude_m", "amplitude 0-pk (um)", 1e6), ("amplification_factor", "AF", 1.0)]
PEAKS += [("required_percent", "required SM (%)", 1.0), ("margin_percent", "actual SM (%)", 1.0), ("ok", "", 1.0)]
LOADS: list[Column] = [
    ("bearing", "bearing", 1.0),
    ("x_m", "x (m)", 1.0),
    ("fx_n", "F_x (kN)", 1e-3),
    ("fy_n", "F_y (kN)", 1e-3),
]
LOADS += [("load_n", "load (kN)", 1e-3), ("load_kg", "W (kg)", 1.0)]
STABILITY: list[Column] = [
    ("criterion", "criterion", None),
    ("value", "value", 1.0),
    ("limit", "needs at least", 1.0),
    ("ok", "", 1.0),
]
UCS: list[Column] = [("stiffness_n_per_m", "bearing stiffness (MN/m)", 1e-6), ("rpm", "critical speed (rpm)", 1.0)]


def _page(report: LateralReport, figures: dict[str, Path]) -> str:
    c = report.content
    m = c["model"]
    lo, hi = c["operating_rpm"]
    v = c["verdicts"]
    out = [f"<h1>{html.escape(c['title'])}</h1>"]
    out.append(
        f'<p class="meta">operating range {number(lo)}-{number(hi)} rpm (maximum continuous speed {number(hi)} rpm);'
        f" sweeps 0-{number(c['sweep_rpm'][1])} rpm; torchrotor {html.escape(c['torchrotor'])}, {c['generated']}</p>"
    )
    summary = [
        ("critical speeds clear of the operating range (API 684, Campbell)", v["critical_speed_margins"]),
        ("unbalance response margins (API 617 unbalance, half-power AF)", v["response_margins"]),
        ("Level I stability (API 617)", v["level1_stability"]),
    ]
    out.append('<table class="summary" id="summary"><tbody>')
    out += [f'<tr><td class="text">{html.escape(k)}</td><td>{verdict(ok)}</td></tr>' for k, ok in summary]
    out.append("</tbody></table>")

    out.append("<h2>1. Model</h2>")
    out.append(
        f"<p>length {number(m['length_m'])} m, mass {number(m['mass_kg'])} kg; {count(m['sections'], 'shaft section')},"
        f" {count(m['disks'], 'disk')}, {count(m['masses'], 'point mass')}, {count(m['bearings'], 'bearing')};"
        f" solved in the {html.escape(m['form'])} form.</p><p>{html.escape(m['basis'])}"
        f" (these modes: the {m['estimated_modes']} lowest at {number(m['coefficients_rpm'])} rpm)</p>"
    )
    out.append("<h3>Shaft sections</h3>" + table("sections", SECTIONS, m["sections"]))
    if m["disks"]:
        out.append("<h3>Disks</h3>" + table("disks", DISKS, m["disks"]))
    if m["masses"]:
        out.append(
            "<h3>Point masses</h3>"
            + table("masses", [("x_m", "x (m)", 1.0), ("mass_kg", "mass (kg)", 1.0)], m["masses"])
        )
    out.append(f"<h3>Bearings at {number(m['coefficients_rpm'])} rpm</h3>" + table("bearings", BEARINGS, m["bearings"]))
    if "bearings" in figures:
        out.append(figure(figures["bearings"], "bearing coefficients against speed"))

    out.append("<h2>2. Campbell diagram and critical speeds</h2>")
    out.append('<div class="pair">' + figure(figures["campbell_shaft"], "shaft view (stationary frame)"))
    out.append(figure(figures["campbell_disk"], "disk view") + "</div>")
    out.append(
        '<p class="note">Critical speeds: crossings of each branch with 1X; AF = 1/(2 zeta) of the eigen-solution;'
        " API 684's separation margin, required for AF >= 2.5. Backward modes are listed, not counted in the"
        " verdict: an unbalance on isotropic supports does not excite them.</p>"
    )
    out.append(table("critical_speeds", CRITICALS, c["critical_speeds"]))

    out.append("<h2>3. Unbalance response (API 617)</h2>")
    out.append(
        '<p class="note">For each forward (or mixed) critical speed up to the sweep\'s end: 4U per plane'
        " (U = 6350 W/N g mm, N the maximum continuous speed), placed at the crests of the mode's shape (a second"
        " plane 180 deg out of phase where the shape has a second lobe of at least half the first). AF by the"
        " half-power method on the response, solved over 30 % either side of the critical speed; margins by"
        " API 684.</p>"
    )
    peaks = [dict(m["peak"] or {}, branch=m["branch"], critical_rpm=m["critical_rpm"]) for m in c["unbalance_response"]]
    out.append(table("response_peaks", PEAKS, peaks))
    for i, mode in enumerate(c["unbalance_response"]):
        out.append(f"<h3>Mode {html.escape(mode['branch'])} at {number(mode['critical_rpm'])} rpm</h3>")
        out.append(table(f"planes_{i}", PLANES, mode["planes"]))
        out.append(figure(figures[f"response_{i}"], f"unbalance response for mode {mode['branch']}"))

    out.append("<h2>4. Undamped critical speed map</h2>")
    out.append(figure(figures["ucs"], "undamped critical speeds against bearing stiffness"))
    out.append(
        "<p>Where the bearings' own stiffness meets each mode's line:</p>" + table("ucs", UCS, c["ucs"]["actual"])
    )

    out.append("<h2>5. Bearing loads</h2>")
    out.append(table("bearing_loads", LOADS, c["bearing_loads"]))
    out.append(figure(figures["static"], "static deflection under gravity and the bearing reactions"))

    out.append("<h2>6. Level I stability (API 617)</h2>")
    s = c["level1_stability"]
    if "not_run" in s:
        out.append(f'<p class="fail">Not run: {html.escape(s["not_run"])}</p>')
    else:
        out.append(
            f"<p>Q_A = {number(s['qa_n_per_m'])} N/m, Q_0 = {number(s['q0_n_per_m'])} N/m at"
            f" {', '.join(number(x) for x in s['stations_m'])} m, at {number(s['rpm'])} rpm.</p>"
        )
        names = {"log_decrement_at_qa": "log decrement at Q_A", "q0_over_qa": "Q_0 / Q_A"}
        rows = [
            dict(criterion=names.get(k, k), value=x["value"], limit=x["limit"], ok=x["passes"])
            for k, x in s["checks"].items()
        ]
        out.append(table("stability", STABILITY, rows))
        out.append(figure(figures["stability"], "log decrement of the first forward mode against cross-coupling"))
    body = "\n".join(out)
    return (
        f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>{html.escape(c["title"])}</title>'
        f"<style>{STYLE}</style></head><body>\n{body}\n</body></html>\n"
    )


def write_report(report: LateralReport, out: Path, format: str = "png") -> list[Path]:
    """Draw the figures into `out`, then report.html and report.json."""
    out.mkdir(parents=True, exist_ok=True)
    lo_hi = report.operating_rpm
    figures = {name: out / f"{name}.{format}" for name in ("campbell_shaft", "campbell_disk", "ucs", "static")}
    report.campbell.plot("shaft", path=figures["campbell_shaft"], operating_rpm=lo_hi)
    report.campbell.plot("disk", path=figures["campbell_disk"], operating_rpm=lo_hi)
    report.ucs.plot(figures["ucs"])
    report.loads.plot(figures["static"])
    if plot_bearing_coefficients(report.rotor, out / f"bearings.{format}", lo_hi) is not None:
        figures["bearings"] = out / f"bearings.{format}"
    for i, mode in enumerate(report.modes):
        figures[f"response_{i}"] = out / f"response_{i}.{format}"
        mode.response.plot_bode(figures[f"response_{i}"], operating_rpm=lo_hi)
    if report.stability is not None:
        figures["stability"] = out / f"stability.{format}"
        report.stability.plot(figures["stability"])
    page = out / "report.html"
    page.write_text(_page(report, figures), encoding="utf-8")
    data = out / "report.json"
    data.write_text(report.to_json(), encoding="utf-8")
    return [page, data, *figures.values()]
