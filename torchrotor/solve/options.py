"""How a solve is done: one frozen set of options, checked once at the boundary (`checked`, where
every 'auto' is resolved against the rotors) and carried on the modes it gives, so that a
re-solve (a sweep's chunks, a critical speed's root search, a sensitivity) is done the same way
without checking or rebuilding anything."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..batch import RotorBatch
from ..modes.base import FORM
from ..validation import is_number, to_float

#: the two forms of eq. (17): its complex N coordinates (isotropic supports) and the stationary
#: real 2N form (any supports)
FORMS = tuple(FORM)


@dataclass(frozen=True)
class SolveOptions:
    """form: 'complex' or 'stationary'.  cutoff_hz: the reduced problem on the undamped
    non-rotating modes below margin * cutoff_hz (Hz), 'ceiling' (each rotor's frequency ceiling)
    or None (the full problem).  enrich: the reduction's static and speed-derivative shapes.
    vectors: mode shapes too (False: eigenvalues alone)."""

    form: str = "complex"
    cutoff_hz: float | str | None = None
    margin: float = 2.0
    enrich: bool = True
    vectors: bool = True

    @property
    def reduced(self) -> bool:
        """Solved on a modal reduction (cutoff_hz set)."""
        return self.cutoff_hz is not None

    @classmethod
    def checked(
        cls,
        batch: RotorBatch,
        form: str = "complex",
        cutoff_hz: float | str | None = "auto",
        margin: float = 2.0,
        enrich: bool = True,
        vectors: bool = True,
    ) -> SolveOptions:
        """The options for solving `batch`, each checked (ValueError naming it and its value):
        form 'auto' is 'stationary' where a bearing is anisotropic, else 'complex'; cutoff_hz
        'auto' is 'ceiling' for a local basis whose mesh is chosen for a tolerance (the
        default), None for a basis named explicitly, in either form (the stationary form is
        reduced on the same basis, solve/stationary_reduced.py)."""
        if form not in ("auto", *FORMS):
            raise ValueError(f"form = {form!r}: must be 'auto', 'complex' or 'stationary'")
        if form == "auto":
            form = "stationary" if batch.anisotropic_bearings else "complex"
        if form == "complex":
            check_isotropic(batch)
        if isinstance(cutoff_hz, str) and cutoff_hz == "auto":
            cutoff_hz = "ceiling" if batch.basis.chosen else None
        elif not (
            cutoff_hz is None
            or (isinstance(cutoff_hz, str) and cutoff_hz == "ceiling")
            or (is_number(cutoff_hz) and math.isfinite(to_float(cutoff_hz)) and to_float(cutoff_hz) > 0)
        ):
            raise ValueError(f"cutoff_hz = {cutoff_hz!r}: must be a positive frequency, 'auto', 'ceiling' or None")
        if not (is_number(margin) and to_float(margin) >= 1):
            raise ValueError(f"margin = {margin!r}: must be at least 1 (modes below margin x cutoff_hz)")
        if cutoff_hz is not None and not isinstance(cutoff_hz, str):
            cutoff_hz = to_float(cutoff_hz)
        return cls(form, cutoff_hz, to_float(margin), bool(enrich), bool(vectors))


def check_isotropic(batch: RotorBatch) -> None:
    """The complex form of eq. (17) needs isotropic supports: refuse anisotropic ones by name."""
    if batch.anisotropic_bearings:
        i = next(i for r in batch.rotors for i, b in enumerate(r.bearings) if b.anisotropic)
        raise ValueError(
            f"bearings[{i}] is anisotropic (k_yy, k_yx, c_yy or c_yx): the complex form of eq. (17) holds for"
            " isotropic supports only; solve it with tr.stationary_modes (the stationary real form; tr.campbell"
            " sweeps it in that form)"
        )
