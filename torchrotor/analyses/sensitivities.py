"""Design sensitivities: how each natural frequency and damping ratio moves with a rotor number.

For a mode (lambda, z) of eq. (17), T(lambda) z = 0 with T = lambda^2 M + lambda C(Omega) + K(Omega).
Every block of eq. (17) is complex symmetric (T^T = T), so z^T is the mode's left eigenvector and
differentiating T(lambda(p)) z(p) = 0 with respect to a design number p gives

    d lambda / d p = - z^T (lambda^2 dM + lambda dC + dK) z / z^T (2 lambda M + C) z,

dX = dX/dp of each speed-independent matrix, recombined at each speed as the solve does.  The
matrix derivatives are central differences of the assembled matrices (step 1e-6 of the value),
with the basis held as solved: the same elements per span (a chosen mesh is piecewise constant
in p: its derivative is taken on the mesh the rotor was solved on), knots that move with the
geometry (a section end, a disk or bearing position moves its knot: the difference includes it)
and the disks' plate modes recomputed (their Bessel roots move with the disk's radii: the
difference includes that too).  The assembly is smooth in every number, so the differences are
accurate to ~1e-10; no eigenvalue problem is differenced, so crossings cannot corrupt them.  A
reduced solve's z = P q (a Ritz vector, ~1e-3 from the full problem's eigenvector) is made the
full problem's by one step of inverse iteration, and its eigenvalue by one Newton step, so the
derivatives are those of the converged answer.

A mode whose eigenvalue lies within NEAR_DEGENERATE of another's is near-degenerate (a crossing
or a veering): its derivative is not defined by one mode, and it is NaN, with the reason.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from ..assembly import MATRIX_FIELDS
from ..model import Rotor
from ..model.paths import EACH, TIED, resolve
from ..modes.complex import Modes
from ..solve import solve_each
from ..units import HZ_PER_RPM, TWO_PI, rad_s_to_rpm
from ..validation import RotorValidationError
from .discretise import discretise, with_mesh_of
from .modal import solve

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


def concrete_paths(rotor: Rotor, paths: Sequence[str]) -> list[str]:
    """Every slot the paths name, one concrete path each ('bearings[*].k' and 'bearings[each].k'
    -> 'bearings[0].k', 'bearings[1].k', ...)."""
    tree = rotor.to_dict()
    return [where for path in paths for _, _, where in resolve(tree, Rotor, path)]


def number_at(rotor: Rotor, path: str) -> float:
    """The number at a concrete path, or the one number of a tied path ('[*]': its entries must
    hold one value); a RotorValidationError names the path otherwise."""
    value = rotor.get(path)
    if TIED in path:
        if len(set(value)) != 1:
            raise RotorValidationError(
                path,
                value,
                "[*] is one number on every entry, and these differ; vary each on its own with"
                f" {path.replace(TIED, EACH)}, or set them equal first",
            )
        value = value[0]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RotorValidationError(path, value, "is not a number: it has no derivative")
    return float(value)


def expand_paths(rotor: Rotor, paths: Sequence[str]) -> list[str]:
    """The numbers `paths` name, one path per number: a concrete path is one, a tied path
    ('disks[*].thickness': one value on every entry) is one, an '[each]' path is one per entry
    ('disks[each].thickness' -> 'disks[0].thickness', ...); each must hold a number (a
    RotorValidationError names the path otherwise)."""
    if isinstance(paths, str) or not all(isinstance(p, str) for p in paths):
        raise ValueError(f"paths = {paths!r}: must be a list of paths such as 'disks[0].thickness'")
    out = [q for p in paths for q in (concrete_paths(rotor, [p]) if EACH in p else [p])]
    for path in out:
        number_at(rotor, path)
    return out


def _matrix_derivatives(rotor: Rotor, paths: list[str]) -> tuple[list[torch.Tensor], np.ndarray]:
    """dX/dp (P, N, N) of each speed-independent matrix, by central differences of the assembly
    (one-sided where a step would leave the field's valid range), and the values p (P,)."""
    values = np.array([number_at(rotor, p) for p in paths])
    steps = STEP * np.where(values != 0, np.abs(values), 1.0)
    variants, spans = [], []
    for path, p, h in zip(paths, values, steps):
        pair = []
        for sign in (1.0, -1.0):
            try:
                pair.append((rotor.with_value(path, p + sign * h), sign * h))
            except RotorValidationError:  # at a bound (a bore radius of 0): one-sided
                pair.append((rotor, 0.0))
        (plus, hp), (minus, hm) = pair
        if hp == hm:
            raise RotorValidationError(path, p, "cannot be varied either way")
        variants += [plus, minus]
        spans.append(hp - hm)
    system = discretise(variants)
    span = torch.tensor(spans, dtype=torch.float64)[:, None, None]
    return [(getattr(system, f)[0::2] - getattr(system, f)[1::2]) / span for f in MATRIX_FIELDS], values


def _inverse_iteration(sysm, lam: torch.Tensor, om: torch.Tensor, z: torch.Tensor, chunk: int = 4) -> torch.Tensor:
    """A reduced solve's Ritz vectors z (S, N, k) made the full problem's eigenvectors: one step of
    inverse iteration, T(lambda) z' = (2 lambda M + C) z, at each mode's own eigenvalue (its
    Ritz value is within the reduction's ~1e-6, so one step leaves the vector's error at that
    times the distance to the next mode's eigenvalue, relatively: round-off).  Without it the
    derivative would carry the Ritz vector's error, ~1e-3."""
    M, C0, C1 = (X[0].to(torch.complex128) for X in (sysm.mass, sysm.damping, sysm.gyroscopic))
    K0, K1, K2 = (X[0].to(torch.complex128) for X in (sysm.stiffness, sysm.stiffness_1, sysm.stiffness_2))
    out = torch.empty_like(z)
    for start in range(0, z.shape[0], chunk):  # (chunk, k, N, N) matrices at a time
        sl = slice(start, start + chunk)
        o = om[sl, None, None]
        C, K = C0 + o * C1, K0 + o * K1 + o**2 * K2  # (c, N, N)
        L = lam[sl, :, None, None]  # (c, k, 1, 1)
        T = M * L  # T = K + lambda (C + lambda M), in place: one (c, k, N, N) tensor
        T.add_(C[:, None]).mul_(L).add_(K[:, None])
        rhs = 2 * lam[sl, None, :] * (M @ z[sl]) + C @ z[sl]  # (2 lambda M + C) z: (c, N, k)
        w = solve_each(T, rhs.transpose(-1, -2)).transpose(-1, -2)  # (c, N, k)
        out[sl] = w / torch.linalg.vector_norm(w, dim=-2, keepdim=True)
    return out


def sensitivities(rotor: Rotor, paths: Sequence[str], rpm, n_modes: int = 10, **solve_options) -> Sensitivities:
    """d f / d p and d zeta / d p of the n_modes lowest modes (by |shaft-view frequency|) of `rotor`
    at each speed of `rpm` (rev/min), for every path (`Rotor.with_values` paths; '[*]' is one
    number on every entry, '[each]' one per entry: `expand_paths`).  solve_options go to
    `torchrotor.solve` (cutoff_hz, ...)."""
    paths = expand_paths(rotor, paths)
    return sensitivities_of(rotor, solve(rotor, rpm=rpm, **solve_options), paths, n_modes)


def sensitivities_of(rotor: Rotor, modes: Modes, paths: list[str], n_modes: int) -> Sensitivities:
    """`sensitivities` of modes already solved for `rotor` (one rotor; paths expanded)."""
    tabulated = [i for i, b in enumerate(rotor.bearings) if b.tabulated]
    if tabulated:
        raise ValueError(
            f"bearings[{tabulated[0]}] has coefficients tabulated against speed (rpm = ...): sensitivities,"
            " critical-speed sensitivities and tune need constant bearing coefficients (not yet for tables)"
        )
    dX, values = _matrix_derivatives(with_mesh_of(rotor, modes.system), paths)
    sysm = modes.system
    low = modes.lowest(n_modes)
    lam, om = low.eigenvalues[0], low.omega[0].to(torch.complex128)  # (S, k), (S,)
    z = low.vectors[0]  # (S, N, k)
    if low.reduction is not None:
        z = _inverse_iteration(sysm, lam, om, z)

    def form(X: torch.Tensor) -> torch.Tensor:
        """z^T X z of every mode: (S, k) for X (N, N), (S, k, P) for X (P, N, N)."""
        return torch.einsum("srk,...rq,sqk->sk...", z, X.to(torch.complex128), z)

    fM, fC0, fC1, fK0, fK1, fK2 = (form(getattr(sysm, f)[0]) for f in MATRIX_FIELDS)
    dM, dC0, dC1, dK0, dK1, dK2 = (form(d) for d in dX)  # (S, k, P)
    o = om[:, None]  # (S, 1)
    if low.reduction is not None:  # the eigenvalue on the improved vector: one Newton step on z^T T(lambda) z = 0
        lam = lam - (lam**2 * fM + lam * (fC0 + o * fC1) + fK0 + o * fK1 + o**2 * fK2) / (2 * lam * fM + fC0 + o * fC1)
    denominator = 2 * lam * fM + fC0 + o * fC1  # z^T (2 lambda M + C(Omega)) z
    op, lp = o[..., None], lam[..., None]
    numerator = lp**2 * dM + lp * (dC0 + op * dC1) + dK0 + op * dK1 + op**2 * dK2
    dlam = -numerator / denominator[..., None]  # (S, k, P)
    # and with the speed: d T / d Omega = lambda C1 + K1 + 2 Omega K2 (for critical speeds)
    dlam_domega = -(lam * fC1 + fK1 + 2 * o * fK2) / denominator
    return _assemble_result(rotor, paths, values, modes, low, lam, dlam, dlam_domega)


def _assemble_result(rotor, paths, values, modes: Modes, low: Modes, lam, dlam, dlam_domega) -> Sensitivities:
    om = low.omega[0]
    stationary = lam + 1j * om[:, None]  # (S, k)
    # zeta = -Re(s) / |s| with s the stationary eigenvalue: d zeta = -(Re ds |s| - Re s Re(conj(s) ds) / |s|) / |s|^2
    r = stationary.abs()[..., None]
    ds = dlam
    dzeta = -(ds.real * r - stationary.real[..., None] * (stationary.conj()[..., None] * ds).real / r) / r**2
    df = ds.imag / TWO_PI
    # near-degenerate: another eigenvalue (of all those solved) within NEAR_DEGENERATE
    solved = low.eigenvalues[0]  # as solved: each equals itself among all the modes solved
    gap = (solved[..., :, None] - modes.eigenvalues[0][:, None, :]).abs()  # (S, k, m)
    gap = torch.where(gap == 0, torch.full_like(gap, float("inf")), gap).amin(-1)
    reasons: list[list[str | None]] = []
    bad = np.zeros(lam.shape, dtype=bool)
    for s in range(lam.shape[0]):
        row: list[str | None] = []
        for k in range(lam.shape[1]):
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
        # shaft view f = (Im lambda + Omega) / 2 pi: per rpm, Omega = 2 pi rpm / 60
        df_drpm=torch.where(mask[..., 0], nan, (dlam_domega.imag + 1) * HZ_PER_RPM).numpy(),
        dzeta_dp=torch.where(mask, nan, dzeta).numpy(),
        reasons=reasons,
    )
