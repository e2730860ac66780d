"""Admissible functions: the shaft's (one protocol, one registry of families) and the disks'.

A shaft basis gives the bending functions Phi_S1 and shearing functions Phi_S2 of every member
of a batch, and the quadrature that integrates their products exactly enough; every shaft
matrix (shaft.py, bearing.py, disk.py) is built from these alone, so a new family is one class
and one registry entry.  Families: "paper" (the paper's free-free beam functions and cosines,
paper.py), "local" (piecewise polynomials on a mesh, local.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import torch

from .local import LocalShaftBasis
from .paper import PaperShaftBasis


class ShaftBasis(Protocol):
    """What the assembly asks of a shaft basis."""

    family: str
    n_bending: int  #: NS1
    n_shear: int  #: NS2

    def bending(self, x: torch.Tensor, derivative: int = 0) -> torch.Tensor:
        """d^k/dx^k of the bending functions at x (B, P), 1/m^k: (B, NS1, P)."""
        ...

    def shear(self, x: torch.Tensor, derivative: int = 0) -> torch.Tensor:
        """d^k/dx^k of the shearing functions at x (B, P), 1/m^k: (B, NS2, P)."""
        ...

    def quadrature(self, batch, order: int | None = None) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Nodes x (B, Q), weights (B, Q) and section index (B, Q) for the shaft integrals."""
        ...


def deflection(basis: ShaftBasis, x: torch.Tensor, derivative: int = 0) -> torch.Tensor:
    """d^k/dx^k Phi = [Phi_S1; Phi_S2] at x (B, P): (B, NS, P), the shaft's total deflection
    v = v1 + v2 (bending plus shearing) per shaft coordinate."""
    return torch.cat([basis.bending(x, derivative), basis.shear(x, derivative)], dim=1)


#: family -> the basis the rotors' [basis] table names (sizes given; a chosen mesh is chosen first)
SHAFT_BASES: dict[str, Callable[..., ShaftBasis]] = {
    "paper": lambda batch: PaperShaftBasis(batch.basis.bending, batch.basis.shear, batch.length),
    "local": LocalShaftBasis,
}


def make_shaft_basis(batch) -> ShaftBasis:
    """The admissible functions the rotors' basis family asks for (explicit sizes)."""
    family = batch.basis.family
    if family not in SHAFT_BASES:
        raise NotImplementedError(f"basis.family = {family!r} is not available (only {', '.join(SHAFT_BASES)})")
    return SHAFT_BASES[family](batch)
