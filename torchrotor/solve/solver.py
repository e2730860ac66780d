"""`solve`: the natural modes of one rotor, many rotors of one layout, or a batch, at every speed:
the full problem (state_space) or its reduction (reduction), the default chosen by the basis.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch

from ..assembly import SystemMatrices, assemble
from ..batch import RotorBatch
from ..model import Rotor
from ..results.modes import Modes
from ..validation import speeds_per_member
from .reduction import ModalReduction
from .screen import check_spin_strain, replace_matrices, screen_batch, solve_members
from .state_space import StateSpace, speeds_rad_s
from .threads import one_thread


def _as_batch(rotors, device) -> RotorBatch:
    if isinstance(rotors, RotorBatch):
        return rotors
    return RotorBatch.stack(rotors, device=device)


def solve(
    rotors: Rotor | Sequence[Rotor] | RotorBatch | SystemMatrices,
    rpm=None,
    omega=None,
    cutoff_hz: float | str | None = "auto",
    margin: float = 2.0,
    device="cpu",
    enrich: bool = True,
    vectors: bool = True,
) -> Modes:
    """Natural modes of one rotor, a list of rotors of one layout, or a RotorBatch,
    at every speed given (rpm in rev/min, or omega in rad/s; shape (S,) or (B, S)).

    cutoff_hz: a frequency: the reduced problem on the undamped non-rotating modes below
    margin * cutoff_hz, enriched (ModalReduction), trusted below cutoff_hz; "ceiling": the
    same at each rotor's frequency ceiling (the frequency its basis converges to); None: the
    full problem; "auto" (default): "ceiling" for a local basis whose mesh is chosen for a
    tolerance (the default basis), None for a basis named explicitly.
    enrich (reduced solves): add to the modes the static shapes under bearing forces and disk
    moments and each mode's first-order change with speed (default; about 1e-6 below the cutoff
    on the paper rotor); False: the modes alone, a basis about half the size and its eigenvalue
    problem several times cheaper, about 1e-3 (for a sweep at a coarser accuracy).
    vectors=False: the eigenvalues alone (frequencies, damping, whirl; about half the eig's
    time), no mode shapes, types or error estimates.
    `Modes.error_estimate()` includes the reduction's error, `Modes.residual()` its backward error.
    """
    batch = rotors.batch if isinstance(rotors, SystemMatrices) else _as_batch(rotors, device)
    om = speeds_per_member(speeds_rad_s(rpm, omega), len(batch), batch.device)  # checked before any work
    check_spin_strain(batch, om)
    batch.check_bearing_speeds(om)  # a tabulated bearing refuses speeds outside its table (by its choice)
    check_isotropic(batch)
    if isinstance(cutoff_hz, str) and cutoff_hz == "auto":
        cutoff_hz = "ceiling" if batch.basis.chosen else None
    elif (
        isinstance(cutoff_hz, str)
        and cutoff_hz != "ceiling"
        or (not isinstance(cutoff_hz, str) and cutoff_hz is not None and not cutoff_hz > 0)
    ):
        raise ValueError(f"cutoff_hz = {cutoff_hz!r}: must be a positive frequency, 'auto', 'ceiling' or None")
    if not margin >= 1:
        raise ValueError(f"margin = {margin!r}: must be at least 1 (modes below margin x cutoff_hz)")
    system = rotors if isinstance(rotors, SystemMatrices) else assemble(batch)
    matrices, reasons = screen_batch(system)
    reduction = None
    if cutoff_hz is None:
        M, C0, C1, K0, K1, K2 = matrices
        state = StateSpace(M, C0, C1, K0, K1, K2, tables=system.bearing_tables)
        lam, Z, reasons = solve_members(state, om, reasons, bool(vectors))
    else:
        work = system if not any(reasons) else replace_matrices(system, matrices)
        reduction = _reduction(work, cutoff_hz, margin, reasons, bool(enrich))
        lam, Z, reasons = reduction.solve(work, om, reasons, bool(vectors))
    modes = Modes.from_eig(lam, Z, om, system, reduction)
    modes.failure_reasons = tuple(reasons)
    return modes


def check_isotropic(batch: RotorBatch) -> None:
    """The complex form of eq. (17) needs isotropic supports: refuse anisotropic ones by name."""
    if batch.anisotropic_bearings:
        i = next(i for r in batch.rotors for i, b in enumerate(r.bearings) if b.anisotropic)
        raise ValueError(
            f"bearings[{i}] is anisotropic (k_yy, k_yx, c_yy or c_yx): the complex form of eq. (17) holds for"
            " isotropic supports only; solve it with tr.stationary_modes (the stationary real form; tr.campbell"
            " sweeps it in that form)"
        )


def _reduction(system: SystemMatrices, cutoff_hz, margin: float, reasons: list, enrich: bool) -> ModalReduction:
    """The system's reduction, built once per (cutoff, margin, enrichment, failing members): a sweep's
    chunks and a critical speed's re-solves reuse it."""
    ok = torch.tensor([r is None for r in reasons], device=system.mass.device)

    def build() -> ModalReduction:
        # one OpenMP thread: the same bits whatever the caller's thread count (a Dask worker
        # has one, this process two)
        with one_thread():
            return ModalReduction(system, cutoff_hz, margin, enrich=enrich, members=ok)

    if not isinstance(cutoff_hz, (str, int, float)):
        return build()
    cache = system.__dict__.setdefault("_reductions", {})
    key = (cutoff_hz, float(margin), enrich, tuple(ok.tolist()))
    if key not in cache:
        cache[key] = build()
    return cache[key]
