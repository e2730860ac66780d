"""torchrotor's point masses, pedestals and static bearing loads against ROSS's, side by side.

    .venv-ross/bin/python benchmarks/ross_machines.py [--element 0.25]

ROSS (ross-rotordynamics 2.3.0) is not a dependency of torchrotor; `bash scripts/setup_ross.sh`
installs it beside torchrotor in its own environment, .venv-ross.  Without ROSS it says so and
exits 0.  The rotor is data/turbine_generator_train.toml (the paper's rotor, a coupling half as
a point mass at its right end, four bearings on pedestals) with rigid disks (ROSS has no elastic
disks), built in ROSS by benchmarks/ross_compare.py's mesh (Timoshenko elements of at most
`--element` m, nodes at every section end, disk and bearing) with:

* the coupling half as a `DiskElement` of its mass and inertias at its node (torchrotor's
  `PointMass`: a rigid body at a point, docs/machines.md);
* each pedestal as ROSS models one: the bearing from the shaft node to a pedestal node
  (`BearingElement(n, n_link=...)`), a `PointMass` of the pedestal's mass there, and a
  `BearingElement` of the pedestal's stiffness and damping from it to the ground.

Compared: (a) the 15 lowest forward and 15 lowest backward damped whirl frequencies at 0 and
3000 rpm (lateral modes), (b) ROSS's `run_static` (its supports rigid, kxx = 1e20 N/m, its
gravity 9.8065 m/s^2) against `tr.static` of the same rotor on ground bearings of 1e14 N/m under
the same gravity: each bearing's reaction and the deflection at every node of ROSS's mesh.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from ross_compare import N_MODES, ross_lateral_hz, ross_rotor  # noqa: E402

import torchrotor as tr  # noqa: E402

#: ROSS's gravity in run_static (rotor_assembly.py: g = -9.8065)
ROSS_GRAVITY = 9.8065
#: ROSS's rigid support in run_static
RIGID = 1e14


def train() -> tr.Rotor:
    return tr.Rotor.from_toml(ROOT / "data" / "turbine_generator_train.toml").rigid_disks()


def ross_train(rotor: tr.Rotor, element_m: float):
    """The train in ROSS: ross_compare's shaft and disks, the point mass as a disk, each pedestal
    a linked node with its mass and its spring to the ground."""
    import ross as rs

    bare = rotor.replace(
        bearings=tuple(dataclasses.replace(b, pedestal=None) for b in rotor.bearings), masses=(), basis=rotor.basis
    )
    extra = tuple(m.position for m in rotor.masses)
    base = ross_rotor(bare.with_basis(extra_knots=extra) if extra else bare, element_m)
    nodes = np.asarray(base.nodes_pos)
    node = lambda x: int(np.argmin(np.abs(nodes - x)))  # noqa: E731
    disks = list(base.disk_elements) + [
        rs.DiskElement(n=node(m.position), m=m.mass, Id=m.transverse_inertia, Ip=m.polar_inertia) for m in rotor.masses
    ]
    bearings, point_masses = [], []
    link = len(nodes)  # pedestal nodes after the shaft's
    for b, shaft_bearing in zip(rotor.bearings, base.bearing_elements):
        (kxx, kxy), (kyx, kyy) = b.stiffness_matrix_own
        (cxx, cxy), (cyx, cyy) = b.damping_matrix_own
        coefficients = dict(kxx=kxx, kxy=kxy, kyx=kyx, kyy=kyy, cxx=cxx, cxy=cxy, cyx=cyx, cyy=cyy)
        if b.pedestal is None:
            bearings.append(rs.BearingElement(n=shaft_bearing.n, **coefficients))
            continue
        p = b.pedestal
        bearings.append(rs.BearingElement(n=shaft_bearing.n, n_link=link, **coefficients))
        point_masses.append(rs.PointMass(n=link, m=p.mass))
        (kpx, kpy), (cpx, cpy) = p.stiffness_xy, p.damping_xy
        bearings.append(rs.BearingElement(n=link, kxx=kpx, kyy=kpy, cxx=cpx, cyy=cpy))
        link += 1
    return rs.Rotor(base.shaft_elements, disks, bearings, point_mass_elements=point_masses)


def frequencies(rotor: tr.Rotor, model, rpm: float) -> float:
    """The largest relative difference of the 15 lowest forward and backward whirl frequencies (at
    rest forward and backward coincide: the 30 lowest, sorted, as benchmarks/ross_compare.py)."""
    forward, backward = ross_lateral_hz(model, rpm)
    hz = tr.solve(rotor, rpm=[rpm]).shaft_view_hz[0, 0].numpy()
    mine = (np.sort(hz[hz > 0]), np.sort(-hz[hz < 0]))
    if rpm == 0.0:
        pairs = [(np.sort(np.concatenate(mine)), np.sort(np.r_[forward, backward]), 2 * N_MODES)]
    else:
        pairs = [(mine[0], np.sort(forward), N_MODES), (mine[1], np.sort(backward), N_MODES)]
    return max(float(np.max(np.abs(a[:n] / b[:n] - 1))) for a, b, n in pairs)


def static_side_by_side(rotor: tr.Rotor, element_m: float) -> tuple[float, float]:
    """(reactions, deflection): the largest difference of each bearing's reaction over the
    largest reaction, and of the deflection at ROSS's nodes over the largest deflection."""
    on_ground = rotor.replace(
        bearings=tuple(tr.Bearing(position=b.position, k=RIGID) for b in rotor.bearings), masses=rotor.masses
    )
    model = ross_train(on_ground, element_m)
    ross_static = model.run_static()
    ross_reactions = np.array(list(model.bearing_forces_tag.values()))
    ross_y = np.asarray(ross_static.deformation)
    mine = tr.static(on_ground, gravity=(0.0, -ROSS_GRAVITY), stations=np.asarray(model.nodes_pos))
    reactions = float(np.max(np.abs(mine.reactions_n[:, 1] - ross_reactions)) / np.abs(ross_reactions).max())
    deflection = float(np.max(np.abs(mine.deflection_m[:, 1] - ross_y)) / np.abs(ross_y).max())
    return reactions, deflection


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--element", type=float, default=0.25, help="ROSS's longest shaft element, m")
    args = parser.parse_args()
    try:
        import ross  # noqa: F401
    except ImportError:
        print("ROSS is not installed here: bash scripts/setup_ross.sh, then .venv-ross/bin/python", __file__)
        return
    rotor = train()
    model = ross_train(rotor, args.element)
    for rpm in (0.0, 3000.0):
        worst = frequencies(rotor, model, rpm)
        print(f"whirl frequencies at {rpm:g} rpm, {N_MODES} forward + {N_MODES} backward: {worst:.1e}")
    reactions, deflection = static_side_by_side(rotor, args.element)
    print(f"run_static against tr.static: reactions {reactions:.1e} of the largest, deflection {deflection:.1e}")


if __name__ == "__main__":
    main()
