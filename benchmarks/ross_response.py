"""torchrotor's unbalance response and undamped critical speed map against ROSS's, on the same rigid-disk rotor.

    .venv-ross/bin/python benchmarks/ross_response.py [--element 0.25] [--speeds 361] [--refine 10]

ROSS (ross-rotordynamics 2.3.0) is not a dependency of torchrotor; `bash scripts/setup_ross.sh`
installs it beside torchrotor in its own environment, .venv-ross:

    bash scripts/setup_ross.sh
    .venv-ross/bin/python benchmarks/ross_response.py

Without ROSS (e.g. in torchrotor's own venv) it says so and exits 0.  The rotor is the paper's
(data/turbine_generator.toml) with rigid disks, built in ROSS by benchmarks/ross_compare.py
(`ross_rotor`: Timoshenko elements of at most `--element` m, nodes at every disk and bearing,
isotropic bearings with the file's k and c).  Compared:

(a) the steady response to one unbalance (`--me` kg m, phase 0) at disk `--disk`, at every disk
    and bearing, over `--speeds` speeds from 0 to `--rpm-max`: torchrotor's
    `unbalance_response` phasor (forward circular orbit) against ROSS's
    `run_unbalance_response` x phasor (its y phasor is -j x for these isotropic bearings, which
    is checked).  Over the sweep, the largest relative difference of the amplitude (and of the
    phasor) where ROSS's amplitude exceeds `--floor` of that station's largest.  At each peak
    torchrotor's `resp.peaks()` (refined by re-solving, half-power points by root-finding) is
    met by ROSS's own peak: ROSS is re-run at `--refine` sub-steps of the sweep's step across two
    steps either side of every local maximum of its sweep, a cubic spline of its amplitude on
    the sweep and those speeds gives the peak N_c and the half-power speeds N_1 < N_c < N_2
    (the nearest crossings of 1/sqrt(2) of the peak), and AF = N_c / (N_2 - N_1), torchrotor's
    definition.  The same spline on torchrotor's amplitudes at those speeds is printed beside
    it ("fine"): its distance from peaks() is the spline's own error, not the models'.
(b) the 4 lowest critical speeds at `--stiffness` N/m (log10 start, stop, count; every bearing
    at each, undamped): ROSS `run_ucs` against `tr.critical_speed_map`.  ROSS's default
    (synchronous=False) is the natural frequencies at rest, torchrotor's gyroscopic=False;
    ROSS's synchronous=True (forward whirl at the spin, after Rouch) is torchrotor's default,
    gyroscopic=True.  Both pairings are printed, and the cross pairing's size for scale.
(c) wall time, one run each after a small warm-up of each side.
(d) "[anisotropic]": the same unbalance with every bearing's k_yy = `--kyy-ratio` x its k_xx
    (ROSS's BearingElement with kyy; torchrotor's stationary real form): both phasors x and y
    and the major semi-axis of the elliptical orbit over the sweep.  Not its peaks: their
    half-power bands are finer than the sweep, and a refined ROSS re-run as in (a) does not fit
    24 GB beside the first (ROSS caches every response it solves on its model).
What the differences come from ("[mesh]"): ROSS again with elements of half the size, and the
Richardson extrapolation of the two (its elements converge like h^2), at the unbalanced disk's
peaks and the sweep's worst speed, and on the map's three stiffest values.  "[phase]": an
unbalance at 90 deg turns both sides' phasors by +j (ROSS's unbalance_phase is in rad).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def ross_phasors(model, node_index: list[int], disk_node: int, me: float, rpm: np.ndarray):
    """ROSS's x and y phasors (S, P) at the nodes, for `me` at `disk_node`, phase 0."""
    r = model.run_unbalance_response(disk_node, me, 0.0, rpm * np.pi / 30)
    n = model.number_dof
    return r, r.forced_resp[[n * i for i in node_index]].T, r.forced_resp[[n * i + 1 for i in node_index]].T


def windows(amp: np.ndarray, rpm: np.ndarray, refine: int) -> tuple[np.ndarray, list[tuple[float, float]]]:
    """Speeds to add to the sweep: `refine` sub-steps across two steps either side of every local
    maximum of every station's amplitude on the sweep (overlapping windows merged)."""
    spans = []
    for a in amp.T:
        for s in range(1, len(rpm) - 1):
            if a[s - 1] < a[s] >= a[s + 1]:
                spans.append((max(s - 2, 0), min(s + 2, len(rpm) - 1)))
    merged: list[list[int]] = []
    for lo, hi in sorted(spans):
        if merged and lo <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    extra = [np.linspace(rpm[lo], rpm[hi], refine * (hi - lo) + 1)[1:-1] for lo, hi in merged]
    extra = np.setdiff1d(np.concatenate(extra), rpm) if extra else np.zeros(0)
    return extra, [(float(rpm[lo]), float(rpm[hi])) for lo, hi in merged]


def spline_peak(rpm: np.ndarray, amp: np.ndarray, near: float):
    """The local maximum of a cubic spline of amp(rpm) nearest `near`, and its half-power AF."""
    from scipy.interpolate import CubicSpline

    cs = CubicSpline(rpm, amp)
    d = cs.derivative()
    cand = [float(x) for x in d.roots(extrapolate=False) if cs(x, 2) < 0]
    if not cand:
        return np.nan, np.nan, np.nan
    nc = min(cand, key=lambda x: abs(x - near))
    top = float(cs(nc))
    roots = np.asarray(cs.solve(top / np.sqrt(2), extrapolate=False))
    below, above = roots[roots < nc], roots[roots > nc]
    n1 = below.max() if below.size else np.nan
    n2 = above.min() if above.size else np.nan
    return nc, top, nc / (n2 - n1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--element", type=float, default=0.25, help="ROSS's largest shaft element, m")
    ap.add_argument("--speeds", type=int, default=361, help="speeds of the sweep")
    ap.add_argument("--rpm-max", type=float, default=3600.0)
    ap.add_argument("--refine", type=int, default=10, help="sub-steps of the sweep's step around each peak")
    ap.add_argument("--disk", type=int, default=1, help="the unbalanced disk, 0-based")
    ap.add_argument("--me", type=float, default=0.01, help="unbalance m e, kg m")
    ap.add_argument("--floor", type=float, default=1e-2, help="amplitudes compared: above this x the station's max")
    ap.add_argument("--stiffness", type=float, nargs=3, default=(7, 11, 9), help="log10 start, stop and count, N/m")
    ap.add_argument("--kyy-ratio", type=float, default=1.5, help="(d): every bearing's k_yy / k_xx (1: skip (d))")
    args = ap.parse_args()
    try:
        import ross
    except ImportError:
        print("ROSS is not installed here: see this script's docstring for how to install it beside torchrotor")
        return
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import torch
    from ross_compare import paper_rotor_rigid_disks, ross_rotor

    import torchrotor as tr

    rotor = paper_rotor_rigid_disks()
    model = ross_rotor(rotor, args.element)
    nodes = np.asarray(model.nodes_pos)
    names = [f"disk {i}" for i in range(len(rotor.disks))] + [f"bearing {i}" for i in range(len(rotor.bearings))]
    xs = [float(d.position) for d in rotor.disks] + [float(b.position) for b in rotor.bearings]
    node_index = [int(np.argmin(np.abs(nodes - x))) for x in xs]
    assert np.allclose(nodes[node_index], xs), "ROSS has a node at every disk and bearing"
    disk_node = node_index[args.disk]
    unbalance = tr.Unbalance(args.me, disk=args.disk)
    rpm = np.linspace(0.0, args.rpm_max, args.speeds)

    def phasor(speeds: np.ndarray) -> np.ndarray:
        """torchrotor's (S, P) phasor of the forward orbit at other speeds (a fresh solve)."""
        return tr.unbalance_response(rotor, unbalance, speeds, stations=xs).response[0]

    print(
        f"torch {torch.__version__}, ROSS {ross.__version__}, {torch.get_num_threads()} thread(s); ROSS {model.ndof}"
        f" DOF ({len(model.shaft_elements)} elements of <= {args.element} m); unbalance {args.me} kg m at disk"
        f" {args.disk} (x = {xs[args.disk]} m), {args.speeds} speeds 0-{args.rpm_max:g} rpm"
    )

    # --- (a) unbalance response ---
    ross_phasors(model, node_index, disk_node, args.me, np.array([500.0, 600.0]))  # warm-ups
    tr.unbalance_response(rotor, unbalance, [500.0, 600.0], stations=xs)
    (r_ross, X, Y), t_ross = timed(lambda: ross_phasors(model, node_index, disk_node, args.me, rpm))
    resp, t_tr = timed(lambda: tr.unbalance_response(rotor, unbalance, rpm, stations=xs))
    peaks, t_peaks = timed(resp.peaks)
    Z = resp.response[0]
    a_ross, a_tr = np.abs(X), np.abs(Z)
    live = a_ross > args.floor * a_ross.max(axis=0)
    rel_amp = np.where(live, np.abs(a_tr / np.where(live, a_ross, 1) - 1), 0)
    rel_z = np.where(live, np.abs(Z / np.where(live, X, 1) - 1), 0)
    dphase = np.where(live, np.degrees(np.abs(np.angle(Z / np.where(live, X, 1)))), 0)
    s, p = np.unravel_index(rel_amp.argmax(), rel_amp.shape)
    ok = a_ross[1:] > 0
    yx = np.abs(Y[1:][ok] / (-1j * X[1:][ok]) - 1).max()
    # ROSS's probe phase (a lag in [0, 360)) against torchrotor's phase_lag_deg, at the unbalanced disk
    ross_lag = r_ross.data_phase(probe=[ross.Probe(disk_node, 0.0, tag="p")], phase_units="deg")["p"].to_numpy()
    tr_lag = np.mod(resp.phase_lag_deg[0, :, args.disk], 360)
    lag_diff = np.abs((ross_lag - tr_lag + 180) % 360 - 180)[live[:, args.disk]].max()
    del r_ross  # ROSS's full response at every speed: GBs (and (d) makes another)
    print(f"[response] sweep: ROSS {t_ross:.2f} s, torchrotor {t_tr:.3f} s (+ peaks() {t_peaks:.2f} s)")
    print(
        f"   amplitude, max rel. difference where > {args.floor:g} x the station's max: {rel_amp.max():.2e}"
        f" ({names[p]}, {rpm[s]:g} rpm); phasor {rel_z.max():.2e}, phase {dphase.max():.3f} deg;"
        f" ROSS |y / (-j x) - 1| <= {yx:.1e}; ROSS probe phase - torchrotor phase_lag_deg {lag_diff:.3f} deg"
    )

    extra, spans = windows(a_ross, rpm, args.refine)
    (_, Xe, _), t_fine = timed(lambda: ross_phasors(model, node_index, disk_node, args.me, extra))
    order = np.argsort(np.r_[rpm, extra])
    grid = np.r_[rpm, extra][order]
    fine_ross = np.abs(np.r_[X, Xe])[order]
    fine_tr = np.abs(phasor(grid))
    print(
        f"   peaks: ROSS re-run on {extra.size} more speeds ({args.refine} sub-steps) across"
        f" {', '.join(f'{lo:g}-{hi:g}' for lo, hi in spans)} rpm: {t_fine:.1f} s"
    )
    print(
        f"   {'station':>9} {'Nc torchrotor':>13} {'ROSS':>9} {'rel':>8}  {'amp torchrotor':>14} {'ROSS':>10}"
        f" {'rel':>8}  {'AF peaks()':>10} {'fine':>6} {'ROSS fine':>9} {'rel':>8}"
    )
    worst = {"rpm": 0.0, "amp": 0.0, "af": 0.0}
    for pk in peaks:
        p = resp.station_names.index(pk.station)
        nc, top, af = spline_peak(grid, fine_ross[:, p], pk.rpm)
        _, _, af_tr_fine = spline_peak(grid, fine_tr[:, p], pk.rpm)
        d_rpm, d_amp, d_af = pk.rpm / nc - 1, pk.amplitude_m / top - 1, pk.amplification_factor / af - 1
        worst["rpm"], worst["amp"] = max(worst["rpm"], abs(d_rpm)), max(worst["amp"], abs(d_amp))
        if np.isfinite(d_af):
            worst["af"] = max(worst["af"], abs(d_af))
        print(
            f"   {names[p]:>9} {pk.rpm:13.2f} {nc:9.2f} {d_rpm:8.1e}  {pk.amplitude_m:14.4e} {top:10.4e} {d_amp:8.1e}"
            f"  {pk.amplification_factor:10.2f} {af_tr_fine:6.2f} {af:9.2f} {d_af:8.1e}"
        )
    print(
        f"   worst over the peaks: N_c {worst['rpm']:.1e}, amplitude {worst['amp']:.1e},"
        f" AF {worst['af']:.1e} (peaks with both half-power points in the sweep)"
    )

    # what the differences come from: ROSS's mesh (its elements converge like h^2)
    unb_name = resp.station_names[args.disk]
    check = np.unique(np.r_[rpm[s], [pk.rpm for pk in peaks if pk.station == unb_name]])
    half = ross_rotor(rotor, args.element / 2)
    half_nodes = np.asarray(half.nodes_pos)
    half_index = [int(np.argmin(np.abs(half_nodes - x))) for x in xs]
    X_c = ross_phasors(model, node_index, disk_node, args.me, check)[1]
    a_c = np.abs(X_c)
    (_, Xh, _), t_half = timed(lambda: ross_phasors(half, half_index, half_index[args.disk], args.me, check))
    a_h = np.abs(Xh)
    a_t = np.abs(phasor(check))
    rel = {name: np.abs(a_t / a - 1).max() for name, a in (("c", a_c), ("h", a_h), ("r", a_h + (a_h - a_c) / 3))}
    print(
        f"[mesh] at {', '.join(f'{r:.1f}' for r in check)} rpm, every station, torchrotor's amplitude against ROSS's"
        f" with elements of {args.element:g} m: {rel['c']:.1e}, {args.element / 2:g} m ({half.ndof} DOF,"
        f" {t_half:.1f} s): {rel['h']:.1e}, the two extrapolated (h^2, Richardson): {rel['r']:.1e}"
    )

    # the unbalance's angle: ROSS's unbalance_phase (rad) and torchrotor's phase_deg turn the response alike
    r90 = model.run_unbalance_response(disk_node, args.me, np.pi / 2, check * np.pi / 30)
    X90 = r90.forced_resp[[model.number_dof * i for i in node_index]].T
    Z90 = tr.unbalance_response(rotor, tr.Unbalance(args.me, 90.0, disk=args.disk), check, stations=xs).response[0]
    del r90
    print(
        f"[phase] unbalance at 90 deg over at 0: ROSS |x90 / x0 - j| <= {np.abs(X90 / X_c - 1j).max():.0e},"
        f" torchrotor {np.abs(Z90 / phasor(check) - 1j).max():.0e}"
    )

    # --- (b) undamped critical speed map ---
    lo, hi, num = args.stiffness
    k = np.logspace(lo, hi, int(num))
    print(f"[UCS] 4 lowest critical speeds, every bearing at {k[0]:.0e}..{k[-1]:.0e} N/m ({int(num)} values), rpm")
    tr.critical_speed_map(rotor, stiffness=k[:2], n_modes=4)  # warm-up
    maps, times = {}, {}
    for sync in (False, True):
        u, times["ross", sync] = timed(lambda: model.run_ucs(stiffness_range=(lo, hi), num=int(num), synchronous=sync))
        assert np.allclose(u.stiffness_log, k)
        maps["ross", sync] = u.wn.T * 30 / np.pi  # rad/s -> rpm, (K, 4)
        m, times["tr", sync] = timed(lambda: tr.critical_speed_map(rotor, stiffness=k, n_modes=4, gyroscopic=sync))
        maps["tr", sync] = m.critical_rpm
    print(f"   {'k, N/m':>8} " + " ".join(f"{'mode ' + str(i + 1) + ' tr/ROSS':>22}" for i in range(4)))
    for sync, label in ((True, "synchronous=True vs gyroscopic=True"), (False, "at rest vs gyroscopic=False")):
        print(f"   ROSS {label}: ROSS {times['ross', sync]:.1f} s, torchrotor {times['tr', sync]:.3f} s")
        for i, kk in enumerate(k):
            cells = " ".join(f"{a:10.2f} /{b:10.2f}" for a, b in zip(maps["tr", sync][i], maps["ross", sync][i]))
            print(f"   {kk:8.1e} {cells}")
        rel = np.abs(maps["tr", sync] / maps["ross", sync] - 1)
        print(f"   max rel. difference {rel.max():.1e}")
    # the map's differences: ROSS's mesh again, at the three stiffest values (where they are largest)
    u, t_half = timed(lambda: half.run_ucs(stiffness_range=(np.log10(k[-3]), hi), num=3, synchronous=True))
    assert np.allclose(u.stiffness_log, k[-3:])
    c, h, t = maps["ross", True][-3:], u.wn.T * 30 / np.pi, maps["tr", True][-3:]
    rel = {name: np.abs(t / a - 1).max() for name, a in (("c", c), ("h", h), ("r", h + (h - c) / 3))}
    print(
        f"   [mesh] synchronous, {k[-3]:.1e}..{k[-1]:.1e} N/m: elements of {args.element:g} m {rel['c']:.1e},"
        f" {args.element / 2:g} m ({t_half:.1f} s) {rel['h']:.1e}, extrapolated (h^2, Richardson) {rel['r']:.1e}"
    )
    cross = np.abs(maps["tr", True] / maps["ross", False] - 1).max()
    print(f"   (the other pairing, gyroscopic=True vs ROSS's default at rest, differs by up to {cross:.1e})")
    if args.kyy_ratio != 1.0:
        anisotropic(args, rotor, unbalance, rpm, xs, names)


def major_semi_axis(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The ellipse's major semi-axis from the x and y phasors: |f| + |g|, f, g its circles."""
    return (np.abs(x + 1j * y) + np.abs(x.conj() + 1j * y.conj())) / 2


def anisotropic(args, rotor, unbalance, rpm: np.ndarray, xs: list[float], names: list[str]) -> None:
    """(d): the response on bearings with k_yy = kyy_ratio x k_xx, both sides, over the sweep."""
    import dataclasses

    from ross_compare import ross_rotor

    import torchrotor as tr

    aniso = rotor.replace(bearings=tuple(dataclasses.replace(b, k_yy=args.kyy_ratio * b.k) for b in rotor.bearings))
    model = ross_rotor(aniso, args.element)
    nodes = np.asarray(model.nodes_pos)
    node_index = [int(np.argmin(np.abs(nodes - x))) for x in xs]
    (r, X, Y), t_ross = timed(lambda: ross_phasors(model, node_index, node_index[args.disk], args.me, rpm))
    del r
    resp, t_tr = timed(lambda: tr.unbalance_response(aniso, unbalance, rpm, stations=xs))
    V, W = resp.xy[0, ..., 0], resp.xy[0, ..., 1]
    a_ross, a_tr = major_semi_axis(X, Y), resp.amplitude_m[0]

    def rel(mine: np.ndarray, ross: np.ndarray) -> float:
        """The largest |mine / ross - 1| where |ross| > floor x its station's largest."""
        live = np.abs(ross) > args.floor * np.abs(ross).max(axis=0)
        return float(np.where(live, np.abs(mine / np.where(live, ross, 1) - 1), 0).max())

    print(
        f"[anisotropic] every bearing k_yy = {args.kyy_ratio:g} k_xx; sweep: ROSS {t_ross:.1f} s, torchrotor"
        f" {t_tr:.3f} s; where each is > {args.floor:g} x the station's max: major semi-axis"
        f" {rel(a_tr, a_ross):.2e}, x phasor {rel(V, X):.2e}, y phasor {rel(W, Y):.2e}"
    )


if __name__ == "__main__":
    main()
