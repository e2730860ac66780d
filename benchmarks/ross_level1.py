"""torchrotor's API 617 Level I analysis against ROSS's `run_level1`, side by side.

    .venv-ross/bin/python benchmarks/ross_level1.py [--element 0.05] [--points 11]

ROSS (ross-rotordynamics 2.3.0) is not a dependency of torchrotor; `bash scripts/setup_ross.sh`
installs it beside torchrotor in .venv-ross.  Without ROSS it says so and exits 0.  The rotor is
data/compressor.toml with rigid disks and without its coupling mass (benchmarks/ross_compare.py
builds it in ROSS: Timoshenko elements of at most `--element` m, nodes at every section end, disk
and bearing).  Both apply a pure cross-coupling k_xy = Q, k_yx = -Q at the impeller's node at the
rated speed (the operating range's top, 9000 rpm) for the same Q from 0 to 10 Q_A (ROSS's
`stiffness_range` is spaced linearly, `np.linspace`, whatever its docstring says), and read the
log decrement of the first mode that does not whirl backward (ROSS) / the first forward mode
(torchrotor).  Printed: both curves, their largest difference, Q_0 from each (ROSS's by linear
interpolation of its curve, torchrotor's refined by root-finding, and torchrotor's by the same
linear interpolation), and the time of each.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from ross_compare import ross_rotor  # noqa: E402

import torchrotor as tr  # noqa: E402

RPM = 9000.0


def zero_crossing(q: np.ndarray, dec: np.ndarray) -> float | None:
    """Q where a curve's log decrement first falls through zero, by linear interpolation."""
    below = np.nonzero(dec <= 0)[0]
    if not len(below) or below[0] == 0:
        return None
    i = int(below[0])
    return float(q[i - 1] + dec[i - 1] * (q[i] - q[i - 1]) / (dec[i - 1] - dec[i]))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--element", type=float, default=0.05, help="ROSS's largest shaft element, m")
    ap.add_argument("--points", type=int, default=11)
    args = ap.parse_args(argv)
    try:
        import ross
    except ImportError:
        print("ROSS is not installed here: see this script's docstring for how to install it beside torchrotor")
        return
    rotor = tr.Rotor.from_toml(ROOT / "data" / "compressor.toml").rigid_disks().replace(masses=())
    impeller = float(rotor.stages[0].position)
    t0 = time.perf_counter()
    ours = tr.level1_stability(rotor, RPM, points=args.points)
    t_ours = time.perf_counter() - t0
    qa = ours.qa_n_per_m
    q = np.linspace(0.0, 10 * qa, args.points)
    model = ross_rotor(rotor, args.element)
    model.rated_w = RPM * np.pi / 30
    node = int(np.argmin(np.abs(model.nodes_pos - np.float64(impeller))))
    t0 = time.perf_counter()
    theirs = model.run_level1(n=node, stiffness_range=(0.0, 10 * qa), num=args.points)
    t_ross = time.perf_counter() - t0
    ross_dec = np.asarray(theirs.log_dec)
    our_dec = np.interp(q, ours.q_n_per_m, ours.log_decrement)  # our curve holds these q (and Q_A)
    print(f"ROSS {ross.__version__}: {len(model.shaft_elements)} elements; cross-coupling at x = {impeller:g} m")
    print(f"Q_A = {qa:,.0f} N/m at {RPM:g} rpm; log decrement of the first forward mode:")
    print("        Q (N/m)      ROSS   torchrotor   difference")
    for v, a, b in zip(q, ross_dec, our_dec):
        print(f"   {v:12,.0f}  {a:8.5f}    {b:8.5f}     {b - a:+.2e}")
    print(f"largest difference {np.abs(our_dec - ross_dec).max():.2e} (log decrement)")
    q0_ross, q0_lin = zero_crossing(q, ross_dec), zero_crossing(q, our_dec)
    show = lambda v: "not reached" if v is None else f"{v:,.0f} N/m"  # noqa: E731
    print(f"Q_0: ROSS {show(q0_ross)} (linear in its curve), torchrotor {show(ours.q0_n_per_m)} (refined),")
    print(f"     torchrotor {show(q0_lin)} by the same linear interpolation")
    if q0_ross is not None and q0_lin is not None:
        print(f"     relative difference of the interpolated Q_0: {q0_lin / q0_ross - 1:+.2e}")
    print(f"time: ROSS run_level1 {t_ross:.2f} s ({args.points} points), tr.level1_stability {t_ours:.2f} s")


if __name__ == "__main__":
    main()
