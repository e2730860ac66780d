"""Rigid bodies on the shaft: the point masses ([[masses]]), the rigid disks and every elastic
disk's rigid-body part (docs/theory.md, section 2).

A rigid body at x moves with the shaft's total deflection U(x) = Phi(x)^T Z and tilts with its
bending slope Theta(x) = Phi1'(x)^T Z (the cross-section's rotation; the shearing part does not
tilt it).  With mass m, transverse inertia I_t about a diameter and polar inertia I_p about the
spin axis, its kinetic energy is that of a rigid disk with m, J_y = I_t and J_x = I_p: it adds
m Phi(x)^T Phi(x) to M_t, I_t Phi1'(x)^T Phi1'(x) to R_d and I_p Phi1'(x)^T Phi1'(x) to R_p, and
eq. (17)'s Coriolis, gyroscopic and spin-softening terms follow from those three.  A thin
disk's are m = rho h pi (b^2 - a^2), I_p = J_x = rho h pi (b^4 - a^4) / 2 and I_t = J_x / 2.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from ..basis import deflection
from ..batch import RotorBatch
from ..sparse_matrix import Sparse


@dataclass
class RigidBodyMatrices:
    """Rigid bodies' kinetic energy on the shaft coordinates: (B, NS, NS) and (B, NS1, NS1), sparse."""

    translational_mass: Sparse  # sum m Phi(x)^T Phi(x)
    diametral_inertia: Sparse  # sum I_t Phi1'(x)^T Phi1'(x)
    polar_inertia: Sparse  # sum I_p Phi1'(x)^T Phi1'(x)

    def __add__(self, other: RigidBodyMatrices) -> RigidBodyMatrices:
        return RigidBodyMatrices(
            self.translational_mass + other.translational_mass,
            self.diametral_inertia + other.diametral_inertia,
            self.polar_inertia + other.polar_inertia,
        )


def rigid_bodies(basis, x: torch.Tensor, mass, transverse, polar) -> RigidBodyMatrices:
    """The matrices of rigid bodies at x (B, K) m with mass (B, K) kg and inertias I_t, I_p (B, K) kg m^2."""
    phi = deflection(basis, x)  # (B, NS, K)
    slope = basis.bending(x, 1)  # (B, NS1, K)
    return RigidBodyMatrices(Sparse.gram(mass, phi), Sparse.gram(transverse, slope), Sparse.gram(polar, slope))


def mass_matrices(batch: RotorBatch, basis) -> RigidBodyMatrices:
    """The point masses' matrices."""
    return rigid_bodies(
        basis, batch.mass_position, batch.mass_mass, batch.mass_transverse_inertia, batch.mass_polar_inertia
    )
