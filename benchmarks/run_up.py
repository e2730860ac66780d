"""What a run-up through the critical speeds costs (issue 27, performance: seconds, not minutes).

    python benchmarks/run_up.py [--repeats 2] [--seconds 10] [--rpm 3600]

The paper's rotor (data/turbine_generator.toml), 0.01 kg m at disk 1, run up from 0 to --rpm in
--seconds (0 -> 3600 rpm in 10 s: 360 rpm/s) at every disk and bearing: `tr.run_up` end to end
(the mesh, the modal basis, the reduced matrices at 33 speeds, 64 steps per revolution at the top
speed), min of the repeats; then the same integrator on the FULL stationary real form (the basis
of all 2N real coordinates, no truncation) over the first 1/40 of the steps, scaled to the run,
for the ratio; then the run's peaks against the steady response's.  Printed, nothing asserted.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import torchrotor as tr  # noqa: E402
from torchrotor.analyses import run_up_integrator as ri  # noqa: E402
from torchrotor.analyses import run_up_model  # noqa: E402
from torchrotor.analyses.discretise import as_batch, discretise  # noqa: E402
from torchrotor.analyses.response_solver import ResponseSolver, with_load_knots  # noqa: E402
from torchrotor.solve.threads import one_thread  # noqa: E402


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--rpm", type=float, default=3600.0)
    args = p.parse_args(argv)
    rotor = tr.Rotor.from_toml(ROOT / "data" / "turbine_generator.toml")
    unbalance = tr.Unbalance(0.01, disk=1)
    accel = args.rpm / args.seconds
    times, result = [], None
    for _ in range(args.repeats):
        t = time.perf_counter()
        result = tr.run_up(rotor, unbalance, 0.0, args.rpm, accel, steady=False)
        times.append(time.perf_counter() - t)
    assert result is not None
    (run,) = result.runs
    best = min(times)
    print(f"paper rotor, 0 -> {args.rpm:g} rpm in {args.seconds:g} s ({accel:g} rpm/s), 0.01 kg m at disk 1")
    print(f"{'run_up, end to end':34} {best:7.2f} s  (repeats: {', '.join(f'{s:.2f}' for s in times)})")
    print(f"{'time steps':34} {run.n_steps:7d}  ({run.n_steps / best:,.0f} steps/s)")
    print(f"{'modal basis':34} {result.basis_size:7d}  functions ({result.natural_hz.shape[1]} modes + static shapes)")

    # the same integrator on the full form: the basis of every real coordinate
    system = discretise(with_load_knots(as_batch(rotor), [unbalance]))
    xs, _ = tr.analyses.response.default_stations(rotor)
    solver = ResponseSolver(system, [unbalance], xs)
    span = (0.0, args.rpm * math.pi / 30)
    full = run_up_model.modal_model(system, solver.force, solver.stations.real, span, math.inf, 2 * system.layout.n, 33)
    part = max(1, run.n_steps // 40)
    schedule = ri.Schedule(0.0, accel * math.pi / 30, args.seconds * part / run.n_steps, part)
    t = time.perf_counter()
    with one_thread():
        ri.integrate(full, schedule, lambda first, z: None)
    full_s = (time.perf_counter() - t) * run.n_steps / part
    print(f"{'full form (2N = ' + str(full.size) + '), scaled':34} {full_s:7.1f} s  (1/40 of the steps, measured)")
    print(f"{'ratio full / modal integration':34} {full_s / best:7.1f}x")

    steady = tr.unbalance_response(rotor, unbalance, [r * args.rpm / 360 for r in range(361)]).refined()
    print(f"{'station':>10} {'run-up peak':>12} {'at rpm':>8} {'steady peak':>12} {'at rpm':>8}  ratio")
    for p_, name in enumerate(result.station_names):
        k = steady.amplitude_m[0, :, p_].argmax()
        a, s = run.peak_amplitude_m[0, p_], steady.amplitude_m[0, k, p_]
        line = f"{name:>10} {a * 1e6:9.3f} um {run.peak_rpm[0, p_]:8.1f} {s * 1e6:9.3f} um {steady.rpm[k]:8.1f}"
        print(f"{line}  {a / s:.3f}")


if __name__ == "__main__":
    main()
