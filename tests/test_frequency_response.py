"""Receptances to a harmonic force (issue 27 item 2): the Jeffcott rotor's closed forms (with its
gyroscopic tilt, forward and backward), the two forms against each other, reciprocity at rest,
the modal-superposition identity, the synchronous case as the unbalance response, bad input."""

import dataclasses
import json
import math
import re
import subprocess

import numpy as np
import pytest
import scipy.linalg
import torch
from conftest import ROOT
from test_response import L, R, _rigid_rotor

import torchrotor as tr
from torchrotor.basis import deflection
from torchrotor.solve.stationary import stationary_real_form
from torchrotor.testing import STEEL

HZ = np.linspace(1.0, 40.0, 79)


def _jeffcott(k, c, hz, rpm, x_r, x_f, m):
    """The rigid shaft on two equal bearings at its ends: translation 1/(2k - m w^2 + 2 j c w) and
    tilt about its centre I_t th'' -/+ gyroscopics, k_th = 2 k (L/2)^2, forward (+) and backward (-)."""
    w, spin = 2 * math.pi * hz, rpm * math.pi / 30
    It, Ip = m * (L**2 / 12 + R**2 / 4), m * R**2 / 2
    kt, ct = 2 * k * (L / 2) ** 2, 2 * c * (L / 2) ** 2
    moment = (x_r - L / 2) * (x_f - L / 2)
    translation = 1 / (2 * k - m * w**2 + 2j * c * w)
    fwd = translation + moment / (kt - It * w**2 + Ip * spin * w + 1j * ct * w)
    bwd = translation + moment / (kt - It * w**2 - Ip * spin * w + 1j * ct * w)
    return translation, fwd, bwd


def test_jeffcott_receptances_match_the_closed_form_forward_and_backward():
    rotor, m = _rigid_rotor(zeta=0.02)
    k, c = rotor.bearings[0].k, rotor.bearings[0].c
    frf = tr.frequency_response(rotor, 1200, [L / 2, 0.2 * L], [L / 2, 0.9 * L], HZ)
    assert frf.form == "complex" and frf.receptance.shape == (1, HZ.size, 2, 2, 2, 2)
    translation, _, _ = _jeffcott(k, c, HZ, 1200, L / 2, L / 2, m)
    _, fwd, bwd = _jeffcott(k, c, HZ, 1200, 0.9 * L, 0.2 * L, m)
    # the rigid shaft's flexibility enters as k / k_shaft ~ 1e-10 of the bearings: 1e-7 of the closed form
    np.testing.assert_allclose(frf.forward[0, :, 0, 0], translation, rtol=1e-7)
    np.testing.assert_allclose(frf.backward[0, :, 0, 0], translation, rtol=1e-7)
    np.testing.assert_allclose(frf.forward[0, :, 1, 1], fwd, rtol=1e-7)
    np.testing.assert_allclose(frf.backward[0, :, 1, 1], bwd, rtol=1e-7)
    assert np.abs(fwd - bwd).max() > 1e-3 * np.abs(fwd).max()  # the gyroscopic split is there to be seen
    assert np.abs(frf.forward_to_backward).max() == 0.0  # isotropic: no cross-whirl response


def test_anisotropic_jeffcott_receptances_in_x_and_y():
    rotor, m = _rigid_rotor(zeta=0.02)
    k, c = rotor.bearings[0].k, rotor.bearings[0].c
    rotor = dataclasses.replace(rotor, bearings=tuple(dataclasses.replace(b, k_yy=2 * k) for b in rotor.bearings))
    frf = tr.frequency_response(rotor, 1200, L / 2, L / 2, HZ)
    assert frf.form == "stationary"
    w = 2 * math.pi * HZ
    H = frf.receptance[0, :, 0, 0]
    np.testing.assert_allclose(H[:, 0, 0], 1 / (2 * k - m * w**2 + 2j * c * w), rtol=1e-6)
    np.testing.assert_allclose(H[:, 1, 1], 1 / (4 * k - m * w**2 + 2j * c * w), rtol=1e-6)
    assert np.abs(H[:, 0, 1]).max() < 1e-12 * np.abs(H[:, 0, 0]).max()
    # the directional ones from the same: a forward force now drives a backward circle too
    np.testing.assert_allclose(frf.forward_to_backward[0, :, 0, 0], (H[:, 0, 0] - H[:, 1, 1]) / 2, rtol=1e-12)


def test_the_stationary_form_gives_the_complex_forms_receptances(paper_rotor):
    """Isotropic supports, the spinning paper rotor with its elastic disks: both forms, 1e-9."""
    hz = np.linspace(5.0, 150.0, 12)
    xs = [float(paper_rotor.disks[1].position), float(paper_rotor.bearings[0].position)]
    a = tr.frequency_response(paper_rotor, 3000, xs, xs, hz, form="complex")
    b = tr.frequency_response(paper_rotor, 3000, xs, xs, hz, form="stationary")
    scale = np.abs(a.receptance).max(axis=(-1, -2), keepdims=True)
    np.testing.assert_allclose(b.receptance / scale, a.receptance / scale, atol=1e-9)


def _cross_coupled(symmetric: bool):
    """A steel shaft with a disk on damped anisotropic bearings, cross-coupled symmetrically
    (k_xy = k_yx: reciprocal at rest) or not."""
    rotor, _ = _rigid_rotor(zeta=0.02, disk=True)
    rotor = dataclasses.replace(rotor, material=STEEL)
    k, c = rotor.bearings[0].k, rotor.bearings[0].c
    kyx = 0.3 * k if symmetric else -0.5 * k
    bearings = tuple(
        dataclasses.replace(b, k_yy=1.5 * k, k_cross=0.3 * k, k_yx=kyx, c_yy=2 * c, c_cross=0.1 * c, c_yx=0.1 * c)
        for b in rotor.bearings
    )
    return dataclasses.replace(rotor, bearings=bearings)


def test_reciprocity_at_rest():
    """Maxwell-Betti: at rest on symmetric supports H(x_i <- x_j) = H(x_j <- x_i)^T (1e-10); spin's
    gyroscopics break it."""
    rotor = _cross_coupled(symmetric=True)
    xs = [0.1 * L, 0.5 * L, 0.8 * L]
    at_rest = tr.frequency_response(rotor, 0, xs, xs, HZ[::4]).receptance[0]
    swapped = np.swapaxes(np.swapaxes(at_rest, 1, 2), -1, -2)
    np.testing.assert_allclose(at_rest, swapped, atol=1e-10 * np.abs(at_rest).max())
    spinning = tr.frequency_response(rotor, 6000, xs, xs, HZ[::4]).receptance[0]
    spun = np.swapaxes(np.swapaxes(spinning, 1, 2), -1, -2)
    assert np.abs(spinning - spun).max() > 1e-3 * np.abs(spinning).max()


def test_modal_superposition_identity():
    """H(w) = sum_r x_r y_r^H / ((j w - s_r) y_r^H x_r) over all 4N eigenpairs (scipy's left and
    right eigenvectors) of the stationary real form, on a spinning rotor with a disk on
    cross-coupled damped anisotropic bearings: 1e-8 of the largest (the receptance's own LU solve
    in the paper basis's coordinates holds ~2e-9).  The pencil is made well-conditioned first
    (the M2-orthonormal modes of K2's symmetric part, time scaled by the highest frequency w0:
    without it the shear modes, 2000 x the lowest, cost the low modes seven digits)."""
    rotor = _cross_coupled(symmetric=False)
    rpm, xs, hz = 3000.0, [0.0, 0.5 * L], np.array([3.0, 11.0, 27.0, 55.0])
    frf = tr.frequency_response(rotor, rpm, xs, xs, hz)
    system = tr.discretise(rotor)
    M2, D2, K2 = (X[0, 0].numpy() for X in stationary_real_form(system, torch.tensor([rpm * math.pi / 30])))
    n, ns = system.layout.n, system.layout.n_shaft
    phi = deflection(system.shaft_basis, torch.tensor([xs], dtype=torch.float64))[0].numpy()  # (ns, P)
    P = np.zeros((2 * n, 2 * len(xs)))  # the x shapes of the stations, then their y shapes
    P[:ns, : len(xs)] = phi
    P[n : n + ns, len(xs) :] = phi
    _, Q = scipy.linalg.eigh((K2 + K2.T) / 2, M2)  # Q^T M2 Q = I
    d, k = Q.T @ D2 @ Q, Q.T @ K2 @ Q
    w0 = math.sqrt(np.abs(np.linalg.eigvals(k)).max())
    Z, I = np.zeros_like(k), np.eye(2 * n)
    s, yl, xr = scipy.linalg.eig(np.block([[Z, w0 * I], [-k / w0, -d]]), left=True, right=True)  # z = [q; q' / w0]
    norm = np.einsum("ir,ir->r", yl.conj(), xr)
    for f, w in enumerate(2 * math.pi * hz):
        H = Q @ ((xr[: 2 * n] / ((1j * w - s) * norm)) @ yl[2 * n :].conj().T) @ Q.T / w0  # (2N, 2N)
        # (2P, 2P) [direction, station] x [direction, station] -> (response, force, 2, 2)
        want = (P.T @ H @ P).reshape(2, len(xs), 2, len(xs)).transpose(1, 3, 0, 2)
        np.testing.assert_allclose(frf.receptance[0, f], want, atol=1e-8 * np.abs(want).max(), rtol=0)


def test_the_synchronous_case_is_the_unbalance_response(paper_rotor):
    """A forward force m e Omega^2 at 1X is the unbalance: H_ff m e Omega^2 = the unbalance
    response (isotropic, 1e-10); on anisotropic supports [f_v, f_w] = m e Omega^2 [1, -j] gives its
    v and w phasors (1e-10)."""
    rpm, me = 2400.0, 1e-3
    spin = rpm * math.pi / 30
    xu, xr = float(paper_rotor.disks[2].position), float(paper_rotor.bearings[1].position)
    for rotor in (paper_rotor, paper_rotor.with_values({"bearings[*].k_yy": 3e8, "bearings[*].c_yy": 6e5})):
        resp = tr.unbalance_response(rotor, tr.Unbalance(me, disk=2), [rpm], stations=[xr])
        frf = tr.frequency_response(rotor, rpm, xu, xr, rpm / 60)
        H = frf.receptance[0, 0, 0, 0]
        np.testing.assert_allclose(H @ np.array([1, -1j]) * me * spin**2, resp.xy[0, 0, 0], rtol=1e-10)
        np.testing.assert_allclose(frf.forward[0, 0, 0, 0] * me * spin**2, resp.response[0, 0, 0], rtol=1e-10)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(force_at=1.5), "force_at = 1.5 m: off the shaft"),
        (dict(force_at=-0.1), "force_at = -0.1 m: off the shaft"),
        (dict(response_at=[0.5, 2.0]), "response_at = 2.0 m: off the shaft"),
        (dict(force_at=[]), "force_at = []: give one or more positions"),
        (dict(frequencies_hz=[1.0, float("nan")]), "frequencies_hz = [1.0, nan]: must be finite and positive"),
        (dict(frequencies_hz=[0.0, 5.0]), "frequencies_hz = [0.0, 5.0]: must be finite and positive"),
        (dict(frequencies_hz=[-3.0]), "frequencies_hz = [-3.0]: must be finite and positive"),
        (dict(frequencies_hz="fast"), "frequencies_hz = 'fast': must be numbers"),
        (dict(rpm=-100.0), "rpm = -100.0: must be a finite spin speed >= 0"),
        (dict(rpm=float("inf")), "rpm = inf: must be a finite spin speed >= 0"),
    ],
)
def test_bad_input_is_refused_by_name(kwargs, message):
    rotor, _ = _rigid_rotor()
    args = dict(rpm=1000.0, force_at=0.5, response_at=0.5, frequencies_hz=[5.0, 10.0]) | kwargs
    with pytest.raises(ValueError, match=re.escape(message)):
        tr.frequency_response(rotor, **args)


def test_figure_csv_and_the_command(tmp_path):
    """The FRF figure and CSV from Python; `torchrotor frf --json` (the console script) gives the
    same receptances as tr.frequency_response and lists the forward and backward peaks."""
    rotor, _ = _rigid_rotor(zeta=0.02)
    frf = tr.frequency_response(rotor, 1200, L / 2, [L / 2, 0.9 * L], HZ)
    assert frf.plot(tmp_path / "frf.png") is not None and (tmp_path / "frf.png").stat().st_size > 10_000
    rows = frf.rows()
    assert len(rows) == HZ.size * 2 and {"forward_m_per_n", "vw_phase_deg"} <= set(rows[0])
    frf.write_csv(tmp_path / "frf.csv")
    assert len((tmp_path / "frf.csv").read_text().splitlines()) == len(rows) + 1
    out = subprocess.run(
        [
            "torchrotor",
            "frf",
            "data/turbine_generator.toml",
            "--rpm",
            "3000",
            "--force-at",
            "2.613",
            "--at",
            "2.613,0.3",
            "--hz",
            "5:60:56",
            "--json",
            "--out",
            str(tmp_path / "cli"),
        ],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    got = json.loads(out.stdout)
    paper = tr.Rotor.from_toml(ROOT / "data/turbine_generator.toml")
    want = tr.frequency_response(paper, 3000, 2.613, [2.613, 0.3], np.linspace(5, 60, 56))
    np.testing.assert_allclose(
        [r["forward_m_per_n"] for r in got["rows"]], np.abs(want.forward[0, :, :, 0]).reshape(-1), rtol=1e-12
    )
    assert got["peaks"]["x = 2.613 m"]["forward_hz"][0] == pytest.approx(16.7, abs=0.6)
    assert sorted(p.name for p in (tmp_path / "cli").iterdir()) == ["frf.csv", "frf.png"]
