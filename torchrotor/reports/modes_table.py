"""What a report prints about solved modes: one row per mode (plain numbers, the CLI's table and
JSON) and the basis they were solved on; a part of `Modes`."""

from __future__ import annotations

import math
import typing
from collections.abc import Sequence
from typing import TYPE_CHECKING

from ..basis.local import LocalShaftBasis
from ..validation import is_integer, to_int

if TYPE_CHECKING:
    from ..modes.complex import Modes


def table(
    modes: Modes, member: int = 0, speed: int = 0, n_modes: int = 15, whirl: str | None = "forward"
) -> list[dict]:
    """Rows for the n_modes lowest modes of one rotor at one speed (plain Python numbers)."""
    for name, value in (("member", member), ("speed", speed), ("n_modes", n_modes)):
        if not is_integer(value):
            raise ValueError(f"{name} = {value!r}: must be an integer")
    member, speed, n_modes = to_int(member), to_int(speed), to_int(n_modes)
    sel = modes.lowest(n_modes, whirl) if (whirl or n_modes < modes.n_modes) else modes
    idx = (member, speed)
    fr = sel.strain_energy_fractions()[idx]
    est = sel.error_estimate()
    unstable = sel.unstable[idx]
    rows = []
    for k in range(sel.n_modes):
        w = int(sel.whirl[idx][k])
        rows.append(
            {
                "mode": k + 1,
                "shaft_view_hz": float(sel.shaft_view_hz[idx][k]),
                "rotating_hz": float(sel.rotating_hz[idx][k]),
                "disk_view_hz": [float(v) for v in sel.disk_view_hz[idx][k]],
                "whirl": {1: "forward", -1: "backward", 0: "none"}[w],
                "damping_ratio": float(sel.damping_ratio[idx][k]),
                "log_decrement": float(sel.log_decrement[idx][k]),
                "strain_energy": {name: float(v) for name, v in zip(modes.part_names, fr[k])},
                "error_estimate": float(est[idx][k]),
                # growing beyond round-off (Modes.unstable); a mode the basis does not resolve has an infinite estimate
                "stable": not bool(unstable[k]),
                "resolved": math.isfinite(float(est[idx][k])),
            }
        )
    return rows


def basis_dict(modes: Modes) -> dict:
    """The basis these modes were solved on, as plain numbers (for JSON and manifests)."""
    sysm, L = modes.system, modes.system.layout
    b = sysm.batch.basis
    out = {
        "family": b.family,
        "n_bending": L.n_bending,
        "n_shear": L.n_shear,
        "disk": L.n_disk_modes,
        "complex_dof": L.n,
    }
    if b.family == "local":
        out.update(
            elements_per_span=list(typing.cast(LocalShaftBasis, sysm.shaft_basis).elements_per_span),
            chosen=b.chosen,
            tolerance=b.tolerance,
            modes=b.modes,
            max_frequency_hz=b.max_frequency_hz,
        )
    out["reduced_to"] = None if modes.reduction is None else modes.reduction.sizes.tolist()
    return out


def basis_label(
    family: str, counts: Sequence[int], n_disks: int, n_disk_modes: int, chosen_for: float | None = None
) -> str:
    """A basis as every report names it: "paper basis NS1/NS2 = 26/10, ND = 2" or "local basis, 1-2
    elements per span, chosen for 0.0001, ND = 5".  counts: (NS1, NS2) of the paper family, the
    elements per span of the local one; chosen_for: the tolerance a chosen mesh was chosen for."""
    disks = "" if not n_disks else (", rigid disks" if n_disk_modes == 0 else f", ND = {n_disk_modes}")
    if family == "paper":
        return f"paper basis NS1/NS2 = {counts[0]}/{counts[1]}{disks}"
    mesh = f"{min(counts)}-{max(counts)}" if min(counts) != max(counts) else f"{counts[0]}"
    how = "" if chosen_for is None else f", chosen for {chosen_for:g}"
    return f"local basis, {mesh} elements per span{how}{disks}"


def solved_basis_label(modes: Modes) -> str:
    """`basis_label` of the basis these modes were solved on."""
    sysm, L = modes.system, modes.system.layout
    b = sysm.batch.basis
    paper = b.family == "paper"
    counts = (L.n_bending, L.n_shear) if paper else typing.cast(LocalShaftBasis, sysm.shaft_basis).elements_per_span
    return basis_label(b.family, counts, L.n_disks, L.n_disk_modes, b.tolerance if b.chosen else None)


def basis_summary(modes: Modes, error_estimate: float | None = None) -> str:
    """One line for a report header: the basis, its size and (if given) the error estimate."""
    L = modes.system.layout
    line = f"basis: {solved_basis_label(modes)}, {L.n} complex DOF"
    if modes.reduction is not None:
        sizes = modes.reduction.sizes
        lo, hi = int(sizes.min()), int(sizes.max())
        line += f", solved on its reduction to {lo if lo == hi else f'{lo}-{hi}'} functions"
    if error_estimate is not None:
        line += f"; error estimate of these modes <= {error_estimate:.1e} (relative)"
    return line
