"""The static solve: the deflection of eq. (17)'s coordinates under gravity and point loads,
and each bearing's reaction (analyses/static.py presents it; analyses/journals.py iterates it
to the journal bearings' equilibrium).

A constant load is constant in the stationary frame, so the static deflection solves the
stationary real form's stiffness (solve/stationary.py) at the speed asked, in q = [x; y] with
W = x + j y of every coordinate of eq. (17):

    K2(Omega) q = [f_x; f_y],   f = M r a + sum_i Phi(x_i) F_i + sum_b a_b F_b,

r the coordinates of a unit rigid translation (Phi_S1^T r = 1 along the shaft, shear and disk
coordinates 0), a the uniform acceleration of gravity, F_i point loads on the shaft.  M r a is
the virtual work of every mass's weight (shaft, disks, point masses) at once.  Each bearing's
reaction on the shaft is R_b = F_b - A_b u_b, A_b its 2x2 stiffness (real, cross terms
included), u_b = a_b^T q the shaft's deflection there less its pedestal's and F_b a force it
holds at u_b = 0 (0 for a spring; a journal bearing's linearisation about its equilibrium gives
both A_b and F_b).  A pedestal's own weight goes to the ground through its springs: it loads no
bearing and is left out.  The reactions sum to minus the total load.
"""

from __future__ import annotations

import torch

from ..assembly import SystemMatrices
from ..basis import ShaftBasis, deflection
from ..batch import RotorBatch
from ..units import rpm_to_rad_s
from .stationary import stationary_real_form
from .threads import solve_each

#: how closely the bending functions must represent a rigid translation (max |Phi_S1^T r - 1|)
TRANSLATION_TOLERANCE = 1e-10
#: the supports hold the rotor where their stiffness on its four rigid-body motions has a
#: smallest singular value above this fraction of the largest
HOLD_TOLERANCE = 1e-12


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


def connections(system: SystemMatrices) -> torch.Tensor:
    """(B, N, n_bearings): each bearing's a_b on all of eq. (17)'s coordinates."""
    L, a = system.layout, system.bearings.connections
    out = a.new_zeros(a.shape[0], L.n, a.shape[2])
    out[:, L.supports.to(a.device)] = a
    return out


def static_solve(
    system: SystemMatrices,
    gravity: torch.Tensor,
    forces,
    rpm: float,
    supports: tuple[torch.Tensor, torch.Tensor] | None = None,
) -> dict[str, torch.Tensor]:
    """The batched static solve (module docstring) under gravity (B, 2) or (2,) m/s^2 and point
    loads [(x m, F_x N, F_y N), ...] at rpm.  `supports` = (A (B, nb, 2, 2), F (B, nb, 2)): each
    bearing's stiffness and held force in place of its coefficients at rpm.  Returns q (B, 2N),
    A, the relative deflections u (B, nb, 2) and reactions (B, nb, 2), the translation r (B, N),
    the mass r^T M r (B,) and the load f (B, 2, N)."""
    batch, L = system.batch, system.layout
    B, n, ns, dev = len(batch), L.n, L.n_shaft, system.device
    omega = torch.full((B, 1), float(rpm_to_rad_s(rpm)), dtype=torch.float64, device=dev)
    batch.check_bearing_speeds(omega)
    own = bearing_stiffness(batch, omega)
    A, held = (own, own.new_zeros(B, batch.n_bearings, 2)) if supports is None else supports
    check_held(batch, A)
    r = rigid_translation(system.shaft_basis, batch, n)
    Mr = torch.einsum("bij,bj->bi", system.mass, r)
    f = Mr[:, None, :] * gravity.to(dev).reshape(-1, 2)[:, :, None]  # (B, 2, N): [f_x; f_y]
    if forces:
        xf = torch.tensor([[x for x, _, _ in forces]] * B, dtype=torch.float64, device=dev)
        F = torch.tensor([[fx, fy] for _, fx, fy in forces], dtype=torch.float64, device=dev)  # (F, 2)
        f[..., :ns] += torch.einsum("bif,fc->bci", deflection(system.shaft_basis, xf), F)
    a = connections(system)
    f = f + torch.einsum("bpk,bki->bip", a, held)
    K2 = stationary_real_form(system, omega)[2][:, 0]
    if supports is not None:  # each bearing's own stiffness out, the one given in
        K2 = K2 + torch.einsum("bkij,bpk,bqk->bipjq", A - own, a, a).reshape(B, 2 * n, 2 * n)
    try:
        q = solve_each(K2, f.reshape(B, 2 * n))
    except torch.linalg.LinAlgError:
        q = torch.full_like(f.reshape(B, 2 * n), float("nan"))
    if not bool(torch.isfinite(q).all()):
        raise ValueError(f"rpm = {rpm:g}: the rotor's stationary stiffness is singular at this speed")
    u = torch.einsum("bpk,bip->bki", a, q.reshape(B, 2, n))
    reactions = 0.0 + held - torch.einsum("bkij,bkj->bki", A, u)  # 0.0 +: no -0.0 printed
    return dict(q=q, A=A, u=u, reactions=reactions, r=r, mass=torch.einsum("bi,bi->b", r, Mr), f=f)
