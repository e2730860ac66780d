"""The front door's first step: the rotors' eq. (17) on the admissible functions their basis
settings ask for (one place, used by every solve, sweep, response, map and design space).

A named basis (the paper's sizes, or a local mesh given per span) is assembled as named.  A
local basis left unset is chosen for its tolerance (basis/refine.py): eq. (17) on one element
per span, its undamped frequencies at rest give each rotor's frequency ceiling, and from that
every span gets its elements; where one element per span is already the answer that coarse
system is the one returned (not assembled twice).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch

from ..assembly import SystemMatrices, assemble
from ..basis import make_shaft_basis
from ..basis.local import LocalShaftBasis
from ..basis.refine import ceiling_from_frequencies, elements_per_span
from ..batch import RotorBatch
from ..model import Rotor
from ..solve.reduction import undamped_frequencies_hz
from .journals import resolve_journals


def as_batch(rotors: Rotor | Sequence[Rotor] | RotorBatch, device="cpu") -> RotorBatch:
    """One rotor, rotors of one layout, or a RotorBatch, as a RotorBatch (journal bearings
    tabulated from each rotor's static equilibrium, analyses/journals.py)."""
    return rotors if isinstance(rotors, RotorBatch) else RotorBatch.stack(resolve_journals(rotors), device=device)


def with_knots(batch: RotorBatch, xs) -> RotorBatch:
    """The batch with knots of a local basis at xs (m, `basis.extra_knots`): inside an element the
    jump of the shear force under a point load would be smeared over the element."""
    xs = tuple(float(x) for x in xs)
    if batch.basis.family != "local" or not xs:
        return batch
    rotors = [r.with_basis(extra_knots=(*(r.basis.extra_knots or ()), *xs)) for r in batch.rotors]
    return RotorBatch.stack(rotors, device=batch.device)


def frequency_ceiling(batch: RotorBatch, coarse: SystemMatrices | None = None) -> torch.Tensor:
    """(B,) Hz: the frequency up to which a chosen basis must converge: the basis's
    `max_frequency_hz`, else from the undamped frequencies of eq. (17) on one element per span
    (`coarse`, if already assembled; members that cannot be solved do not refine the others')."""
    basis = batch.basis
    if basis.max_frequency_hz is not None:
        return ceiling_from_frequencies(basis, torch.zeros(len(batch), 1, dtype=torch.float64))
    coarse = assemble(batch, LocalShaftBasis(batch, 1)) if coarse is None else coarse
    return ceiling_from_frequencies(basis, undamped_frequencies_hz(coarse, count=max(1, math.ceil(basis.modes / 2))))


def discretise(rotors: Rotor | Sequence[Rotor] | RotorBatch, device="cpu") -> SystemMatrices:
    """Eq. (17) of the rotors on the functions their basis asks for (module docstring)."""
    batch = as_batch(rotors, device)
    if not batch.basis.chosen:
        return assemble(batch, make_shaft_basis(batch))
    coarse = assemble(batch, LocalShaftBasis(batch, 1)) if batch.basis.max_frequency_hz is None else None
    counts = elements_per_span(batch, frequency_ceiling(batch, coarse), batch.basis.tolerance)
    if coarse is not None and all(n == 1 for n in counts):
        return coarse
    return assemble(batch, LocalShaftBasis(batch, counts))


def with_mesh_of(rotor: Rotor, system: SystemMatrices) -> Rotor:
    """`rotor` with the mesh `system` was solved on fixed (a chosen mesh's elements per span), so
    that rotors made from it (a sensitivity's variants) are assembled on the same functions."""
    if not rotor.basis.chosen:
        return rotor
    assert isinstance(system.shaft_basis, LocalShaftBasis), "a chosen basis is a local one"
    return rotor.with_basis(elements_per_span=system.shaft_basis.elements_per_span)
