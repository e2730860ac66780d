"""The paper's convergence tables as text: ours above the paper's, and the paper's layout of a
convergence study (analyses/paper.py computes them)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..analyses.paper import StudyRow, TableRow


def format_table(rows: list[TableRow], digits: int = 3) -> str:
    """Ours above the paper's (where it is the paper's rotor), row by row, with the rms relative difference."""
    lines = []
    for row in rows:
        ns1, ns2, nd = row.sizes
        head = f"{row.dof:4d} {ns1:3d} {ns2:3d} {nd:2d}"
        lines.append(f"{head}  ours  " + " ".join(f"{v:8.{digits}f}" for v in row.ours_hz))
        if not np.isnan(row.paper_hz).all():
            lines.append(
                f"{'':15}paper "
                + " ".join(f"{v:8.{digits}f}" for v in row.paper_hz)
                + f"   rms {100 * row.rms_error:.2f} %"
            )
    return "\n".join(lines)


def study_title(title: str, rows: list[StudyRow]) -> str:
    """`Convergence in <title>`, with the other sizes every row shares as solved (e.g. NS2 = 10, ND = 2)."""
    names = ("NS1", "NS2", "ND")
    varied = [k for k, name in enumerate(names) if name in title.split()]
    same = [
        f"{names[k]} = {rows[0].sizes[k]}" for k in range(3) if k not in varied and len({r.sizes[k] for r in rows}) == 1
    ]
    return f"Convergence in {title}" + (f"; every row: {', '.join(same)}" if same else "")


def format_study(title: str, rows: list[StudyRow], digits: int = 3) -> str:
    """The paper's convergence layout: a '*' marks a value unchanged (to `digits`) from the row above;
    each row labelled by the basis it solved (NS1, NS2: its shaft bending and shear functions)."""
    width = max([5, *(len(r.short_basis) for r in rows)])
    lines = [title, f"{'DOF':>4} {'NS1':>4} {'NS2':>4} {'ND':>3}  {'basis':<{width}}  frequencies (Hz), * = unchanged"]
    prev = None
    for row in rows:
        cells = []
        for k, v in enumerate(row.frequencies_hz):
            txt = f"{v:.{digits}f}"
            same = prev is not None and k < len(prev) and f"{prev[k]:.{digits}f}" == txt
            cells.append(f"{txt + ('*' if same else ' '):>{digits + 6}}")
        lines.append(
            f"{row.dof:4d} {row.sizes[0]:4d} {row.sizes[1]:4d} {row.sizes[2]:3d}  {row.short_basis:<{width}}  "
            + "".join(cells)
        )
        prev = row.frequencies_hz
    return "\n".join(lines)
