"""Choosing the local basis for a tolerance: how many elements each span needs.

A mode of frequency f varies along a span of section properties (rho, E, G, kappa, A, I) on the
scale of the propagating Timoshenko wavenumber k(f), the larger root of

    E I k^4 - rho I w^2 (1 + E / (kappa G)) k^2 - (rho A w^2 - rho^2 I w^4 / (kappa G)) = 0.

For the degree-5/4 elements of basis/local.py the relative eigenvalue error of such a mode is
below ERROR_CONSTANT (k h)^8, h the element length (measured on uniform free-free shafts, slender
and thick, docs/local-basis.md).  So a span of length L at tolerance tol gets

    n = ceil(k(f_ceiling) L / (tol / ERROR_CONSTANT)^(1/8))

elements.  The frequency ceiling is the user's `max_frequency_hz`, or CEILING_MARGIN times the
frequency of the (modes / 2)-th mode of the undamped rotor at rest on one element per span (each
such mode whirls forward and backward, so it gives two of the `modes` lowest; the margin covers
the speed's splitting and stiffening and the coarse mesh's error).  Every member of a batch gets,
per span, the largest count any member needs.  (The coarse solve that gives the ceiling is the
front door's: analyses/discretise.py.)
"""

from __future__ import annotations

import math

import torch

from ..model import MAX_ELEMENTS_PER_SPAN
from ..units import hz_to_rad_s
from .local import section_under, shaft_knots

ERROR_CONSTANT = 5e-8  # upper envelope of the measured error / (k h)^8 is 2.5e-8: a factor 2 spare
CEILING_MARGIN = 1.5


def timoshenko_wavenumber(f_hz, density, youngs, shear_modulus, shear_coefficient, area, second_moment):
    """Propagating bending wavenumber (1/m) of a Timoshenko beam at f_hz; broadcasts."""
    w2 = hz_to_rad_s(f_hz) ** 2
    kga = shear_coefficient * shear_modulus
    b = density * second_moment * w2 * (1 + youngs / kga)
    c = density * area * w2 - density**2 * second_moment * w2**2 / kga
    ei = youngs * second_moment
    return ((b + (b**2 + 4 * ei * c).clamp_min(0).sqrt()) / (2 * ei)).sqrt()


def elements_per_span(batch, ceiling_hz: torch.Tensor, tolerance: float) -> tuple[int, ...]:
    """Elements per span that resolve every mode up to ceiling_hz (B,) to `tolerance`."""
    knots = shaft_knots(batch)
    sec = section_under(batch, knots)
    pick = lambda t: torch.gather(t, 1, sec)  # noqa: E731
    k = timoshenko_wavenumber(
        ceiling_hz[:, None],
        pick(batch.section_density),
        pick(batch.section_youngs),
        pick(batch.section_shear_modulus),
        pick(batch.section_shear_coefficient),
        pick(batch.section_area),
        pick(batch.section_second_moment),
    )
    kh = (tolerance / ERROR_CONSTANT) ** 0.125
    # less 1e-6 before rounding up: a count must not flip with the round-off of a scaled or
    # mirrored rotor's numbers
    n = torch.ceil(k * (knots[:, 1:] - knots[:, :-1]) / kh - 1e-6).amax(0)
    return tuple(int(v) for v in n.clamp(1, MAX_ELEMENTS_PER_SPAN).tolist())


def ceiling_from_frequencies(basis, hz: torch.Tensor) -> torch.Tensor:
    """(B,) Hz: `max_frequency_hz`, or CEILING_MARGIN x the (modes / 2)-th of the undamped
    frequencies at rest hz (B, N), ascending; 0 for members that cannot be solved (NaN)."""
    B = hz.shape[0]
    if basis.max_frequency_hz is not None:
        return torch.full((B,), float(basis.max_frequency_hz), dtype=torch.float64)
    index = min(hz.shape[-1] - 1, max(0, math.ceil(basis.modes / 2) - 1))
    return (CEILING_MARGIN * hz[:, index].cpu()).nan_to_num(0.0)
