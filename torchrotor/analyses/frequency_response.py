"""Forced response to a harmonic force at any frequency: the receptances of a spinning rotor.

A force at x_f on the shaft, harmonic at w (rad/s) while the shaft spins at Omega, in the
stationary frame.  Its x and y components f_v, f_w are phasors (physical = Re(. e^{j w t})), and
so are the deflections v, w at x_r: the receptance matrix (m/N)

    [v; w](x_r) = [[H_vv, H_vw], [H_wv, H_ww]] [f_v; f_w](x_f),

from the stationary real form (solve/stationary.py) driven at w,
(K2 - w^2 M2 + j w D2) [x; y] = [Phi(x_f) f_v; Phi(x_f) f_w], v = Phi(x_r)^T x, w = Phi(x_r)^T y:
valid for any supports.  For isotropic supports the complex form of eq. (17) gives the same with
half the coordinates: a force circle F e^{j w t} on U = v + j w drives the rotating frame at
w - Omega, so

    H_ff(w) = Phi_r^T (K(Omega) + j (w - Omega) C(Omega) - (w - Omega)^2 M)^{-1} Phi_f

(at w = Omega the unbalance response's static solve, K(Omega) Z = force: analyses/response.py).
The directional receptances (docs/frequency-response.md): a forward force circle gives a forward
response circle H_ff and a backward one H_bf; a backward force gives H_bb and H_fb, each written
as the circle's amplitude with its lag (conjugated for backward circles), so that at rest on
isotropic supports H_bb = H_ff:

    H_ff = (H_vv + H_ww + j (H_wv - H_vw)) / 2,   H_bb = (H_vv + H_ww - j (H_wv - H_vw)) / 2,
    H_bf = (H_vv - H_ww - j (H_vw + H_wv)) / 2,   H_fb = (H_vv - H_ww + j (H_vw + H_wv)) / 2.

Isotropic supports: H_bf = H_fb = 0 and the complex form is solved (H_bb from w -> -w).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from ..assembly import SystemMatrices
from ..basis import deflection
from ..batch import RotorBatch
from ..model import Rotor
from ..reports.tables import write_csv
from ..solve import SolveOptions
from ..solve.stationary import stationary_real_form
from ..solve.threads import solve_each
from ..units import rpm_to_rad_s
from ..validation import floats, real, speeds_per_member
from .discretise import as_batch, discretise, with_knots
from .response import on_shaft

#: frequencies solved at once: a (B, chunk, 2N, 2N) complex system
CHUNK = 32


def directional(H: np.ndarray) -> dict[str, np.ndarray]:
    """The directional receptances of receptance matrices H (..., 2, 2) [[vv, vw], [wv, ww]]."""
    vv, vw, wv, ww = H[..., 0, 0], H[..., 0, 1], H[..., 1, 0], H[..., 1, 1]
    return {
        "forward": (vv + ww + 1j * (wv - vw)) / 2,
        "backward": (vv + ww - 1j * (wv - vw)) / 2,
        "forward_to_backward": (vv - ww - 1j * (vw + wv)) / 2,
        "backward_to_forward": (vv - ww + 1j * (vw + wv)) / 2,
    }


def stationary_receptance(system: SystemMatrices, omega: torch.Tensor, w: torch.Tensor, Pf, Pr) -> torch.Tensor:
    """(B, F, R, I, 2, 2) from the stationary real form at spin omega (B,) for frequencies w (F,)
    rad/s, forces at the shaft shapes Pf (B, n_shaft, I), responses at Pr (B, n_shaft, R)."""
    n, ns = system.layout.n, system.layout.n_shaft
    M2, D2, K2 = (X.to(torch.complex128) for X in stationary_real_form(system, omega[:, None]))
    B, I = Pf.shape[0], Pf.shape[-1]
    rhs = Pf.new_zeros(B, 2 * n, 2 * I, dtype=torch.complex128)
    rhs[:, :ns, :I] = Pf  # f_v on x
    rhs[:, n : n + ns, I:] = Pf  # f_w on y
    out = []
    for start in range(0, w.numel(), CHUNK):
        o = w[start : start + CHUNK].to(torch.complex128)[None, :, None, None]
        A = K2 - o**2 * M2 + 1j * o * D2
        q = solve_each(A, rhs[:, None].expand(-1, A.shape[1], -1, -1))  # (B, f, 2N, 2I)
        v = torch.einsum("bir,bfij->bfrj", Pr.to(q.dtype), q[:, :, :ns])
        y = torch.einsum("bir,bfij->bfrj", Pr.to(q.dtype), q[:, :, n : n + ns])
        # (B, f, R, [v, w] of response, [f_v, f_w] force, I) -> (B, f, R, I, 2, 2)
        H = torch.stack([v.unflatten(-1, (2, I)), y.unflatten(-1, (2, I))], -3)
        out.append(H.permute(0, 1, 2, 5, 3, 4))
    return torch.cat(out, 1)


def complex_receptance(system: SystemMatrices, omega: torch.Tensor, w: torch.Tensor, Pf, Pr) -> torch.Tensor:
    """The same from the complex form (isotropic supports): H_ff at w, H_bb from w -> -w (the
    module docstring), composed into the receptance matrix."""
    M, C, K = system.at(omega[:, None])  # (B, 1, N, N)
    ns = system.layout.n_shaft
    rhs = torch.zeros(*Pf.shape[:1], system.layout.n, Pf.shape[-1], dtype=torch.complex128, device=Pf.device)
    rhs[:, :ns] = Pf
    Pr = Pr.to(torch.complex128)
    out = []
    for start in range(0, w.numel(), CHUNK):
        rel = w[start : start + CHUNK][None, :] - omega[:, None]  # the rotating frame's frequency
        back = -w[start : start + CHUNK][None, :] - omega[:, None]
        circles = []
        for r in (rel, back):
            r = r.to(torch.complex128)[..., None, None]
            z = solve_each(K + 1j * r * C - r**2 * M, rhs[:, None].expand(-1, r.shape[1], -1, -1))
            circles.append(torch.einsum("bir,bfij->bfrj", Pr, z[:, :, :ns]))
        hf, hb = circles[0], circles[1].conj()
        vv = (hf + hb) / 2
        wv = -1j * (hf - hb) / 2  # isotropic: H_ww = H_vv, H_vw = -H_wv
        out.append(torch.stack([torch.stack([vv, -wv], -1), torch.stack([wv, vv], -1)], -2))
    return torch.cat(out, 1)


#: form -> the receptance solve
RECEPTANCE = {"complex": complex_receptance, "stationary": stationary_receptance}


@dataclass
class FrequencyResponse:
    """Receptances of B rotors spinning at `rpm`, at F frequencies, R response and I force stations.
    `receptance` (B, F, R, I, 2, 2) complex, m/N: [[H_vv, H_vw], [H_wv, H_ww]], row the response's
    direction (v, w), column the force's (f_v, f_w); the directional ones are properties."""

    rpm: float  #: the spin speed, rev/min
    frequencies_hz: np.ndarray  #: (F,) the force's frequency in the stationary frame, Hz
    force_at_m: np.ndarray  #: (I,) m from the shaft's left end
    response_at_m: np.ndarray  #: (R,) m
    receptance: np.ndarray  #: (B, F, R, I, 2, 2) complex, m/N
    form: str  #: "complex" or "stationary": the form solved
    rotor_names: tuple[str, ...] = ()
    _directional: dict = field(default_factory=dict, repr=False, compare=False)

    def _part(self, name: str) -> np.ndarray:
        if not self._directional:
            self._directional.update(directional(self.receptance))
        return self._directional[name]

    @property
    def forward(self) -> np.ndarray:
        """(B, F, R, I) complex, m/N: H_ff, the forward response circle per forward force circle."""
        return self._part("forward")

    @property
    def backward(self) -> np.ndarray:
        """(B, F, R, I) complex, m/N: H_bb, the backward circle per backward force (conjugated: its lag)."""
        return self._part("backward")

    @property
    def forward_to_backward(self) -> np.ndarray:
        """(B, F, R, I) complex, m/N: H_bf, the backward circle a forward force drives (0: isotropic)."""
        return self._part("forward_to_backward")

    @property
    def backward_to_forward(self) -> np.ndarray:
        """(B, F, R, I) complex, m/N: H_fb, the forward circle a backward force drives (0: isotropic)."""
        return self._part("backward_to_forward")

    def rows(self, member: int = 0) -> list[dict]:
        """One dict per (frequency, response station, force station): the four direct and cross
        receptances' magnitudes (m/N) and phases (deg), and the forward and backward ones'."""
        H, parts = self.receptance[member], {k: self._part(k)[member] for k in ("forward", "backward")}
        names = {"vv": (0, 0), "vw": (0, 1), "wv": (1, 0), "ww": (1, 1)}
        rows = []
        for f, hz in enumerate(self.frequencies_hz):
            for r, xr in enumerate(self.response_at_m):
                for i, xf in enumerate(self.force_at_m):
                    row = dict(frequency_hz=float(hz), response_at_m=float(xr), force_at_m=float(xf))
                    terms = [(k, H[f, r, i][ij]) for k, ij in names.items()]
                    terms += [(k, v[f, r, i]) for k, v in parts.items()]
                    for k, h in terms:
                        row[f"{k}_m_per_n"] = float(abs(h))
                        row[f"{k}_phase_deg"] = float(np.degrees(np.angle(h)))
                    rows.append(row)
        return rows

    def write_csv(self, path, member: int = 0) -> Path:
        return write_csv(path, self.rows(member))

    def plot(self, path=None, member: int = 0, response: int = 0, force: int = 0):
        """Bode plot of one receptance pair: magnitude (log, m/N) and phase of H_ff, H_bb and,
        for anisotropic supports, H_vv and H_ww, with the spin's 1X frequency marked."""
        from ..plots.frequency_response import plot_frf

        return plot_frf(self, path, member, response, force)


def _positions(values, name: str, rotors: Sequence[Rotor]) -> list[float]:
    xs = floats(values, name)
    if not xs:
        raise ValueError(f"{name} = {values!r}: give one or more positions on the shaft, m")
    return on_shaft(xs, name, rotors)


def frequency_response(
    rotors: Rotor | Sequence[Rotor] | RotorBatch,
    rpm,
    force_at,
    response_at,
    frequencies_hz,
    form: str = "auto",
    device="cpu",
) -> FrequencyResponse:
    """Receptances of one rotor or rotors of one layout spinning at `rpm` (rev/min) to a harmonic
    force at `force_at` (m, one or several) at `frequencies_hz` (Hz, positive), seen at
    `response_at` (m).  form 'auto': the stationary real form where a bearing is anisotropic,
    else the complex form (the same numbers).  The full assembled system is solved; each force
    position is made a knot of the local basis."""
    batch = as_batch(rotors, device)
    spin = real(rpm, "rpm")
    if not (math.isfinite(spin) and spin >= 0):
        raise ValueError(f"rpm = {rpm!r}: must be a finite spin speed >= 0, rev/min")
    xf = _positions(force_at, "force_at", batch.rotors)
    xr = _positions(response_at, "response_at", batch.rotors)
    hz = np.asarray(floats(frequencies_hz, "frequencies_hz"))
    if hz.size == 0 or not np.all(np.isfinite(hz)) or not np.all(hz > 0):
        raise ValueError(f"frequencies_hz = {hz.tolist()[:8]}: must be finite and positive, Hz")
    name = SolveOptions.checked(batch, form).form
    omega = speeds_per_member(torch.tensor([rpm_to_rad_s(spin)], dtype=torch.float64), len(batch), batch.device)
    batch.check_bearing_speeds(omega)
    system = discretise(with_knots(batch, xf))
    B, dev = len(batch), system.device

    def shapes(xs):
        return deflection(system.shaft_basis, torch.tensor(xs, dtype=torch.float64, device=dev).expand(B, -1))

    w = torch.as_tensor(2 * math.pi * hz, dtype=torch.float64, device=dev)
    H = RECEPTANCE[name](system, omega[:, 0], w, shapes(xf).to(torch.complex128), shapes(xr))
    return FrequencyResponse(
        spin, hz, np.asarray(xf), np.asarray(xr), H.cpu().numpy(), name, tuple(r.name for r in batch.rotors)
    )
