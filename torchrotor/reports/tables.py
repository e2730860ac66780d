"""Rows as people read them: the critical-speed table with its API 684 margins, and any rows as
a CSV file."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..analyses.critical_speeds import CriticalSpeed, Margin


def table(criticals: list[CriticalSpeed], margins: list[Margin] | None = None) -> list[dict]:
    """One plain dict per critical speed (with its margin where margins are given)."""
    rows = [
        dict(
            rpm=c.rpm,
            order=c.order,
            branch=c.branch,
            whirl=c.whirl,
            mode_type=c.mode_type,
            frequency_hz=c.frequency_hz,
            damping_ratio=c.damping_ratio,
            amplification_factor=c.amplification_factor,
        )
        for c in criticals
    ]
    for row, m in zip(rows, margins or []):
        row.update(
            margin_percent=m.margin_percent,
            required_percent=m.required_percent,
            inside_operating_range=m.inside_range,
            ok=m.ok,
        )
    return rows


def write_csv(path, rows: list[dict], empty_header: tuple[str, ...] = ("rpm",)) -> Path:
    """Rows (plain dicts of one layout) as a CSV file, header from the first row."""
    path = Path(path)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else list(empty_header))
        w.writeheader()
        w.writerows(rows)
    return path
