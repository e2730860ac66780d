"""torchrotor against ROSS on the same rigid-disk rotor: agreement, then cost per Campbell point.

    python benchmarks/ross_compare.py [--repeats 5] [--speeds 31] [--batch 64]

ROSS (ross-rotordynamics) is not a dependency of torchrotor; `bash scripts/setup_ross.sh`
installs it beside torchrotor in its own environment, .venv-ross (ROSS 2.3.0 needs plotly < 6):

    bash scripts/setup_ross.sh
    .venv-ross/bin/python benchmarks/ross_compare.py

The rotor is the paper's (data/turbine_generator.toml) with rigid disks (ROSS has no elastic
disks): each disk is its mass, polar and diametral inertia at a node, as torchrotor's
`Rotor.rigid_disks()` models it.  ROSS meshes the shaft with Timoshenko elements (Cowper's shear
coefficient, as torchrotor) of at most `--element` m, nodes at every section end, disk and
bearing.  Checked first: the 15 lowest forward and 15 lowest backward whirl frequencies at 0 and
3000 rpm agree to 0.1 % (lateral modes only: ROSS's axial and torsional ones are left out).
Then, interleaved repeats (min and median): ROSS `run_campbell` over the sweep, torchrotor's
`campbell()` (branch tracking and critical speeds included), one `tr.solve` of the sweep, and
one batched `tr.solve` of `--batch` rotors (disk rims varied) over the sweep, each with
torchrotor's defaults and at ROSS's accuracy (SETTINGS).  The per-point ratio is ROSS's seconds
per speed over torchrotor's seconds per (rotor, speed).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import torchrotor as tr  # noqa: E402

TOLERANCE = 1e-3  # the agreement required (0.1 %)
N_MODES = 15  # forward and backward, each


def paper_rotor_rigid_disks(**basis) -> tr.Rotor:
    rotor = tr.Rotor.from_toml(ROOT / "data" / "turbine_generator.toml").rigid_disks()
    return rotor.with_basis(**basis) if basis else rotor


def ross_rotor(rotor: tr.Rotor, element_m: float):
    """The same rotor in ROSS: Timoshenko shaft elements, disks as DiskElement, isotropic bearings."""
    import ross as rs

    mat = rotor.material
    steel = rs.Material(name="torchrotor_steel", rho=mat.density, E=mat.youngs_modulus, Poisson=mat.poisson_ratio)
    stations = {s.start for s in rotor.sections} | {s.end for s in rotor.sections}
    stations |= {d.position for d in rotor.disks} | {b.position for b in rotor.bearings}
    stations = sorted(stations)
    nodes = [stations[0]]
    for a, b in zip(stations[:-1], stations[1:]):
        n = max(1, int(np.ceil((b - a) / element_m - 1e-9)))
        nodes.extend(np.linspace(a, b, n + 1)[1:].tolist())
    shaft = []
    for a, b in zip(nodes[:-1], nodes[1:]):
        mid = 0.5 * (a + b)
        sec = next(s for s in rotor.sections if s.start <= mid <= s.end)
        if sec.material is not None or sec.shear_coefficient is not None:
            raise ValueError("the comparison assumes one material and Cowper's shear coefficient")
        shaft.append(rs.ShaftElement(L=b - a, idl=2 * sec.inner_radius, odl=2 * sec.outer_radius, material=steel))
    node = lambda x: int(np.argmin(np.abs(np.asarray(nodes) - x)))  # noqa: E731
    batch = tr.RotorBatch.stack(rotor)
    disks = [
        rs.DiskElement(
            n=node(d.position),
            m=float(batch.disk_mass[0, i]),
            Id=float(batch.disk_diametral_inertia[0, i]),
            Ip=float(batch.disk_polar_inertia[0, i]),
        )
        for i, d in enumerate(rotor.disks)
    ]
    bearings = []
    for b in rotor.bearings:  # the full 2x2 matrices: anisotropic supports too
        (kxx, kxy), (kyx, kyy) = b.stiffness_matrix
        (cxx, cxy), (cyx, cyy) = b.damping_matrix
        bearings.append(
            rs.BearingElement(
                n=node(b.position), kxx=kxx, kxy=kxy, kyx=kyx, kyy=kyy, cxx=cxx, cxy=cxy, cyx=cyx, cyy=cyy
            )
        )
    return rs.Rotor(shaft, disks, bearings)


def ross_lateral_hz(model, rpm: float, num_modes: int = 120) -> tuple[np.ndarray, np.ndarray]:
    """ROSS's damped frequencies (Hz) of its lateral modes at `rpm`, forward and backward."""
    modal = model.run_modal(speed=rpm * np.pi / 30, num_modes=num_modes)
    # the first len(wd) modes (positive wd); rows: the state's displacement half, x, y, z,
    # alpha, beta, theta per node
    ev = modal.evectors[: model.ndof, : len(modal.wd)]
    ndof = model.number_dof
    lateral = np.sum(np.abs(ev[0::ndof]) ** 2 + np.abs(ev[1::ndof]) ** 2, axis=0)
    axial_torsion = np.sum(np.abs(ev[2::ndof]) ** 2 + np.abs(ev[5::ndof]) ** 2, axis=0)
    keep = lateral > axial_torsion
    hz = modal.wd[keep] / (2 * np.pi)
    whirl = np.array([modal.shapes[i].whirl for i in np.nonzero(keep)[0]])
    return hz[whirl == "Forward"], hz[whirl == "Backward"]


#: how torchrotor solves: its defaults (reduced at the basis's ceiling, enriched: ~1e-5), and
#: at ROSS's accuracy: the modal basis alone up to 1.5 x 280 Hz (the 15th forward mode at
#: 3000 rpm is at 275 Hz), ~7e-4 from the converged answer (docs/performance.md)
SETTINGS = {"default": {}, "at 0.1 %": {"cutoff_hz": 280.0, "margin": 1.5, "enrich": False}}


def torchrotor_hz(rotor: tr.Rotor, rpm: float, settings: dict) -> tuple[np.ndarray, np.ndarray]:
    f = tr.solve(rotor, rpm=[rpm], **settings).shaft_view_hz[0, 0].numpy()
    return np.sort(f[f > 0]), np.sort(-f[f < 0])


def agreement(rotor: tr.Rotor, model, settings: dict) -> float:
    """The largest relative difference on the N_MODES lowest forward and backward modes at 0
    and 3000 rpm (at rest forward and backward coincide: the 2 N_MODES lowest, sorted)."""
    worst = 0.0
    for rpm in (0.0, 3000.0):
        (fw, bw), (ross_fw, ross_bw) = torchrotor_hz(rotor, rpm, settings), ross_lateral_hz(model, rpm)
        if rpm == 0.0:
            pairs = [("pairs", np.sort(np.r_[fw, bw]), np.sort(np.r_[ross_fw, ross_bw]), 2 * N_MODES)]
        else:
            pairs = [("forward", fw, ross_fw, N_MODES), ("backward", bw, ross_bw, N_MODES)]
        for name, a, b, n in pairs:
            if len(b) < n:
                raise RuntimeError(f"ROSS gave {len(b)} {name} lateral modes at {rpm} rpm; raise num_modes")
            rel = np.abs(a[:n] / b[:n] - 1)
            worst = max(worst, float(rel.max()))
            print(f"   {rpm:6.0f} rpm {name:8s}: max rel. difference {rel.max():.2e} (mode {int(rel.argmax()) + 1})")
    return worst


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--speeds", type=int, default=31)
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--element", type=float, default=0.25, help="ROSS's largest shaft element, m")
    ap.add_argument("--ross-repeats", type=int, default=None, help="ROSS sweeps (default: --repeats)")
    args = ap.parse_args()
    try:
        import ross
    except ImportError:
        print("ROSS is not installed here: see this script's docstring for how to install it beside torchrotor")
        return
    rotor = paper_rotor_rigid_disks()
    model = ross_rotor(rotor, args.element)
    print(
        f"torch {torch.__version__}, ROSS {ross.__version__}, {torch.get_num_threads()} threads;"
        f" ROSS {model.ndof} DOF ({len(model.shaft_elements)} elements), torchrotor"
        f" {tr.discretise(rotor).mass.shape[-1]} complex DOF"
    )
    for name, settings in SETTINGS.items():
        print(f"[agreement, {name}] {N_MODES} lowest forward and backward, rigid disks (goal <= {TOLERANCE:.0e}):")
        worst = agreement(rotor, model, settings)
        print(f"   worst {worst:.2e}: {'within' if worst <= TOLERANCE else 'OUTSIDE'} {TOLERANCE:.0e}")

    rpm = np.linspace(0, 3000, args.speeds)
    rims = np.linspace(1.70, 1.80, args.batch)
    rotors = [rotor.with_value("disks[0].rim_radius", float(r)) for r in rims]

    def ross_campbell() -> float:
        fresh = ross_rotor(rotor, args.element)  # ROSS caches run_modal per speed: a new model, untimed
        return timed(lambda: fresh.run_campbell(rpm * np.pi / 30, frequencies=2 * N_MODES))

    calls = {"ROSS run_campbell": ross_campbell}
    for name, kw in SETTINGS.items():
        calls[f"campbell() + critical speeds, {name}"] = lambda kw=kw: timed(
            lambda: tr.campbell(rotor, rpm, **kw).critical_speeds()
        )
        calls[f"tr.solve, one rotor, {name}"] = lambda kw=kw: timed(lambda: tr.solve(rotor, rpm=rpm, **kw))
        calls[f"tr.solve, {args.batch} rotors, {name}"] = lambda kw=kw: timed(lambda: tr.solve(rotors, rpm=rpm, **kw))
    points = {name: args.speeds * (args.batch if "rotors" in name else 1) for name in calls}
    times: dict[str, list[float]] = {name: [] for name in calls}
    ross_repeats = args.repeats if args.ross_repeats is None else args.ross_repeats
    for name, fn in calls.items():
        if not name.startswith("ROSS"):
            fn()  # warm-up: imports, thread pools (ROSS's was the agreement check)
    for r in range(args.repeats):
        for name, fn in calls.items():
            if name.startswith("ROSS") and r >= ross_repeats:
                continue
            times[name].append(fn())
    ross_point = [t / args.speeds for t in times["ROSS run_campbell"]]
    print(f"[cost] {args.speeds} speeds, 0-3000 rpm, {args.repeats} interleaved repeats (min / median):")
    for name, ts in times.items():
        per = [t / points[name] for t in ts]
        line = f"   {name:42s} {min(ts):7.3f} / {statistics.median(ts):8.3f} s   {1e3 * min(per):8.3f} ms/point"
        if not name.startswith("ROSS"):
            line += f"   ROSS/this {min(ross_point) / min(per):5.0f}x (min)"
            line += f" {statistics.median(ross_point) / statistics.median(per):5.0f}x (median)"
        print(line)


if __name__ == "__main__":
    main()
