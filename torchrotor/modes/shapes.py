"""Mode shapes of solved modes: the shaft's complex deflection along x and each disk's
one-nodal-diameter deflection along r (the paper's Fig. 8); a part of `Modes`."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import torch

from ..validation import as_float64, is_integer, snap_tensor, to_int

if TYPE_CHECKING:
    from .base import SolvedModes


def shaft_deflection(modes: SolvedModes, x, part: str = "total") -> torch.Tensor:
    """Complex deflection v + j w of the shaft at x (P,) or (B, P) metres: (B, S, m, P).

    part: 'total', 'bending' or 'shear'.  Rotating-frame amplitude of each mode.
    """
    sysm, L = modes.system, modes.system.layout
    x = as_float64(x, device=modes.vectors.device)
    if x.dim() == 1:
        x = x.expand(len(sysm.batch), -1)
    length = sysm.batch.length
    # a float32 x (torch.linspace(0, rotor.length, P)) ends just past the shaft: moved onto it
    x, outside = snap_tensor(x, 0.0, length[:, None])  # NaN counts as outside
    if outside.any():
        raise ValueError(
            f"x = {x[outside].unique().tolist()[:4]}: must lie on the shaft, [0, {float(length.max()):g}] m"
        )
    Z = modes.vectors
    u: Any = 0
    if part in ("total", "bending"):
        u = u + torch.einsum("bip,bsim->bsmp", sysm.shaft_basis.bending(x).to(Z.dtype), Z[..., L.bending, :])
    if part in ("total", "shear"):
        u = u + torch.einsum("bip,bsim->bsmp", sysm.shaft_basis.shear(x).to(Z.dtype), Z[..., L.shear, :])
    if part not in ("total", "bending", "shear"):
        raise ValueError(f"part must be 'total', 'bending' or 'shear', got {part!r}")
    return u


def disk_deflection(modes: SolvedModes, disk: int, r) -> torch.Tensor:
    """Complex amplitude of the one-nodal-diameter deflection of disk `disk` (0-based) at
    radii r (P,) in metres, relative to the disk frame: u_D = Re(conj(.) e^{j theta}) ...
    returned as Phi_D(r) Z_D, shape (B, S, m, P).  Zero for rigid disks (ND = 0)."""
    sysm, L = modes.system, modes.system.layout
    if not is_integer(disk) or not 0 <= to_int(disk) < L.n_disks:
        raise ValueError(f"disk = {disk!r}: this rotor has disks 0..{L.n_disks - 1}")
    disk = to_int(disk)
    r = as_float64(r, device="cpu")
    hub, rim = (sysm.batch.disk_hub[:, disk].cpu().numpy(), sysm.batch.disk_rim[:, disk].cpu().numpy())
    # a float32 r (torch.linspace(hub, rim, P)) starts just inside the hub: moved onto it
    r, outside = snap_tensor(r, float(hub.min()), float(rim.max()))
    r = r.numpy()
    if bool(outside.any()):
        raise ValueError(
            f"r from {float(np.min(r))!r} to {float(np.max(r))!r} m: must lie on disk {disk},"
            f" from its hub {hub.min():g} to its rim {rim.max():g} m"
        )
    B, S, _, m = modes.vectors.shape
    if L.elastic_slot(disk) is None:  # a rigid disk: no deflection of its own
        return modes.vectors.new_zeros(B, S, m, r.size)
    phi_t = sysm.disk_radial_shapes(disk, r).to(modes.vectors.device, modes.vectors.dtype)  # (B, ND, P)
    return torch.einsum("bip,bsim->bsmp", phi_t, modes.vectors[..., L.disk(disk), :])
