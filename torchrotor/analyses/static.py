"""Gravity and bearing loads: the static deflection of the shaft and each bearing's reaction.

A constant load is constant in the stationary frame, so the static deflection solves the
stationary real form's stiffness (solve/stationary.py) at the speed asked, in q = [x; y] with
W = x + j y of every coordinate of eq. (17) (x the real part, V of the paper; y the imaginary
part, W of the paper); anisotropic and cross-coupled bearings included (docs/static.md):

    K2(Omega) q = [f_x; f_y],   f = M r a + sum_i Phi(x_i) F_i,

r the coordinates of a unit rigid translation (Phi_S1^T r = 1 along the shaft, shear and disk
coordinates 0), a the uniform acceleration of gravity, F_i point loads on the shaft.  M r a is
the virtual work of every mass's weight (shaft, disks, point masses) at once.  Each bearing's
reaction on the shaft is R_b = -A_b u_b, A_b its 2x2 stiffness (real, cross terms included) and
u_b the shaft's deflection there less its pedestal's (a pedestal's own weight goes to the ground
through its springs: it loads no bearing and is left out); the reactions sum to minus the total
load.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from ..assembly import SystemMatrices
from ..basis import ShaftBasis, deflection
from ..batch import RotorBatch
from ..model import AXIAL_TOLERANCE, Rotor
from ..reports.tables import write_csv
from ..solve.stationary import stationary_real_form
from ..solve.threads import solve_each
from ..units import rpm_to_rad_s
from ..validation import bounded, integer, real_values
from .discretise import as_batch, discretise, with_knots

#: standard gravity, m/s^2
STANDARD_GRAVITY = 9.80665
#: how closely the bending functions must represent a rigid translation (max |Phi_S1^T r - 1|)
TRANSLATION_TOLERANCE = 1e-10
#: the supports hold the rotor where their stiffness on its four rigid-body motions has a
#: smallest singular value above this fraction of the largest
HOLD_TOLERANCE = 1e-12
#: stations of the default deflection line, evenly spaced (plus every disk, bearing and load)
LINE_POINTS = 241


@dataclass(frozen=True)
class StaticDeflection:
    """The static deflection of one rotor under gravity and point loads.  Every (..., 2) array
    holds the x and y components (x: the real part of W = x + j y, y: the imaginary part)."""

    rotor_name: str
    rpm: float
    gravity_m_s2: np.ndarray  #: (2,) the acceleration of gravity a, m/s^2
    forces: tuple[tuple[float, float, float], ...]  #: the point loads (x m, F_x N, F_y N)
    x_m: np.ndarray  #: (P,) stations along the shaft, m
    deflection_m: np.ndarray  #: (P, 2) the shaft's total deflection v1 + v2 there, m
    slope_rad: np.ndarray  #: (P, 2) the cross-sections' rotation v1' (bending slope), rad
    bearing_x_m: np.ndarray  #: (n_bearings,) m
    bearing_deflection_m: np.ndarray  #: (n_bearings, 2) m
    reactions_n: np.ndarray  #: (n_bearings, 2) each bearing's force on the shaft, N
    disk_x_m: np.ndarray  #: (n_disks,) m
    disk_deflection_m: np.ndarray  #: (n_disks, 2) the shaft's deflection at each disk (its sag), m
    mass_kg: float  #: r^T M r: the rotor's whole mass (shaft and disks)
    total_load_n: np.ndarray  #: (2,) the weight vector plus the point loads, N

    @property
    def weight_n(self) -> float:
        """|a| times the mass, N."""
        return float(np.linalg.norm(self.gravity_m_s2) * self.mass_kg)

    def max_deflection(self) -> tuple[float, float]:
        """(x m, |deflection| m) at the station of the largest deflection magnitude."""
        magnitude = np.linalg.norm(self.deflection_m, axis=1)
        i = int(np.argmax(magnitude))
        return float(self.x_m[i]), float(magnitude[i])

    def rows(self) -> list[dict]:
        """One dict per station: x_m, deflection_x_m, deflection_y_m, slope_x_rad, slope_y_rad."""
        return [
            dict(
                x_m=float(x),
                deflection_x_m=float(d[0]),
                deflection_y_m=float(d[1]),
                slope_x_rad=float(s[0]),
                slope_y_rad=float(s[1]),
            )
            for x, d, s in zip(self.x_m, self.deflection_m, self.slope_rad)
        ]

    def reaction_rows(self) -> list[dict]:
        """One dict per bearing: bearing (0-based), x_m, reaction_x_n, reaction_y_n, deflection_x_m, deflection_y_m."""
        return [
            dict(
                bearing=i,
                x_m=float(x),
                reaction_x_n=float(r[0]),
                reaction_y_n=float(r[1]),
                deflection_x_m=float(u[0]),
                deflection_y_m=float(u[1]),
            )
            for i, (x, r, u) in enumerate(zip(self.bearing_x_m, self.reactions_n, self.bearing_deflection_m))
        ]

    def write_csv(self, folder) -> list[Path]:
        """deflection.csv and reactions.csv in `folder`."""
        folder = Path(folder)
        return [
            write_csv(folder / "deflection.csv", self.rows()),
            write_csv(folder / "reactions.csv", self.reaction_rows()),
        ]

    def plot(self, path=None):
        from ..plots.static import plot_static

        return plot_static(self, path)


def rigid_translation(basis: ShaftBasis, batch: RotorBatch, n: int) -> torch.Tensor:
    """(B, n) the coordinates r of a unit rigid translation: bending coefficients with
    Phi_S1^T r = 1 by least squares on the basis's quadrature nodes and an even grid, the
    shear and disk coordinates 0; refused by name where the basis cannot represent it."""
    xq = basis.quadrature(batch)[0]
    grid = torch.linspace(0.0, 1.0, 4 * basis.n_bending + 1, dtype=torch.float64, device=xq.device)
    x = torch.cat([xq, batch.length[:, None] * grid], dim=1)
    A = basis.bending(x).transpose(1, 2)  # (B, P, NS1)
    ones = torch.ones(*A.shape[:2], 1, dtype=torch.float64, device=A.device)
    coef = torch.linalg.lstsq(A, ones, driver="gels" if A.is_cuda else "gelsd").solution
    error = float((A @ coef - 1).abs().max())
    if not error <= TRANSLATION_TOLERANCE:
        raise ValueError(
            f"basis.family = {basis.family!r}: its bending functions cannot represent a rigid translation"
            f" (max |Phi_S1^T r - 1| = {error:.1e} > {TRANSLATION_TOLERANCE:g}), so gravity has no exact load on it"
        )
    r = torch.zeros(A.shape[0], n, dtype=torch.float64, device=A.device)
    r[:, : basis.n_bending] = coef[..., 0]
    return r


def bearing_stiffness(batch: RotorBatch, omega: torch.Tensor) -> torch.Tensor:
    """(B, n_bearings, 2, 2) each bearing's real static stiffness [[k_xx, k_xy], [k_yx, k_yy]] at
    speeds omega (B, 1): the stationary form's a U + b conj(U), a = k - j k_cross (the speed
    terms of eq. 17 cancel in the stationary frame; tabulated coefficients at that speed), b =
    dk + j dk_x, as [[Re a + Re b, -Im a + Im b], [Im a + Im b, Re a - Re b]]."""
    k, kx = batch.bearing_k, batch.bearing_k_cross
    dk, dkx = batch.bearing_anisotropy[..., 0], batch.bearing_anisotropy[..., 1]
    if batch.speed_dependent_bearings:
        changes = batch.bearing_coefficient_changes(omega)[:, 0]
        k, kx = k + changes[..., 0], kx + changes[..., 1]
        aniso = batch.bearing_anisotropy_changes(omega)[:, 0]
        dk, dkx = dk + aniso[..., 0], dkx + aniso[..., 1]
    return torch.stack([torch.stack([k + dk, kx + dkx], -1), torch.stack([dkx - kx, k - dk], -1)], -2)


def check_held(batch: RotorBatch, A: torch.Tensor) -> None:
    """Refuse supports that leave a rigid-body motion (a translation or a tilt, in x or y) free:
    the bearings' stiffness on them, sum_b A_b (x) [1, xi_b] [1, xi_b]^T, must be non-singular."""
    if batch.n_bearings == 0:
        raise ValueError("bearings = []: this rotor has no bearings; a static deflection needs supports")
    xi = batch.bearing_position / batch.length[:, None] - 0.5
    e = torch.stack([torch.ones_like(xi), xi], -1)  # (B, nb, 2)
    H = torch.einsum("bkij,bkp,bkq->bipjq", A, e, e).reshape(len(batch), 4, 4)
    s = torch.linalg.svdvals(H)
    bad = s[:, -1] <= HOLD_TOLERANCE * s[:, 0]
    if bool(bad.any()):
        b = int(bad.nonzero()[0, 0])
        where = [round(float(x), 6) for x in batch.bearing_position[b]]
        raise ValueError(
            f"bearings at x = {where} m (rotors[{b}]): they do not hold the rotor, a rigid-body translation or"
            " tilt is free in x or y (singular stiffness); a static deflection needs supports against both"
        )


def _forces(forces, rotors: Sequence[Rotor]) -> tuple[tuple[float, float, float], ...]:
    """The point loads as (x, F_x, F_y) floats, each checked by name."""
    out = []
    for i, f in enumerate(forces):
        values = real_values(f, f"forces[{i}]").reshape(-1).tolist()
        if len(values) != 3 or not np.isfinite(values).all():
            raise ValueError(f"forces[{i}] = {f!r}: must be (x m, F_x N, F_y N), finite")
        for r in rotors:
            if not 0.0 <= values[0] <= r.length:
                raise ValueError(f"forces[{i}] x = {values[0]!r} m: off the shaft, which spans [0, {r.length:g}] m")
        out.append((values[0], values[1], values[2]))
    return tuple(out)


def _stations(rotor: Rotor, forces, stations) -> np.ndarray:
    """The stations asked for, or an even line with every disk, bearing, section end and load."""
    if stations is not None:
        xs = real_values(stations, "stations").reshape(-1).numpy()
        off = xs[(xs < 0) | (xs > rotor.length) | ~np.isfinite(xs)]
        if off.size:
            raise ValueError(f"stations x = {float(off[0])!r} m: off the shaft, which spans [0, {rotor.length:g}] m")
        return xs
    xs = np.concatenate(
        [
            np.linspace(0.0, rotor.length, LINE_POINTS),
            [d.position for d in rotor.disks],
            [b.position for b in rotor.bearings],
            [s.end for s in rotor.sections],
            [f[0] for f in forces],
        ]
    )
    xs = np.sort(xs)
    return xs[np.concatenate([[True], np.diff(xs) > AXIAL_TOLERANCE * rotor.length])]


def static_solve(system: SystemMatrices, gravity: torch.Tensor, forces, rpm: float) -> dict[str, torch.Tensor]:
    """The batched static solve: q (B, 2N), the bearings' stiffness A (B, nb, 2, 2), the
    translation r (B, N) and the mass r^T M r (B,), the load f (B, 2N) (module docstring)."""
    batch, L = system.batch, system.layout
    B, n, ns, dev = len(batch), L.n, L.n_shaft, system.mass.device
    omega = torch.full((B, 1), float(rpm_to_rad_s(rpm)), dtype=torch.float64, device=dev)
    batch.check_bearing_speeds(omega)
    A = bearing_stiffness(batch, omega)
    check_held(batch, A)
    r = rigid_translation(system.shaft_basis, batch, n)
    Mr = torch.einsum("bij,bj->bi", system.mass, r)
    f = Mr[:, None, :] * gravity.to(dev)[None, :, None]  # (B, 2, N): [f_x; f_y]
    if forces:
        xf = torch.tensor([[x for x, _, _ in forces]] * B, dtype=torch.float64, device=dev)
        F = torch.tensor([[fx, fy] for _, fx, fy in forces], dtype=torch.float64, device=dev)  # (F, 2)
        f[..., :ns] += torch.einsum("bif,fc->bci", deflection(system.shaft_basis, xf), F)
    K2 = stationary_real_form(system, omega)[2][:, 0]
    try:
        q = solve_each(K2, f.reshape(B, 2 * n))
    except torch.linalg.LinAlgError:
        q = torch.full_like(f.reshape(B, 2 * n), float("nan"))
    if not bool(torch.isfinite(q).all()):
        raise ValueError(f"rpm = {rpm:g}: the rotor's stationary stiffness is singular at this speed")
    return dict(q=q, A=A, r=r, mass=torch.einsum("bi,bi->b", r, Mr), f=f)


def _at(system: SystemMatrices, q: torch.Tensor, x, derivative: int = 0) -> torch.Tensor:
    """(B, P, 2) the shaft's deflection (derivative 0: v1 + v2) or bending slope (1: v1') at x (P,)."""
    L, B = system.layout, q.shape[0]
    xs = torch.as_tensor(np.asarray(x, dtype=np.float64), device=q.device).reshape(1, -1).expand(B, -1)
    if derivative == 0:
        phi, rows = deflection(system.shaft_basis, xs), slice(0, L.n_shaft)
    else:
        phi, rows = system.shaft_basis.bending(xs, derivative), L.bending
    qx, qy = q[:, : L.n][:, rows], q[:, L.n :][:, rows]
    return torch.stack([torch.einsum("bip,bi->bp", phi, qx), torch.einsum("bip,bi->bp", phi, qy)], -1)


def static(
    rotors: Rotor | Sequence[Rotor] | RotorBatch,
    gravity: Sequence[float] | np.ndarray | torch.Tensor = (0.0, -STANDARD_GRAVITY),
    forces: Sequence[Sequence[float]] = (),
    rpm: float = 0.0,
    stations=None,
    member: int = 0,
    device="cpu",
) -> StaticDeflection:
    """The static deflection and slope along the shaft and each bearing's reaction (N) under
    gravity `gravity` = (a_x, a_y) m/s^2 (default 9.80665 along -y) and point loads `forces` =
    [(x m, F_x N, F_y N), ...], at spin speed rpm (default 0: at rest), at `stations` (m;
    default an even line with every disk, bearing, section end and load), for `member` of the
    batch (solved batched).  Refused by name: no bearings, supports that leave the rotor free,
    a basis that cannot represent a rigid translation, loads or stations off the shaft."""
    batch = as_batch(rotors, device)
    member = integer(member, "member", minimum=0)
    if member >= len(batch):
        raise ValueError(f"member = {member}: the batch has members 0..{len(batch) - 1}")
    a = real_values(gravity, "gravity").reshape(-1)
    if a.numel() != 2 or not bool(torch.isfinite(a).all()):
        raise ValueError(f"gravity = {gravity!r}: must be (a_x, a_y), finite, m/s^2")
    rpm = bounded(rpm, "rpm", 0.0)
    loads = _forces(forces, batch.rotors)
    rotor = batch.rotors[member]
    xs = _stations(rotor, loads, stations)
    system = discretise(with_knots(batch, [x for x, _, _ in loads]))  # the shear force jumps at each load
    out = static_solve(system, a, loads, rpm)
    q, A = out["q"], out["A"]
    xb, xd = batch.bearing_position[member].cpu().numpy(), batch.disk_position[member].cpu().numpy()
    ub = _at(system, q, xb)[member]  # the member's own positions (on every member's functions)
    rel = ub.clone()  # a bearing acts on the shaft's deflection less its pedestal's
    L = system.layout
    for p, b in enumerate(batch.pedestal_bearings):
        rel[b] -= torch.stack([q[member, L.pedestals.start + p], q[member, L.n + L.pedestals.start + p]])
    reactions = 0.0 - torch.einsum("kij,kj->ki", A[member], rel)  # 0.0 -: no -0.0 printed
    mass = float(out["mass"][member])
    total = a.numpy() * mass + np.array([[fx, fy] for _, fx, fy in loads]).reshape(-1, 2).sum(0)
    return StaticDeflection(
        rotor_name=rotor.name or "rotor",
        rpm=rpm,
        gravity_m_s2=a.numpy(),
        forces=loads,
        x_m=xs,
        deflection_m=_at(system, q, xs)[member].cpu().numpy(),
        slope_rad=_at(system, q, xs, 1)[member].cpu().numpy(),
        bearing_x_m=xb,
        bearing_deflection_m=ub.cpu().numpy(),
        reactions_n=reactions.cpu().numpy(),
        disk_x_m=xd,
        disk_deflection_m=_at(system, q, xd)[member].cpu().numpy().reshape(-1, 2),
        mass_kg=mass,
        total_load_n=total,
    )
