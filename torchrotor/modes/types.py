"""Mode types (paper section 5.2), written once for the Campbell diagram, the tables, the
plots and the dataset columns.

From each mode's strain-energy split and the disks' inertia moments on the shaft,
m_i = g_i . Z_Di (g = pi rho h int Phi_D r^2 dr):
  shaft-dominating   the disks hold < 20 % of the strain energy
  disk-dominating    the disks hold >= 90 %, or their moments cancel: |sum m_i| / sum |m_i| <= 0.3
  shaft-disk coupled otherwise (the disks deform and load the shaft)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

if TYPE_CHECKING:
    from .base import SolvedModes

SHAFT, COUPLED, DISK = 0, 1, 2
#: code -> label, as tables, plots and critical-speed lists print it
MODE_TYPES = {SHAFT: "shaft-dominating", COUPLED: "shaft-disk coupled", DISK: "disk-dominating"}
#: code -> the short label of a dataset's `type{k}` column (stored dictionary-encoded with these codes)
SHORT_LABELS = {SHAFT: "shaft", COUPLED: "coupled", DISK: "disk"}
DISK_SHARE_SHAFT = 0.2  # below: shaft-dominating
DISK_SHARE_DISK = 0.9  # at or above: disk-dominating
MOMENT_CANCEL = 0.3  # |sum m_i| / sum |m_i| at or below: the moments cancel
#: the rule in words (a dataset's manifest carries it beside the labels)
RULE = (
    f"shaft if the disks hold < {DISK_SHARE_SHAFT} of the strain energy; disk if they hold >= {DISK_SHARE_DISK}"
    f" or their moments on the shaft cancel (|sum m| / sum |m| <= {MOMENT_CANCEL}); else coupled"
)


def mode_types(modes: SolvedModes, energy: torch.Tensor | None = None) -> torch.Tensor:
    """Mode type codes (B, S, m): SHAFT, COUPLED or DISK (see the module docstring).

    energy: modes.strain_energy_fractions(), if the caller has it already."""
    L = modes.system.layout
    if not L.elastic:  # rigid disks hold no strain energy: no energies needed
        return torch.full(modes.eigenvalues.shape, SHAFT, dtype=torch.int8, device=modes.eigenvalues.device)
    E = modes.strain_energy_fractions() if energy is None else energy
    disk_share = E[..., 3:].sum(-1).nan_to_num(0.0)
    codes = torch.full(disk_share.shape, SHAFT, dtype=torch.int8, device=disk_share.device)
    net = modes.disk_moment_balance()
    disk = (disk_share >= DISK_SHARE_DISK) | ((disk_share >= DISK_SHARE_SHAFT) & (net <= MOMENT_CANCEL))
    codes[disk_share >= DISK_SHARE_SHAFT] = COUPLED
    codes[disk] = DISK
    return codes
