"""Run-up and coast-down through critical speeds (issue 27, item 3): the modal time integration
against the steady response (a very slow run), against scipy's solve_ivp on the full system
(the attenuation and shift of the peak with the acceleration), and the energy balance of an
undamped rotor; its interpolation, batching, refusals, progress, figure and command."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import torch
from scipy.integrate import solve_ivp

import torchrotor as tr
from torchrotor import Basis, Bearing, Disk, Rotor, Section
from torchrotor.analyses.discretise import as_batch, discretise
from torchrotor.analyses.response_solver import ResponseSolver, with_load_knots
from torchrotor.analyses.run_up_integrator import Schedule, integrate, recur
from torchrotor.analyses.run_up_model import modal_model
from torchrotor.solve.stationary import stationary_real_form
from torchrotor.testing import STEEL

UNBALANCE = tr.Unbalance(1e-4, position=0.3)  # off the disk: both the translation and the tilt are driven


def small_rotor(c: float = 1e4, **bearing) -> Rotor:
    """A 1 m steel shaft with a rigid disk at midspan on two bearings, the paper's basis with
    6 + 2 functions (8 complex coordinates: scipy's solve_ivp integrates the full system in
    seconds): first critical near 4020 rpm, AF 8.5."""
    return Rotor(
        material=STEEL,
        sections=(Section(0.0, 1.0, 0.03),),
        disks=(Disk(0.5, 0.03, 0.15, 0.03, rigid=True),),
        bearings=(Bearing(0.0, 1e7, c=c, **bearing), Bearing(1.0, 1e7, c=c, **bearing)),
        basis=Basis(6, 2, 0, "paper"),
        name="small",
    )


def _steady_peak(rotor, stations=(0.5,)):
    resp = tr.unbalance_response(rotor, UNBALANCE, np.linspace(3000, 5000, 21), stations=list(stations)).refined()
    (peak,) = resp.peaks()
    return peak


def test_a_very_slow_run_up_tends_to_the_steady_peak():
    """The run's peak against the steady response's (refined by re-solving) at 400 and 100 rpm/s:
    within 1 % in amplitude and speed, and closer at the slower run (measured: +0.34 % / +0.74 %
    at 400 rpm/s, +0.10 % / +0.14 % at 100 rpm/s; the run lags behind the steady curve while the
    force grows with Omega^2, so a slow run's peak is a little later and higher)."""
    peak = _steady_peak(small_rotor())
    run = tr.run_up(small_rotor(), UNBALANCE, 3600, 4500, [400, 100], stations=[0.5], steady=False)
    amp = run.peak_amplitude_m[:, 0, 0] / peak.amplitude_m - 1
    rpm = run.peak_rpm[:, 0, 0] / peak.rpm - 1
    assert np.abs(amp).max() < 0.01 and np.abs(rpm).max() < 0.01, (amp, rpm)
    assert abs(amp[1]) < abs(amp[0]) / 2 and abs(rpm[1]) < abs(rpm[0]) / 2, (amp, rpm)


def _full_reference(rotor, rpm_from, rpm_to, accel, n_steps):
    """The peak radius at x = 0.5 m and its speed by Radau (solve_ivp, rtol 1e-6: 1e-8 from
    rtol 1e-8 here) on the FULL stationary real form, M2 q'' + D2 q' + K2 q = Re([f; -j f]
    (Omega^2 - j alpha) e^{j phi}), its matrices exact polynomials in Omega (from three speeds),
    from the full steady response at the start; sampled at the run-up's n_steps + 1 times."""
    system = discretise(with_load_knots(as_batch(rotor), [UNBALANCE]))
    solver = ResponseSolver(system, [UNBALANCE], [0.5], form="stationary")
    n, ns = system.layout.n, system.layout.n_shaft
    M2, D2, K2 = (
        X[0].numpy() for X in stationary_real_form(system, torch.tensor([0.0, 1.0, 2.0], dtype=torch.float64))
    )

    def poly(X):
        return X[0], (4 * X[1] - X[2] - 3 * X[0]) / 2, (X[2] - 2 * X[1] + X[0]) / 2

    M = M2[0]
    Minv, m = np.linalg.inv(M), len(M)
    zero = np.zeros((m, m))
    A = [
        np.block([[zero, np.eye(m) if i == 0 else zero], [-Minv @ k, -Minv @ d]])
        for i, (d, k) in enumerate(zip(poly(D2), poly(K2)))
    ]
    f2 = np.concatenate([solver.force[0].numpy(), -1j * solver.force[0].numpy()])
    w0, al, T = rpm_from * math.pi / 30, accel * math.pi / 30, (rpm_to - rpm_from) / accel

    def jac(t, z):
        w = w0 + al * t
        return A[0] + w * A[1] + w * w * A[2]

    def rhs(t, z):
        w = w0 + al * t
        out = jac(t, z) @ z
        out[m:] += Minv @ (f2 * (w * w - 1j * al) * np.exp(1j * (w0 * t + 0.5 * al * t * t))).real
        return out

    d, k = poly(D2), poly(K2)
    q0 = np.linalg.solve(
        k[0] + w0 * k[1] + w0**2 * k[2] - w0**2 * M + 1j * w0 * (d[0] + w0 * d[1] + w0**2 * d[2]),
        f2 * (w0**2 - 1j * al),
    )
    sol = solve_ivp(
        rhs,
        (0, T),
        np.concatenate([q0.real, (1j * w0 * q0).real]),
        "Radau",
        jac=jac,
        rtol=1e-6,
        atol=1e-12,
        dense_output=True,
    )
    t = np.linspace(0, T, n_steps + 1)
    z = sol.sol(t)
    S = solver.stations[0].real.numpy()
    r2 = ((S.T @ z[:ns]) ** 2 + (S.T @ z[n : n + ns]) ** 2)[0]
    k = int(r2.argmax())
    left, mid, right = r2[k - 1 : k + 2]  # the parabola through the largest sample and its neighbours
    a, b = (left + right - 2 * mid) / 2, (right - left) / 2
    x = -b / (2 * a)
    return math.sqrt(mid + b * x + a * x * x), (w0 + al * (t[k] + x * (t[1] - t[0]))) * 30 / math.pi


def test_attenuation_and_shift_of_the_peak_against_solve_ivp_of_the_full_system():
    """Run-ups at 8000 and 20000 rpm/s and a coast-down at -20000 rpm/s (steps_per_revolution=128)
    against Radau on the full system: the peak within 5e-4 in amplitude and speed (measured
    1.0-2.6e-4; the midpoint rule's h^2: 4-10e-4 at 64 steps per revolution), the attenuation 1 - A / A_steady
    (8.7 %, 19.6 %, 31 %) and the shift from the steady peak's speed (+402, +737, -615 rpm)
    within 1 % of themselves."""
    rotor = small_rotor()
    peak = _steady_peak(rotor)
    cases = [(3000, 5000, 8000.0), (3000, 5000, 20000.0), (5000, 3000, -20000.0)]
    for rpm_from, rpm_to, accel in cases:
        run = tr.run_up(
            rotor, UNBALANCE, rpm_from, rpm_to, accel, stations=[0.5], steps_per_revolution=128, steady=False
        )
        (trace,) = run.runs
        amp, rpm = float(trace.peak_amplitude_m[0, 0]), float(trace.peak_rpm[0, 0])
        ref_amp, ref_rpm = _full_reference(rotor, rpm_from, rpm_to, accel, trace.n_steps)
        assert amp == pytest.approx(ref_amp, rel=5e-4), (accel, amp, ref_amp)
        assert rpm == pytest.approx(ref_rpm, rel=5e-4), (accel, rpm, ref_rpm)
        attenuation, ref_attenuation = 1 - amp / peak.amplitude_m, 1 - ref_amp / peak.amplitude_m
        assert attenuation == pytest.approx(ref_attenuation, rel=0.01), (accel, attenuation, ref_attenuation)
        assert rpm - peak.rpm == pytest.approx(ref_rpm - peak.rpm, rel=0.01), (accel, rpm, ref_rpm)
        assert ref_attenuation > 0.05  # the acceleration visibly lowers the peak...
        assert (ref_rpm - peak.rpm) * accel > 0  # ...and moves it the way the speed goes


def _history(model, schedule):
    states = []
    integrate(model, schedule, lambda first, z: states.append(z.clone()))
    return torch.cat(states)[:, 0]  # (n + 1, 2r), member 0


def test_energy_balance_of_an_undamped_rotor():
    """No damping: the energy E = 1/2 q'^T M2 q' + 1/2 q^T K2(Omega) q (on the modal basis,
    1/2 |eta'|^2 + 1/2 eta^T K eta) gains what the unbalance force and the speed-dependent
    stiffness put in, E(T) - E(0) = int (F . q' + alpha/2 q^T dK2/dOmega q) dt (the gyroscopic D is
    skew and does no work): to 1e-5 of the gain, the power integrated by the trapezoidal rule over
    the steps (measured 1.3e-6; 2e-5 at a quarter of the steps: both rules' h^2); and the midpoint
    rule's own discrete balance, E with K at the step's midpoint, E(n+1) - E(n) = h b . (v_n +
    v_n+1) / 2, to 1e-10 of the energy (measured 5e-15)."""
    rotor = small_rotor(c=0.0)
    system = discretise(with_load_knots(as_batch(rotor), [UNBALANCE]))
    solver = ResponseSolver(system, [UNBALANCE], [0.5])
    w = lambda rpm: rpm * math.pi / 30  # noqa: E731
    model = modal_model(system, solver.force, solver.stations.real, (w(3000), w(5000)), 250.0, None, 5)
    D, K = model.matrices(torch.tensor([w(3500.0)], dtype=torch.float64))
    assert torch.allclose(D[0, 0], -D[0, 0].T, atol=1e-12 * float(K[0, 0].abs().max()) ** 0.5)
    assert torch.allclose(K[0, 0], K[0, 0].T, rtol=0, atol=1e-12 * float(K[0, 0].abs().max()))
    schedule = Schedule(w(3000), w(8000.0), 0.25, 32000)  # 1500 steps per revolution at 5000 rpm
    z = _history(model, schedule)
    r, h = model.size, schedule.h
    eta, v = z[:, :r], z[:, r:]
    t = torch.arange(schedule.n_steps + 1, dtype=torch.float64) * h
    Ks, _ = model.matrices(schedule.omega(t))[1], None
    Ks = Ks[0]  # (n + 1, r, r)
    energy = 0.5 * (v * v).sum(-1) + 0.5 * torch.einsum("ni,nij,nj->n", eta, Ks, eta)
    om = schedule.omega(t)
    b = (model.force[0] * ((om**2 - 1j * schedule.alpha) * torch.exp(1j * schedule.angle(t)))[:, None]).real
    dK = (model.matrices(om + 1e-3)[1][0] - model.matrices(om - 1e-3)[1][0]) / 2e-3  # exact: K is quadratic in Omega
    power = (b * v).sum(-1) + 0.5 * schedule.alpha * torch.einsum("ni,nij,nj->n", eta, dK, eta)
    work = float(torch.trapezoid(power, dx=h))
    gain = float(energy[-1] - energy[0])
    assert abs(gain) > 10 * abs(float(energy[0]))  # the passage through the critical stores energy
    assert gain == pytest.approx(work, rel=1e-5), (gain, work)
    # the discrete balance, K and b at each step's midpoint
    tm = t[:-1] + h / 2
    Km = model.matrices(schedule.omega(tm))[1][0]
    bm = (
        model.force[0] * ((schedule.omega(tm) ** 2 - 1j * schedule.alpha) * torch.exp(1j * schedule.angle(tm)))[:, None]
    ).real
    e1 = 0.5 * (v[1:] * v[1:]).sum(-1) + 0.5 * torch.einsum("ni,nij,nj->n", eta[1:], Km, eta[1:])
    e0 = 0.5 * (v[:-1] * v[:-1]).sum(-1) + 0.5 * torch.einsum("ni,nij,nj->n", eta[:-1], Km, eta[:-1])
    step_work = h * (bm * (v[1:] + v[:-1]) / 2).sum(-1)
    assert float((e1 - e0 - step_work).abs().max()) < 1e-10 * float(energy.abs().max())


def test_the_torch_loop_equals_the_numpy_loop():
    """The sequential loop runs in numpy on the CPU and in torch elsewhere (a GPU): both give the
    same states (1e-12) for the same step matrices, here a chunk of a real run."""
    system = discretise(with_load_knots(as_batch([small_rotor(), small_rotor(c=2e4)]), [UNBALANCE]))
    solver = ResponseSolver(system, [UNBALANCE], [0.5])
    model = modal_model(system, solver.force, solver.stations.real, (300.0, 600.0), 300.0, None, 5)
    schedule = Schedule(300.0, 2000.0, 0.15, 300)
    chunks = []
    integrate(model, schedule, lambda first, z: chunks.append(z.clone()))
    z0 = chunks[0][0]
    r, h = model.size, schedule.h
    tm = (torch.arange(10, dtype=torch.float64) + 0.5) * h
    D, K = (X.transpose(0, 1) for X in model.matrices(schedule.omega(tm)))  # (s, B, r, r)
    eye = torch.eye(r, dtype=torch.float64)
    G = eye + h / 2 * D + h * h / 4 * K
    b = (model.force * ((schedule.omega(tm) ** 2 - 2000j) * torch.exp(1j * schedule.angle(tm)))[:, None, None]).real
    Gi = torch.linalg.inv(G)
    W, g = torch.cat([-h * K, 2 * eye - G], -1), h * (Gi @ b[..., None])
    a, c = (recur(W, Gi, g, z0[..., None], h, in_numpy=flag)[..., 0] for flag in (True, False))
    torch.testing.assert_close(a, c, rtol=1e-12, atol=1e-12 * float(a.abs().max()))
    torch.testing.assert_close(a, chunks[1][:10], rtol=1e-12, atol=1e-12 * float(a.abs().max()))


def test_the_reduced_matrices_interpolate_the_speed_dependence_exactly():
    """Without tabulated bearings D2 is linear and K2 quadratic in Omega (checked on the full form
    to 1e-12), so the piecewise-quadratic interpolation on 5 nodes gives P^T D2 P and P^T K2 P at
    any speed of the run to 1e-10 (of their size); and the basis is M2-orthonormal (1e-10)."""
    system = discretise(with_load_knots(as_batch(small_rotor()), [UNBALANCE]))
    solver = ResponseSolver(system, [UNBALANCE], [0.5])
    lo, hi = 100.0, 600.0
    model = modal_model(system, solver.force, solver.stations.real, (lo, hi), 300.0, None, 5)
    om = torch.tensor([lo, 123.4, 345.6, 432.1, hi], dtype=torch.float64)
    M2, D2, K2 = stationary_real_form(system, om)
    three = stationary_real_form(system, torch.tensor([0.0, 300.0, 600.0], dtype=torch.float64))
    u = om[:, None, None] / 300.0
    for X, (x0, x1, x2) in ((D2, three[1][0]), (K2, three[2][0])):  # a quadratic through three speeds gives the rest
        quad = x0 + u * (-1.5 * x0 + 2 * x1 - 0.5 * x2) + u**2 * (0.5 * x0 - x1 + 0.5 * x2)
        assert float((quad - X[0]).abs().max()) < 1e-12 * float(X.abs().max())
    P = model.P
    eye = torch.eye(model.size, dtype=torch.float64)
    assert float((P[0].T @ M2[0, 0] @ P[0] - eye).abs().max()) < 1e-10
    D, K = model.matrices(om)
    for mine, full in ((D, D2), (K, K2)):
        exact = torch.einsum("bir,bsij,bjq->bsrq", P, full, P)
        assert float((mine - exact).abs().max()) < 1e-10 * float(exact.abs().max())


def test_a_slow_run_up_on_anisotropic_bearings_tends_to_the_steady_peak():
    """k_yy = 1.5 k_xx: the orbit an ellipse (its x and y criticals merge in one broad peak on
    this flexible shaft, at 4173 rpm, AF 14).  At 200 rpm/s the run's
    largest radius against the steady response's largest major semi-axis: within 1 % in amplitude
    and speed (measured -0.67 % and +0.67 %; -0.11 % and +0.12 % at 50 rpm/s)."""
    rotor = small_rotor(k_yy=1.5e7)
    resp = tr.unbalance_response(rotor, UNBALANCE, np.linspace(3000, 6000, 31), stations=[0.5]).refined()
    top = max(resp.peaks(), key=lambda pk: pk.amplitude_m)
    assert np.abs(resp.backward).max() > 0.05 * np.abs(resp.response).max()  # an ellipse, not a circle
    run = tr.run_up(rotor, UNBALANCE, 3400, 5600, 200, stations=[0.5], steady=False)
    assert run.peak_amplitude_m[0, 0, 0] == pytest.approx(top.amplitude_m, rel=0.01)
    assert run.peak_rpm[0, 0, 0] == pytest.approx(top.rpm, rel=0.01)


def test_the_interpolation_converges_for_a_tabulated_bearing():
    """Bearings tabulated against speed (PCHIP): the reduced matrices between the nodes come
    closer to the exact projection as the nodes are refined (9 -> 33: more than 10x; 33 nodes
    within 1e-3 of the largest entry)."""
    rotor = small_rotor().with_values(
        {"bearings[*].k": (1e7, 1.6e7, 1.2e7), "bearings[*].rpm": (1000.0, 4000.0, 7000.0)}
    )
    system = discretise(with_load_knots(as_batch(rotor), [UNBALANCE]))
    solver = ResponseSolver(system, [UNBALANCE], [0.5])
    span = (1000 * math.pi / 30, 7000 * math.pi / 30)
    errors = []
    for nodes in (9, 33):
        model = modal_model(system, solver.force, solver.stations.real, span, 400.0, None, nodes)
        mid = (model.nodes[:-1] + model.nodes[1:]) / 2
        _, D2, K2 = stationary_real_form(system, mid)
        err = 0.0
        for mine, full in zip(model.matrices(mid), (D2, K2)):
            exact = torch.einsum("bir,bsij,bjq->bsrq", model.P, full, model.P)
            err = max(err, float((mine - exact).abs().max() / exact.abs().max()))
        errors.append(err)
    assert errors[1] < errors[0] / 10 and errors[1] < 1e-3, errors


def test_a_batch_of_rotors_equals_each_rotor_alone():
    """Two rotors of one layout (bearing stiffness 1e7 and 2e7 N/m) in one batch: each run's peak
    equals that rotor's alone to 1e-6 (the batch's common basis size is the larger member's)."""
    a, b = small_rotor(), small_rotor().with_values({"bearings[*].k": 2e7})
    both = tr.run_up([a, b], UNBALANCE, 3000, 6000, 20000, stations=[0.5, 0.0], steady=False)
    for i, rotor in enumerate((a, b)):
        alone = tr.run_up(rotor, UNBALANCE, 3000, 6000, 20000, stations=[0.5, 0.0], steady=False)
        np.testing.assert_allclose(both.peak_amplitude_m[:, i], alone.peak_amplitude_m[:, 0], rtol=1e-6)
        np.testing.assert_allclose(both.peak_rpm[:, i], alone.peak_rpm[:, 0], rtol=1e-6)
    assert both.peak_rpm[0, 1, 0] > both.peak_rpm[0, 0, 0] * 1.05  # the stiffer rotor's critical is higher


def test_a_rotor_with_a_growing_mode_is_warned_of():
    """Cross-coupled stiffness of 5e6 N/m at each bearing makes a mode grow from rest on (tr.campbell
    says so too): the run warns, naming the speeds; the same rotor without it does not."""
    with pytest.warns(UserWarning, match=r"rotor 0 \(small\) has a growing mode at 3000 rpm to 3500 rpm"):
        tr.run_up(small_rotor(k_cross=5e6), UNBALANCE, 3000, 3500, 20000, stations=[0.5], steady=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tr.run_up(small_rotor(), UNBALANCE, 3000, 3500, 20000, stations=[0.5], steady=False)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(acceleration_rpm_per_s=0.0), r"acceleration_rpm_per_s = 0\.0: must be finite and nonzero"),
        (dict(acceleration_rpm_per_s=[100.0, float("nan")]), r"acceleration_rpm_per_s = nan"),
        (dict(acceleration_rpm_per_s=-100.0), r"acceleration_rpm_per_s = -100\.0: a run-up needs a positive"),
        (dict(rpm_from=5000.0, acceleration_rpm_per_s=100.0), r"a coast-down needs a negative"),
        (dict(rpm_from=-10.0), r"rpm_from = \[-10\.0\]: speeds must not be negative"),
        (dict(rpm_to=float("inf")), r"rpm_to = \[inf\]: speeds must be finite"),
        (dict(rpm_from=float("nan")), r"rpm_from = \[nan\]: NaN"),
        (dict(rpm_from=4000.0), r"rpm_from = 4000\.0, rpm_to = 4000\.0: must differ"),
        (dict(stations=[2.0]), r"station x = 2\.0 m: off the shaft"),
        (dict(speed_nodes=4), r"speed_nodes = 4: must be odd"),
        (dict(cutoff_hz=0.0), r"cutoff_hz = 0\.0: must be finite and > 0"),
        (dict(n_modes=0), r"n_modes = 0: must be an integer >= 1"),
        (dict(unbalances=[]), r"give one or more torchrotor\.Unbalance"),
    ],
)
def test_bad_input_is_refused_by_name(kwargs, message):
    args = dict(unbalances=UNBALANCE, rpm_from=3000.0, rpm_to=4000.0, acceleration_rpm_per_s=100.0) | kwargs
    with pytest.raises(ValueError, match=message):
        tr.run_up(small_rotor(), **args)


def test_progress_figure_csv_and_inputs_of_any_real_type(tmp_path, capsys):
    """progress=True reports the steps (plain lines where stderr is not a terminal); numpy and
    torch numbers are accepted; the figure and the peaks' CSV are written; samples one per revolution."""
    run = tr.run_up(
        small_rotor(), UNBALANCE, np.float32(3000), torch.tensor(5000), np.array([20000, 40000]), progress=True
    )
    err = capsys.readouterr().err
    total = sum(r.n_steps for r in run.runs)
    assert f"run-up: {total}/{total} steps" in err
    assert run.acceleration_rpm_per_s.tolist() == [20000.0, 40000.0]
    assert run.peak_amplitude_m.shape == (2, 1, 3)  # (accelerations, rotors, stations: the disk and two bearings)
    trace = run.runs[0]
    assert trace.revolutions_per_sample == 1 and len(trace.rpm) == int((5000**2 - 3000**2) / (2 * 20000) / 60)
    assert np.all(np.diff(trace.rpm) > 0) and trace.amplitude_m.shape == trace.v_m.shape == (1, len(trace.rpm), 3)
    # v, w at each passage of the mark lie within the envelope of the revolutions on either side of it
    around = np.maximum(trace.amplitude_m[:, :-1], trace.amplitude_m[:, 1:])
    assert np.all(np.hypot(trace.v_m, trace.w_m)[:, :-1] <= around * (1 + 1e-9))
    run.plot(tmp_path / "run_up.png")
    run.write_csv(tmp_path / "peaks.csv")
    assert (tmp_path / "run_up.png").stat().st_size > 10_000
    assert (tmp_path / "peaks.csv").read_text().count("\n") == 7  # header + 2 accelerations x 3 stations


def test_the_runup_command(tmp_path):
    """`torchrotor runup` prints the peaks against the acceleration and writes them, the figure, and JSON."""
    path = tmp_path / "small.toml"
    small_rotor().to_toml(path)
    argv = ["runup", str(path), "--unbalance", "x=0.3,me=1e-4", "--speeds", "3000:5000", "--accel", "20000,40000"]
    argv += ["--stations", "0.5", "--json", "--out", str(tmp_path / "out"), "--no-progress"]
    script = Path(sys.executable).parent / "torchrotor"
    out = subprocess.run([str(script), *argv], capture_output=True, text=True, check=True)
    data = json.loads(out.stdout)
    assert [p["acceleration_rpm_per_s"] for p in data["peaks"]] == [20000.0, 40000.0]
    assert data["peaks"][0]["amplitude_m"] > data["peaks"][1]["amplitude_m"]  # faster: lower
    assert (tmp_path / "out" / "run_up.png").exists() and (tmp_path / "out" / "peaks.csv").exists()
