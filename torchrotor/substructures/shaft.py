"""The shaft substructure: eqs. (6)-(7) in matrices.

Bending deflection v1 = Phi1 Q_V1 (slope theta = v1'), shear deflection v2 = Phi2 Q_V2,
total v = v1 + v2 (and the same for w).  Energies per unit length:
  kinetic    1/2 rho A |u_dot + j Omega u|^2                     (translation, u = v + j w)
           + 1/2 rho I |s_dot + j Omega s|^2                    (rotation, s = v1' + j w1')
           + rho I Omega^2 (1 - |s|^2) - rho I Omega Im(conj(s) s_dot)   (spin, J_p = 2 rho I)
  potential  1/2 E I |v1''|^2 + 1/2 k G A |v2'|^2
docs/theory.md derives the complex form; here are the integrals it needs.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from ..basis import deflection
from ..batch import RotorBatch
from ..sparse_matrix import Sparse


@dataclass
class ShaftMatrices:
    """Integrals over the shaft (B, n, n, sparse_matrix.Sparse), coordinates [Q_1 (bending, NS1) |
    Q_2 (shear, NS2)]."""

    translational_mass: Sparse  # int rho A [Phi1 Phi2]^T [Phi1 Phi2] dx      (NS, NS)
    diametral_inertia: Sparse  # int rho I Phi1'^T Phi1' dx                  (NS1, NS1)
    polar_inertia: Sparse  # int 2 rho I Phi1'^T Phi1' dx                (NS1, NS1)
    bending_stiffness: Sparse  # int E I Phi1''^T Phi1'' dx                  (NS1, NS1)
    shear_stiffness: Sparse  # int k G A Phi2'^T Phi2' dx                  (NS2, NS2)


def shaft_matrices(batch: RotorBatch, basis) -> ShaftMatrices:
    """The shaft's kinetic and strain energies as matrices, by Gauss quadrature per section
    (docs/theory.md, shaft)."""
    x, w, sec = basis.quadrature(batch)
    at = lambda prop: torch.gather(prop, 1, sec)  # noqa: E731  (section property at each node)
    area = at(batch.section_area)
    inertia = at(batch.section_second_moment)
    rho = at(batch.section_density)
    EI = at(batch.section_youngs) * inertia
    kGA = at(batch.section_shear_coefficient) * at(batch.section_shear_modulus) * area
    if batch.paper_shear_scaling:
        # The paper's Table 2 behaves as if kGA were S^2 larger (a derivative taken in x/S).
        kGA = kGA * batch.length[:, None] ** 2
    phi = deflection(basis, x)
    slope = basis.bending(x, 1)
    curvature = basis.bending(x, 2)
    shear_strain = basis.shear(x, 1)
    rotary = Sparse.gram(w * rho * inertia, slope)
    return ShaftMatrices(
        translational_mass=Sparse.gram(w * rho * area, phi),
        diametral_inertia=rotary,
        polar_inertia=2 * rotary,
        bending_stiffness=Sparse.gram(w * EI, curvature),
        shear_stiffness=Sparse.gram(w * kGA, shear_strain),
    )
