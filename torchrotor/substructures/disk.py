"""The disk substructures: T_Di and V_Di of section 3.1 in matrices.

Each disk contributes (a) its rigid-body inertia to the shaft at x = d_i: mass m, diametral
inertia J_y and polar inertia J_x acting on the shaft's displacement and slope there, and
(b) its own one-nodal-diameter elastic coordinates Z_D = Q_xi + j Q_eta, with
  M_D = pi rho h int Phi_D^T Phi_D r dr (= I),  K_D = K_elastic + Omega^2 K_centrifugal,
coupled to the shaft slope through M_SD = Phi1'(d)^T g,  g = pi rho h int Phi_D r^2 dr.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from ..basis.disk import disk_blocks
from ..batch import RotorBatch
from .mass import RigidBodyMatrices, rigid_bodies


@dataclass
class DiskMatrices:
    """Every disk's energies as matrices: rigid-body terms on the shaft, plate blocks, coupling."""

    # rigid-disk terms of every disk on the shaft coordinates (substructures/mass.py)
    rigid_body: RigidBodyMatrices
    # the elastic disks' (layout.elastic, M_e of them) plate blocks (B, M_e, ND, ND) and coupling (B, M_e, ND, NS1)
    mass: torch.Tensor
    elastic: torch.Tensor
    centrifugal: torch.Tensor  # per Omega^2
    moment: torch.Tensor  # g = pi rho h int Phi_D r^2 dr (B, M, ND): the disk's moment on the shaft
    coupling: torch.Tensor  # G = g^T Phi1'(d): (M_SD)^T of eq. (17)
    modes: list  # DiskModes per (batch member, elastic disk), for mode shapes


def disk_matrices(batch: RotorBatch, basis, n_disk_modes: int, elastic: tuple[int, ...]) -> DiskMatrices:
    """The disks' kinetic and strain energies as matrices (docs/theory.md, disks): every disk's
    rigid-body part, and the plate blocks of the `elastic` ones (the others are rigid)."""
    x = batch.disk_position
    rigid = rigid_bodies(basis, x, batch.disk_mass, batch.disk_diametral_inertia, batch.disk_polar_inertia)
    slope = basis.bending(x[:, list(elastic)], 1)  # (B, NS1, M_e)

    B, M, nd = len(batch), len(elastic), n_disk_modes
    mass = np.zeros((B, M, nd, nd))
    stiffness, centrifugal = np.zeros_like(mass), np.zeros_like(mass)
    moment = np.zeros((B, M, nd))
    modes = []
    if nd:
        cols = [
            t.cpu().numpy()
            for t in (
                batch.disk_hub,
                batch.disk_rim,
                batch.disk_thickness,
                batch.disk_density,
                batch.disk_youngs,
                batch.disk_poisson,
            )
        ]
        for b in range(B):
            row = []
            for m in elastic:
                hub, rim, h, rho, E, nu = (float(c[b, m]) for c in cols)
                dm, mats = disk_blocks(hub, rim, h, rho, E, nu, nd)
                k = elastic.index(m)
                mass[b, k], stiffness[b, k], centrifugal[b, k], moment[b, k] = (
                    mats.mass,
                    mats.elastic,
                    mats.centrifugal,
                    mats.moment,
                )
                row.append(dm)
            modes.append(row)
    dev = x.device
    as_t = lambda a: torch.as_tensor(a, dtype=torch.float64, device=dev)  # noqa: E731
    moment_t = as_t(moment)
    coupling = moment_t[..., :, None] * slope.transpose(1, 2)[:, :, None, :]  # (B, M, ND, NS1)
    return DiskMatrices(rigid, as_t(mass), as_t(stiffness), as_t(centrifugal), moment_t, coupling, modes)
