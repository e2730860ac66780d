"""What is checked before and around the eigensolver, member by member: the spin strain (the
small-strain model's limit), the mass matrix's conditioning, and an eigensolver failure kept to
the member it happened in (with its reason) instead of failing the batch.
"""

from __future__ import annotations

import warnings

import torch

from ..assembly import MATRIX_FIELDS, SystemMatrices
from ..batch import RotorBatch
from ..plausibility import BURST_STRAIN, SpinStrainWarning
from ..sparse_matrix import wants_sparse
from ..units import rad_s_to_rpm
from ..validation import user_stacklevel
from .sparse import scaled_mass_extremes
from .state_space import StateSpace
from .threads import one_thread

MAX_SPIN_STRAIN = 1.0  # rho (Omega r)^2 / E at the largest radius: the small-strain model's hard limit


def check_spin_strain(batch: RotorBatch, om: torch.Tensor) -> None:
    """The model is linear elastic with small centrifugal strains, ~ rho (Omega r)^2 / E: refuse
    speeds at which the rim of a disk or of the shaft would strain by more than MAX_SPIN_STRAIN
    (at 1e30 rpm the solver returned 1e27 Hz with no complaint), and warn past BURST_STRAIN,
    where real rotors burst.  Both name the worst part."""
    w2 = om.abs().amax(-1) ** 2  # (B,)
    parts = [("sections", batch.section_density * batch.section_outer**2 / batch.section_youngs)]
    if batch.n_disks:
        parts.append(("disks", batch.disk_density * batch.disk_rim**2 / batch.disk_youngs))
    worst = max(
        (
            (float(s.max()), name, divmod(int(s.argmax()), s.shape[1]))
            for name, s in ((n, w2[:, None] * p) for n, p in parts)
        ),
        key=lambda t: t[0],
    )
    strain, name, (b, i) = worst
    if not strain > BURST_STRAIN:
        return
    rpm = rad_s_to_rpm(float(om[b].abs().max()))
    where = f"speed {rpm:.6g} rpm: {name}[{i}]" + (f" of rotor {b}" if len(batch) > 1 else "")
    what = f"would strain by rho (Omega r)^2 / E = {strain:.3g} at its outer radius"
    if strain > MAX_SPIN_STRAIN:
        raise ValueError(
            f"{where} {what}, outside the small-strain model (at most {MAX_SPIN_STRAIN:g};"
            f" real rotors burst near {BURST_STRAIN:g})"
        )
    warnings.warn(
        f"{where} {what}: real rotors burst near {BURST_STRAIN:g} (the model allows up to {MAX_SPIN_STRAIN:g})",
        SpinStrainWarning,
        stacklevel=user_stacklevel(),
    )


MAX_MASS_CONDITION = 1e13  # real rotors measured at 1e6..1e9


def screen_matrices(system: SystemMatrices):
    """Members whose matrices are not finite or whose mass matrix is not positive definite
    are reported (reason per member, None if fine) and replaced by a harmless placeholder
    (M = I, the rest 0), so that the rest of the batch still solves (a solve's Workspace
    keeps the result): (the screened system, itself where every member is fine; reasons)."""
    finite = system.finite()
    if wants_sparse(system):  # its extreme eigenvalues by Lanczos, not all of them
        mass = system.sparse("mass")
        w = torch.tensor(
            [scaled_mass_extremes(mass.csr(b)) if ok else (1.0, 1.0) for b, ok in enumerate(finite.tolist())],
            dtype=torch.float64,
        )
    else:
        eye = torch.eye(system.layout.n, dtype=torch.float64, device=system.device)
        M = torch.where(finite[:, None, None], system.mass, eye)
        # Jacobi-scaled (units differ between shaft and disk coordinates; that scaling is
        # harmless), its condition number: past ~1e13 float64 keeps no digits of the eigenvalues
        s = M.diagonal(dim1=-2, dim2=-1).abs().clamp_min(1e-300).rsqrt()
        with one_thread():
            w = torch.linalg.eigvalsh(M * s[:, :, None] * s[:, None, :])
    info = (w[:, 0] <= 0).to(torch.int64)
    cond_bound = w[:, -1] / w[:, 0].clamp_min(1e-300)
    reasons: list[str | None] = []
    for ok, i, c in zip(finite.tolist(), info.tolist(), cond_bound.tolist()):
        if not ok:
            reasons.append("non-finite system matrices")
        elif i != 0:
            reasons.append("mass matrix not positive definite")
        elif not c < MAX_MASS_CONDITION:
            reasons.append(f"mass matrix too ill-conditioned for float64 (condition number > {c:.1e})")
        else:
            reasons.append(None)
    if not any(reasons):
        return system, reasons
    bad = torch.tensor([r is not None for r in reasons], device=system.device)[:, None, None]
    eye = torch.eye(system.layout.n, dtype=torch.float64, device=system.device)
    zero = lambda m: torch.zeros((), dtype=m.dtype, device=m.device)  # noqa: E731
    clean = {
        f: torch.where(bad, eye.to(m.dtype) if f == "mass" else zero(m), m)
        for f in MATRIX_FIELDS
        for m in [system.dense(f)]
    }
    return system.with_matrices(**clean), reasons


def solve_members(state: StateSpace, om: torch.Tensor, reasons: list, vectors: bool = True):
    """Solve all members; if LAPACK fails on the batch, solve one member at a time and report
    the failing ones.  Failed members get NaN eigenvalues and vectors (None: vectors=False)."""
    try:
        lam, Z = state.solve(om, vectors)
    except (RuntimeError, torch.linalg.LinAlgError):
        lams, Zs = [], []
        for b in range(om.shape[0]):
            try:
                lb, zb = state.member(b).solve(om[b : b + 1], vectors)
            except (RuntimeError, torch.linalg.LinAlgError) as e:
                reasons[b] = reasons[b] or f"eigensolver failed: {e}"
                n = state.n
                lb = torch.full((1, om.shape[1], 2 * n), complex("nan+nanj"), dtype=torch.complex128, device=om.device)
                zb = torch.full(
                    (1, om.shape[1], n, 2 * n), complex("nan+nanj"), dtype=torch.complex128, device=om.device
                )
            lams.append(lb)
            Zs.append(zb)
        lam, Z = torch.cat(lams), torch.cat(Zs) if vectors else None
    bad = torch.tensor([r is not None for r in reasons], device=om.device)
    if bad.any():
        lam = torch.where(bad[:, None, None], torch.full_like(lam, complex("nan+nanj")), lam)
        if Z is not None:
            Z = torch.where(bad[:, None, None, None], torch.full_like(Z, complex("nan+nanj")), Z)
    return lam, Z, reasons
