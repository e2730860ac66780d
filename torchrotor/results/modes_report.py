"""What a report prints about solved modes: one row per mode (plain numbers, the CLI's table and
JSON) and the basis they were solved on; a part of `Modes`."""

from __future__ import annotations

import typing
from typing import TYPE_CHECKING

from ..basis.local import LocalShaftBasis
from ..validation import is_integer, to_int

if TYPE_CHECKING:
    from .modes import Modes


def table(modes: Modes, member: int = 0, speed: int = 0, n: int = 15, whirl: str | None = "forward") -> list[dict]:
    """Rows for the n lowest modes of one rotor at one speed (plain Python numbers)."""
    for name, value in (("member", member), ("speed", speed), ("n", n)):
        if not is_integer(value):
            raise ValueError(f"{name} = {value!r}: must be an integer")
    member, speed, n = to_int(member), to_int(speed), to_int(n)
    sel = modes.lowest(n, whirl) if (whirl or n < modes.n_modes) else modes
    idx = (member, speed)
    fr = sel.strain_energy_fractions()[idx]
    est = sel.error_estimate()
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
            elements_per_span=list(typing.cast(LocalShaftBasis, sysm.basis).elements_per_span),
            chosen=b.chosen,
            tolerance=b.tolerance,
            modes=b.modes,
            max_frequency_hz=b.max_frequency_hz,
        )
    out["reduced_to"] = None if modes.reduction is None else modes.reduction.sizes.tolist()
    return out


def basis_summary(modes: Modes, error_estimate: float | None = None) -> str:
    """One line for a report header: the basis, its size and (if given) the error estimate."""
    sysm, L = modes.system, modes.system.layout
    b = sysm.batch.basis
    disks = "" if not L.n_disks else (", rigid disks" if L.n_disk_modes == 0 else f", ND = {L.n_disk_modes}")
    if b.family == "paper":
        head = f"paper basis NS1/NS2 = {L.n_bending}/{L.n_shear}{disks}"
    else:
        counts = typing.cast(LocalShaftBasis, sysm.basis).elements_per_span
        mesh = f"{min(counts)}-{max(counts)}" if min(counts) != max(counts) else f"{counts[0]}"
        how = f", chosen for {b.tolerance:g}" if b.chosen else ""
        head = f"local basis, {mesh} elements per span{how}{disks}"
    line = f"basis: {head}, {L.n} complex DOF"
    if modes.reduction is not None:
        sizes = modes.reduction.sizes
        lo, hi = int(sizes.min()), int(sizes.max())
        line += f", solved on its reduction to {lo if lo == hi else f'{lo}-{hi}'} functions"
    if error_estimate is not None:
        line += f"; error estimate of these modes <= {error_estimate:.1e} (relative)"
    return line
