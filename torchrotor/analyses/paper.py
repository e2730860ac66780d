"""The paper's convergence study (Tables 1-3) beside ours, and the same study on any rotor."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

import numpy as np

from ..model import Rotor
from ..progress import Progress
from ..reports.modes_table import solved_basis_label
from ..validation import integer, real
from .modal import solve

# (NS1, NS2, ND) -> the paper's 15 lowest frequencies at rest (Hz), as printed.
TABLE_1 = {
    (10, 10, 2): [16.0, 25.9, 40.9, 52.5, 60.0, 67.4, 84.2, 87.3, 94.5, 111.4, 121.2, 142.6, 235.8, 349.8, 563.6],
    (15, 10, 2): [15.3, 23.9, 39.9, 52.1, 59.2, 64.2, 67.9, 76.8, 80.3, 102.9, 115.3, 135.2, 177.3, 224.3, 295.0],
    (20, 10, 2): [15.2, 23.3, 39.7, 52.0, 58.5, 63.3, 67.7, 76.6, 79.9, 101.6, 114.6, 131.0, 169.8, 189.2, 270.6],
    (22, 10, 2): [15.2, 23.0, 39.6, 51.8, 58.5, 63.3, 67.7, 76.3, 79.9, 100.3, 112.8, 128.0, 168.0, 188.2, 268.0],
    (24, 10, 2): [15.1, 23.0, 39.6, 51.7, 58.5, 63.2, 67.7, 76.1, 79.6, 97.9, 111.8, 127.5, 167.5, 187.3, 262.4],
    (26, 10, 2): [15.1, 23.0, 39.6, 51.7, 58.4, 63.2, 67.6, 76.1, 79.6, 97.5, 111.3, 127.5, 167.4, 187.2, 262.3],
}
TABLE_2 = {
    (26, 0, 2): [
        15.102,
        22.990,
        39.575,
        51.711,
        58.445,
        63.205,
        67.627,
        76.109,
        79.642,
        97.490,
        111.32,
        127.48,
        167.41,
        187.24,
        262.32,
    ],
    (26, 5, 2): [
        15.102,
        22.989,
        39.575,
        51.711,
        58.445,
        63.205,
        67.627,
        76.109,
        79.641,
        97.485,
        111.32,
        127.48,
        167.40,
        187.23,
        262.32,
    ],
    (26, 10, 2): [
        15.102,
        22.989,
        39.574,
        51.711,
        58.444,
        63.204,
        67.625,
        76.108,
        79.641,
        97.483,
        111.32,
        127.47,
        167.39,
        187.22,
        262.29,
    ],
    (26, 15, 2): [
        15.102,
        22.988,
        39.574,
        51.711,
        58.444,
        63.204,
        67.625,
        76.108,
        79.641,
        97.483,
        111.32,
        127.47,
        167.39,
        187.21,
        262.27,
    ],
}
TABLE_3 = {
    (26, 10, 0): [
        15.114,
        22.990,
        39.777,
        53.048,
        58.866,
        66.937,
        70.302,
        98.743,
        128.68,
        157.05,
        183.51,
        265.38,
        322.72,
        350.82,
        375.18,
    ],
    (26, 10, 1): [
        15.102,
        22.989,
        39.574,
        51.711,
        58.445,
        63.205,
        67.625,
        76.108,
        79.642,
        97.485,
        111.32,
        127.48,
        167.46,
        187.30,
        262.51,
    ],
    (26, 10, 2): [
        15.102,
        22.989,
        39.574,
        51.711,
        58.444,
        63.204,
        67.625,
        76.108,
        79.641,
        97.483,
        111.32,
        127.47,
        167.39,
        187.22,
        262.29,
    ],
    (26, 10, 5): [
        15.102,
        22.989,
        39.574,
        51.711,
        58.444,
        63.204,
        67.625,
        76.108,
        79.641,
        97.483,
        111.32,
        127.47,
        167.39,
        187.22,
        262.28,
    ],
}
TABLES = {1: TABLE_1, 2: TABLE_2, 3: TABLE_3}
#: sha256 of the rotor the tables are for (the paper's section 4, data/turbine_generator.toml):
#: its material, sections, disks and bearings; name, description, basis and shear scaling aside
PAPER_ROTOR_SHA256 = "2f2e20670d8c28acfdfa0949932ae95e3d35b8ec417d349a49aa137af8e459e9"


def rotor_fingerprint(rotor: Rotor) -> str:
    """sha256 of what makes a rotor physically the one it is (see PAPER_ROTOR_SHA256)."""
    data = {k: v for k, v in rotor.to_dict().items() if k in ("material", "sections", "disks", "bearings")}
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def is_paper_rotor(rotor: Rotor) -> bool:
    """True if `rotor` is the paper's rotor, so that the paper's tables speak for it."""
    return rotor_fingerprint(rotor) == PAPER_ROTOR_SHA256


@dataclass
class TableRow:
    sizes: tuple[int, int, int]  # (NS1, NS2, ND)
    dof: int  # real degrees of freedom, 2 (NS1 + NS2 + 4 ND)
    ours_hz: np.ndarray  # 15 lowest forward frequencies at rest
    paper_hz: np.ndarray

    @property
    def relative_error(self) -> np.ndarray:
        return (self.ours_hz - self.paper_hz) / self.paper_hz

    @property
    def rms_error(self) -> float:
        return float(np.sqrt(np.mean(self.relative_error**2)))


def convergence_table(
    rotor: Rotor, table: int, paper_shear_scaling: bool = False, n_modes: int = 15, progress: Progress | None = None
) -> list[TableRow]:
    """Our frequencies for every row of the paper's Table `table` (1, 2 or 3), at rest.
    paper_hz is NaN where `rotor` is not the paper's rotor (its numbers are not for this one)."""
    table, n_modes = integer(table, "table"), integer(n_modes, "n_modes", 1)
    if table not in TABLES:
        raise ValueError(f"table = {table}: the paper has Tables 1, 2 and 3")
    rows = []
    base = rotor.replace(paper_shear_scaling=paper_shear_scaling)
    theirs = is_paper_rotor(rotor)
    for sizes, paper in TABLES[table].items():
        r = base.with_basis(family="paper", bending=sizes[0], shear=sizes[1], disk=sizes[2])
        f = solve(r, rpm=[0.0]).lowest(n_modes, "forward").shaft_view_hz[0, 0].cpu().numpy()
        dof = 2 * (sizes[0] + sizes[1] + len(r.disks) * sizes[2])
        rows.append(TableRow(sizes, dof, f, np.array(paper[:n_modes]) if theirs else np.full(n_modes, np.nan)))
        if progress is not None:
            progress.update()
    return rows


def convergence_tables(
    rotor: Rotor, paper_shear_scaling: bool = False, n_modes: int = 15, progress: bool = False
) -> dict[int, list[TableRow]]:
    """All three of the paper's tables (see convergence_table), with one progress report."""
    with Progress(sum(map(len, TABLES.values())), "tables", "solve", enabled=progress) as bar:
        return {t: convergence_table(rotor, t, paper_shear_scaling, n_modes, bar) for t in TABLES}


@dataclass
class StudyRow:
    sizes: tuple[int, int, int]  # (NS1, NS2, ND) as solved: shaft bending and shear functions, disk functions
    dof: int  # real degrees of freedom of that basis, all of them solved (the full problem, no reduction)
    frequencies_hz: list[float]  # n lowest forward shaft-view frequencies
    basis: str = ""  # the basis solved, as reports name it (modes_report.basis_label)
    family: str = ""  # "paper" or "local"
    elements_per_span: tuple[int, ...] | None = None  # a local basis's mesh as solved

    @property
    def short_basis(self) -> str:
        """The basis column of the table: "paper", or "local" with its elements per span."""
        if self.elements_per_span is None:
            return self.family
        lo, hi = min(self.elements_per_span), max(self.elements_per_span)
        return f"local {lo}-{hi}" if lo != hi else f"local {lo}"


def convergence_study(
    rotor: Rotor,
    rpm: float = 0.0,
    n_modes: int = 15,
    bending=(10, 15, 20, 22, 24, 26),
    shear=(0, 5, 10, 15),
    disk=(0, 1, 2, 5),
    progress: bool = False,
) -> dict[str, list[StudyRow]]:
    """The paper's study (Tables 1-3) on any rotor and speed: the n_modes lowest forward frequencies as
    NS1, NS2 and ND vary one at a time, the others as in the rotor file.  NS1 and NS2 size the
    paper's basis, so those two studies use it whatever the file's family; the ND study keeps
    the file's basis (the converged local one by default).  Every row is the full problem on its
    basis (no reduction) and carries the basis as solved: its sizes, DOF and label."""
    rpm, n_modes = real(rpm, "rpm"), integer(n_modes, "n_modes", 1)
    settings = {
        "bending functions NS1 (paper basis)": [dict(family="paper", bending=v) for v in bending],
        "shear functions NS2 (paper basis)": [dict(family="paper", shear=v) for v in shear],
        "disk functions ND (the rotor's basis)": [dict(disk=v) for v in disk] if rotor.disks else [],
    }
    # every variant is built (validated) before the first solve
    studies = {title: [rotor.with_basis(**kw) for kw in variants] for title, variants in settings.items()}
    out = {}
    with Progress(sum(map(len, studies.values())), "converge", "solve", enabled=progress) as bar:
        for title, variants in studies.items():
            rows = []
            for r in variants:
                modes = solve(r, rpm=[rpm], cutoff_hz=None)  # the basis itself, not a reduction of it
                f = modes.lowest(n_modes, "forward").shaft_view_hz[0, 0].tolist()
                L = modes.system.layout
                mesh = getattr(modes.system.shaft_basis, "elements_per_span", None)
                rows.append(
                    StudyRow(
                        (L.n_bending, L.n_shear, L.n_disk_modes),
                        2 * L.n,
                        f,
                        solved_basis_label(modes),
                        r.basis.family,
                        None if mesh is None else tuple(int(k) for k in mesh),
                    )
                )
                bar.update()
            out[title] = rows
    return out
