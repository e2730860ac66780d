"""Design sensitivities: how each natural frequency and damping ratio moves with a rotor number.

A mode of either form of eq. (17) at a speed solves T(s) x = 0, T(s) = s^2 A2 + s A1 + A0, and
its eigenvalue moves with a design number p as

    d s / d p = - y^T (s^2 dA2 + s dA1 + dA0) x / y^T (2 s A2 + A1) x

(analyses/eigen_derivatives.py: y = x for the complex form, whose blocks are complex symmetric;
the left eigenvector for the stationary real form of anisotropic supports).  dA = dA/dp of the
matrices at that speed, tables included, are central differences of the assembled matrices
(step 1e-6 of the value), with the basis held as solved: the same elements per span (a chosen
mesh is piecewise constant in p: its derivative is taken on the mesh the rotor was solved on),
knots that move with the geometry (a section end, a disk or bearing position moves its knot:
the difference includes it), the disks' plate modes recomputed (their Bessel roots move with
the disk's radii) and journal bearings' coefficients found again from each rotor's static
equilibrium (their load moves with p).  The assembly is smooth in every number, so the
differences are accurate to ~1e-10; no eigenvalue problem is differenced, so crossings cannot
corrupt them.  A reduced solve's Ritz vectors are made the full problem's first, so the
derivatives are those of the converged answer.

The numbers are named by paths (model/design_numbers.py): a number, an entry of a table
against speed ('bearings[0].k[3]'), or a whole table ('bearings[0].k'), whose number is its
scale (1 as given).

A mode whose eigenvalue lies within NEAR_DEGENERATE of another's is near-degenerate (a crossing
or a veering): its derivative is not defined by one mode, and it is NaN, with the reason.
"""

from __future__ import annotations

import typing
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from ..assembly import SystemMatrices
from ..model import Rotor
from ..model.design_numbers import expand_paths, number_at, with_numbers
from ..modes.base import SolvedModes
from ..modes.complex import Modes
from ..modes.stationary import StationaryModes
from ..units import HZ_PER_RPM, TWO_PI, rad_s_to_rpm
from ..validation import RotorValidationError
from .discretise import discretise, with_mesh_of
from .eigen_derivatives import eigenvalue_derivatives
from .modal import solve_form

#: relative step of the central differences of the matrices
STEP = 1e-6
#: |lambda_i - lambda_j| below this fraction of |lambda_i + j Omega|: near-degenerate
NEAR_DEGENERATE = 0.01


@dataclass
class Sensitivities:
    """d f / d p and d zeta / d p of the n lowest modes of one rotor at S speeds, P paths.

    Arrays are (S, n) per mode and (S, n, P) per mode and path; f is the signed shaft-view
    frequency (Hz; forward > 0), zeta the damping ratio.  NaN where `reasons` says why."""

    rotor: Rotor
    paths: list[str]
    values: np.ndarray  # (P,) the numbers differentiated
    rpm: np.ndarray  # (S,)
    shaft_view_hz: np.ndarray  # (S, n)
    damping_ratio: np.ndarray  # (S, n)
    df_dp: np.ndarray  # (S, n, P) Hz per unit of p
    dzeta_dp: np.ndarray  # (S, n, P) per unit of p
    df_drpm: np.ndarray  # (S, n) Hz per rpm: how each shaft-view frequency moves with the speed
    reasons: list[list[str | None]]  # (S, n): None, or why that mode's derivatives are NaN

    @property
    def normalized(self) -> np.ndarray:
        """(p / |f|) d|f|/dp (S, n, P): the relative change of each frequency per relative change of p."""
        sign = np.sign(self.shaft_view_hz)[..., None]
        return self.values * sign * self.df_dp / np.abs(self.shaft_view_hz)[..., None]

    def rows(self) -> list[dict]:
        """One plain dict per (speed, mode, path)."""
        out = []
        for s, rpm in enumerate(self.rpm):
            for k in range(self.shaft_view_hz.shape[1]):
                for j, path in enumerate(self.paths):
                    out.append(
                        {
                            "rpm": float(rpm),
                            "mode": k + 1,
                            "shaft_view_hz": float(self.shaft_view_hz[s, k]),
                            "path": path,
                            "value": float(self.values[j]),
                            "df_dp": float(self.df_dp[s, k, j]),
                            "dzeta_dp": float(self.dzeta_dp[s, k, j]),
                            "normalized": float(self.normalized[s, k, j]),
                            "reason": self.reasons[s][k],
                        }
                    )
        return out


def _matrix_derivatives(rotor: Rotor, paths: list[str]) -> tuple[SystemMatrices, torch.Tensor, np.ndarray]:
    """The rotors at each number p +- h assembled (2P members, plus then minus; one-sided where a
    step would leave the field's valid range), the spans between them (P,) and the values p (P,)."""
    values = np.array([number_at(rotor, p) for p in paths])
    steps = STEP * np.where(values != 0, np.abs(values), 1.0)
    variants, spans = [], []
    for path, p, h in zip(paths, values, steps):
        pair = []
        for sign in (1.0, -1.0):
            try:
                pair.append((with_numbers(rotor, {path: p + sign * h}), sign * h))
            except RotorValidationError:  # at a bound (a bore radius of 0): one-sided
                pair.append((rotor, 0.0))
        (plus, hp), (minus, hm) = pair
        if hp == hm:
            raise RotorValidationError(path, p, "cannot be varied either way")
        variants += [plus, minus]
        spans.append(hp - hm)
    return discretise(variants), torch.tensor(spans, dtype=torch.float64), values


def sensitivities(
    rotor: Rotor, paths: Sequence[str], rpm, n_modes: int = 10, form: str = "auto", **solve_options
) -> Sensitivities:
    """d f / d p and d zeta / d p of the n_modes lowest modes (by |shaft-view frequency|) of `rotor`
    at each speed of `rpm` (rev/min), for every path (torchrotor/model/design_numbers.py: a number,
    '[*]' one number on every entry, '[each]' one per entry, a table's entry 'bearings[0].k[3]',
    a whole table 'bearings[0].k': its scale).  form: 'complex' (eq. 17), 'stationary' (the
    real form: any supports) or 'auto' (stationary where a bearing is anisotropic).
    solve_options go to the solve (cutoff_hz, ...)."""
    paths = expand_paths(rotor, paths)
    return sensitivities_of(rotor, solve_form(rotor, rpm=rpm, form=form, **solve_options), paths, n_modes)


def sensitivities_of(
    rotor: Rotor, modes: SolvedModes, paths: list[str], n_modes: int = 10, index=None
) -> Sensitivities:
    """`sensitivities` of modes already solved for `rotor` (one rotor; paths expanded), in the form
    they were solved in: the n_modes lowest, or the modes `index` (1, S, k) of each speed."""
    variants, spans, values = _matrix_derivatives(with_mesh_of(rotor, modes.system), paths)
    low = modes.lowest(n_modes) if index is None else modes.select(index)
    om, form = low.omega[0], low.form.name
    if form == "stationary":  # the real form's coordinates q = [x; y]: (S, 2N, k)
        q = typing.cast(StationaryModes, low).coordinates
        if q is None:
            raise ValueError("these modes were solved with vectors=False: solve again with vectors=True")
        x = q[0].to(torch.complex128)
    else:
        x = typing.cast(Modes, low).vectors[0]  # rotating frame: (S, N, k)
    ritz = getattr(low, "reduction", None) is not None
    s, ds_dp, ds_domega = eigenvalue_derivatives(modes.system, variants, spans, om, low.eigenvalues[0], x, form, ritz)
    if form == "complex":  # to the stationary frame: s + j Omega, whose frequency is the shaft view's
        s, ds_domega = s + 1j * om[:, None], ds_domega + 1j
        sign = torch.ones_like(om)[:, None]
    else:  # the frequency (Im s >= 0) signed by the whirl
        sign = torch.where(low.shaft_view_hz[0] >= 0, 1.0, -1.0)
    return _assemble_result(rotor, paths, values, modes, low, s, sign, ds_dp, ds_domega)


def _assemble_result(rotor, paths, values, modes, low, stationary, sign, ds, ds_domega) -> Sensitivities:
    """The result from the stationary-frame eigenvalues (S, k), their whirl signs and derivatives."""
    om = low.omega[0]
    # zeta = -Re(s) / |s| with s the stationary eigenvalue: d zeta = -(Re ds |s| - Re s Re(conj(s) ds) / |s|) / |s|^2
    r = stationary.abs()[..., None]
    dzeta = -(ds.real * r - stationary.real[..., None] * (stationary.conj()[..., None] * ds).real / r) / r**2
    df = sign[..., None] * ds.imag / TWO_PI
    # near-degenerate: another eigenvalue (of all those solved) within NEAR_DEGENERATE
    solved = low.stationary_eigenvalues[0]  # as solved: each equals itself among all the modes solved
    gap = (solved[..., :, None] - modes.stationary_eigenvalues[0][:, None, :]).abs()  # (S, k, m)
    gap = torch.where(gap == 0, torch.full_like(gap, float("inf")), gap).amin(-1)
    reasons: list[list[str | None]] = []
    bad = np.zeros(stationary.shape, dtype=bool)
    for s in range(stationary.shape[0]):
        row: list[str | None] = []
        for k in range(stationary.shape[1]):
            scale = float(stationary[s, k].abs())
            if scale == 0 or not np.isfinite(scale):
                row.append("rigid-body or failed mode: no frequency to differentiate")
            elif float(gap[s, k]) < NEAR_DEGENERATE * scale:
                row.append(f"near-degenerate: another mode within {100 * float(gap[s, k]) / scale:.2g} % (a crossing)")
            else:
                row.append(None)
            bad[s, k] = row[-1] is not None
        reasons.append(row)
    mask = torch.as_tensor(bad)[..., None]
    nan = torch.tensor(float("nan"), dtype=torch.float64)
    return Sensitivities(
        rotor=rotor,
        paths=list(paths),
        values=values,
        rpm=rad_s_to_rpm(om).numpy(),
        shaft_view_hz=low.shaft_view_hz[0].numpy(),
        damping_ratio=low.damping_ratio[0].numpy(),
        df_dp=torch.where(mask, nan, df).numpy(),
        # the shaft view f = sign Im(s) / 2 pi: per rpm, Omega = 2 pi rpm / 60
        df_drpm=torch.where(mask[..., 0], nan, sign * ds_domega.imag * HZ_PER_RPM).numpy(),
        dzeta_dp=torch.where(mask, nan, dzeta).numpy(),
        reasons=reasons,
    )
