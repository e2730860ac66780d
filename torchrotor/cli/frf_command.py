"""`torchrotor frf`: receptances of the rotor spinning at --rpm to a harmonic force at --force-at
over --hz: the forward and backward (and x, y) receptances' Bode plot, frf.csv and the peaks."""

from __future__ import annotations

import argparse

import numpy as np

from ..analyses.frequency_response import frequency_response
from ..arguments import print_json
from ..units import rpm_to_hz
from .common import load_rotor, output_folder, positive_values
from .response_commands import stations

HZ_HELP = (
    "force frequencies, Hz: LOW:HIGH:COUNT (linear, inclusive) or a comma list"
    " (default 600 from 0.5 Hz to 3 x 1X or 100 Hz, the higher)"
)


def frequencies(text: str) -> list[float]:
    try:
        return positive_values(text, np.linspace)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--hz {text!r}: expected LOW:HIGH:COUNT (0 < LOW < HIGH, COUNT >= 2) or a comma list of positive Hz"
        ) from None


def register(sub, rotor_command) -> None:
    p = rotor_command(
        sub,
        "frf",
        "frequency response to a harmonic force at a spin speed: forward/backward receptances, Bode plot",
        run_frf,
        files=True,
    )
    p.add_argument("--force-at", type=float, default=None, help="where the force acts, m (default: the first disk)")
    p.add_argument("--at", type=stations, default=None, help="response stations, m, comma list (default: --force-at)")
    p.add_argument("--hz", type=frequencies, default=None, help=HZ_HELP)


def _peaks(hz: np.ndarray, h: np.ndarray) -> list[float]:
    """The grid's local maxima of |h| (Hz): where the receptance resonates."""
    a = np.abs(h)
    return [float(hz[i]) for i in range(1, a.size - 1) if a[i] > a[i - 1] and a[i] >= a[i + 1]]


def run_frf(args) -> int:
    rotor = load_rotor(args)
    out = output_folder(args)
    xf = args.force_at
    if xf is None:
        xf = float(rotor.disks[0].position) if rotor.disks else rotor.length / 2
    xr = args.at if args.at is not None else [xf]
    hz = args.hz if args.hz is not None else np.linspace(0.5, max(3 * rpm_to_hz(args.rpm), 100.0), 600).tolist()
    frf = frequency_response(rotor, args.rpm, [xf], xr, hz)
    files = []
    if out is not None:
        figure = out / f"frf.{args.format}"
        frf.plot(figure)
        files = [frf.write_csv(out / "frf.csv"), figure]
    peaks = {
        f"x = {x:g} m": {
            "forward_hz": _peaks(frf.frequencies_hz, frf.forward[0, :, r, 0]),
            "backward_hz": _peaks(frf.frequencies_hz, frf.backward[0, :, r, 0]),
        }
        for r, x in enumerate(xr)
    }
    if args.json:
        print_json(
            {
                "rotor": rotor.name,
                "rpm": frf.rpm,
                "form": frf.form,
                "force_at_m": xf,
                "peaks": peaks,
                "files": [str(f) for f in files],
                "rows": frf.rows(),
            }
        )
        return 0
    print(f"{rotor.name or args.rotor}: receptances at {frf.rpm:g} rpm to a force at x = {xf:g} m ({frf.form} form)")
    for station, p in peaks.items():
        for whirl in ("forward", "backward"):
            listed = ", ".join(f"{f:.2f}" for f in p[f"{whirl}_hz"]) or "none in the range"
            print(f"  {station}: {whirl} receptance peaks at {listed} Hz")
    if files:
        print("wrote", ", ".join(str(f) for f in files))
    return 0
