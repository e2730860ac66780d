"""Rigid-disk vs elastic-disk models of one rotor (the paper's Fig. 6a vs 6b, Fig. 8a vs 8b)."""

from __future__ import annotations

from ..model import Rotor
from ..modes.types import MODE_TYPES, mode_types
from ..validation import integer, real
from .discretise import with_mesh_of
from .modal import solve
from .tracking import mac

PRESENT_IN_BOTH = 0.8  # shaft-shape MAC above which a mode is the rigid model's mode too


def compare_rigid_flexible(
    rotor: Rotor, rpm: float = 0.0, n_modes: int = 15, cutoff_hz: float | str | None = "auto"
) -> list[dict]:
    """The n_modes lowest forward elastic-disk modes, each matched to the rigid-disk mode of the most
    similar shaft shape (mass-weighted MAC on the shaft coordinates, which both models share).
    cutoff_hz: as in `solve`, for both models."""
    rpm, n_modes = real(rpm, "rpm"), integer(n_modes, "n_modes", 1)
    elastic = solve(rotor, rpm=[rpm], cutoff_hz=cutoff_hz).lowest(n_modes, "forward")
    rigid_rotor = with_mesh_of(rotor.rigid_disks(), elastic.system)  # the same shaft mesh, not one chosen anew
    rigid_all = solve(rigid_rotor, rpm=[rpm], cutoff_hz=cutoff_hz)
    available = int((rigid_all.whirl > 0).sum(-1).min())
    rigid = rigid_all.lowest(min(2 * n_modes, available), "forward")
    ns = elastic.system.layout.n_shaft
    M = rigid.system.mass[0]
    ze = elastic.vectors[0, 0, :ns, :]
    zr = rigid.vectors[0, 0, :ns, :]
    mac_er = mac(ze, zr, M).cpu().numpy()  # (n_modes, 2n)
    types = mode_types(elastic)[0, 0]
    rows = []
    for k in range(n_modes):
        j = int(mac_er[k].argmax())
        best = float(mac_er[k, j])
        both = best >= PRESENT_IN_BOTH
        rows.append(
            {
                "mode": k + 1,
                "elastic_hz": float(elastic.shaft_view_hz[0, 0, k]),
                "mode_type": MODE_TYPES[int(types[k])],
                "rigid_hz": float(rigid.shaft_view_hz[0, 0, j]) if both else None,
                "mac": best if both else None,
                "note": "present in both models" if both else "only with elastic disks",
            }
        )
    return rows
