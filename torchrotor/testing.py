"""Test helpers that ship with the library (as e3nn ships its own): materials, spectrum
comparison at float64's resolution, and the rotors that must have the same (or a scaled)
spectrum as a given one.  Use them to check a model of your own against torchrotor.

    from .testing import assert_same_spectrum, mirrored
    a = tr.solve(rotor, rpm=[3000.0]).eigenvalues[0, 0]
    b = tr.solve(mirrored(rotor), rpm=[3000.0]).eigenvalues[0, 0]
    assert_same_spectrum(a, b)
"""

from __future__ import annotations

import torch

from .model import Material, Rotor

__all__ = ["ALLOY_STEEL", "STEEL", "assert_same_spectrum", "chained", "mirrored", "scaled"]

#: a generic steel (rho 7800 kg/m^3, E 210 GPa, nu 0.3)
STEEL = Material(7800.0, 2.1e11, 0.3)
#: alloy steel such as AISI 4140 (rho 7850 kg/m^3, E 205 GPa, nu 0.29)
ALLOY_STEEL = Material(7850.0, 2.05e11, 0.29)

EPS = torch.finfo(torch.float64).eps


def assert_same_spectrum(a: torch.Tensor, b: torch.Tensor, rtol: float = 1e-9, roundoff: bool = False) -> None:
    """Every eigenvalue of a has one in b within rtol of its size, and the other way round.

    roundoff: also allow what float64 can resolve.  The state matrix carries the stiffness
    (~ w_max^2), so lambda_i^2 is known to ~ eps w_max^2 and lambda_i to a relative
    eps (w_max / |lambda_i|)^2 / 2: 1e-12 for the paper rotor (w 100 .. 9e3 1/s), but 1e-6 for
    a rotor whose lowest mode is at 1.2 1/s and highest at 1e5 1/s.
    """
    a, b = a.flatten(), b.flatten()
    assert a.shape == b.shape, (a.shape, b.shape)
    d = (a[:, None] - b[None, :]).abs()

    def tol(x):
        slack = 10 * EPS * (x.abs().max() / x.abs()) ** 2 if roundoff else 0.0
        return (rtol + slack) * x.abs()

    assert (d.min(1).values <= tol(a)).all(), (d.min(1).values / a.abs()).max()
    assert (d.min(0).values <= tol(b)).all(), (d.min(0).values / b.abs()).max()


def scaled(rotor: Rotor, s: float) -> Rotor:
    """The rotor with every length times s (bearing stiffness times s, damping times s^2):
    every frequency of it at speed Omega / s is the rotor's at Omega, divided by s."""
    d = rotor.to_dict()
    for sec in d["sections"]:
        for key in ("start", "end", "outer_radius", "inner_radius"):
            sec[key] = sec.get(key, 0.0) * s
    for disk in d.get("disks", []):
        for key in ("position", "hub_radius", "rim_radius", "thickness"):
            disk[key] *= s
    for b in d.get("bearings", []):
        b["position"] *= s
        b["k"] *= s
        b["k_cross"] *= s
        b["c"] *= s * s
        b["c_cross"] *= s * s
    return Rotor.from_dict(d)


def mirrored(rotor: Rotor) -> Rotor:
    """The rotor seen from its other end (x -> S - x): the same spectrum at every speed."""
    d = rotor.to_dict()
    length = rotor.length
    bounds = [0.0] + [length - s["end"] for s in reversed(d["sections"][:-1])] + [length]
    sections = list(reversed(d["sections"]))
    for i, sec in enumerate(sections):
        sec["start"], sec["end"] = bounds[i], bounds[i + 1]
    d["sections"] = sections
    for item in d.get("disks", []) + d.get("bearings", []):
        item["position"] = length - item["position"]
    return Rotor.from_dict(d)


def chained(rotor: Rotor, k: int) -> Rotor:
    """k copies of the rotor end to end, each copy's first section joined to the one before's last
    (a train of k S long, with k times its disks, bearings and point masses): a rotor whose
    coordinates grow like k, for how a solve's cost grows with the rotor (benchmarks/long_train.py)."""
    if int(k) != k or k < 1:
        raise ValueError(f"k = {k!r}: the number of copies must be a whole number >= 1")
    d = rotor.to_dict()
    length = rotor.length
    shifts = [i * length for i in range(int(k))]
    out = dict(d, name=f"{d.get('name', 'rotor')} x {int(k)}")
    out["sections"] = [dict(sec, start=sec["start"] + x, end=sec["end"] + x) for x in shifts for sec in d["sections"]]
    for key in ("disks", "bearings", "masses"):
        if key in d:
            out[key] = [dict(item, position=item["position"] + x) for x in shifts for item in d[key]]
    return Rotor.from_dict(out)
