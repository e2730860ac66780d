"""Eq. (17): the coupled shaft/disk/bearing system in complex rotating coordinates.

Coordinates Z = [Z_S1 (NS1) | Z_S2 (NS2) | Z_D1 (ND) | ... | Z_DM (ND) | Z_P (P)], Z = Q_V + j Q_W
(shaft), Z_D = Q_xi + j Q_eta (each elastic disk) and Z_P the pedestals' deflections (those with a
mass).  A bearing acts on a_b^T Z = U(x_b) - P_b (a_b = [Phi_b; -e_p]; Phi_b alone on the ground).
For every rotor of the batch,

    M Z'' + (C0 + Omega C1) Z' + (K0 + Omega K1 + Omega^2 K2) Z = 0,

  M  = [[M_t + R_d, -M_SD], [-M_SD^T, M_D]]            (M_t translational, R_d diametral)
  C0 = sum_b (c - j c_x) a_b a_b^T + c_p                (bearing and pedestal damping)
  C1 = j (2 M_t + 2 R_d - R_p + 2 m_p)                  (Coriolis + gyroscopic; R_p polar)
  K0 = E I, k G A, K_D elastic + sum_b (k - j k_x) a_b a_b^T + k_p
  K1 = sum_b (c_x + j c) a_b a_b^T + j c_p              (damping seen from the rotating frame)
  K2 = -M_t + R_p - R_d - m_p + K_D centrifugal,  -M_SD off the diagonal
  (M carries m_p, the pedestals' masses, on their coordinates)

The matrices that do not depend on the speed are built once per geometry; `at(omega)` only
recombines them.  They are assembled sparse (sparse_matrix.Sparse: a local basis couples only
neighbouring functions) and made dense where a dense algorithm asks.  docs/theory.md derives
every block from the energies.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
import torch

from .basis import ShaftBasis
from .batch import RotorBatch
from .sparse_matrix import Sparse
from .substructures.bearing import BearingMatrices, bearing_matrices
from .substructures.disk import DiskMatrices, disk_matrices
from .substructures.mass import RigidBodyMatrices, mass_matrices
from .substructures.shaft import ShaftMatrices, shaft_matrices
from .validation import speeds_per_member


@dataclass(frozen=True)
class DofLayout:
    """Where each substructure's coordinates sit in Z: bending, shear, then each elastic disk's
    ND plate modes (a rigid disk has none: its inertia acts on the shaft coordinates alone)."""

    n_bending: int
    n_shear: int
    n_disks: int
    n_disk_modes: int  #: ND of each elastic disk (0: every disk rigid)
    #: per disk, True where it is rigid (default: every disk rigid where ND = 0, else none)
    rigid: tuple[bool, ...] = ()
    #: pedestals with a mass: one complex coordinate each, after the disks'
    n_pedestals: int = 0

    def __post_init__(self) -> None:
        if self.n_disk_modes == 0 or not self.rigid:  # ND = 0: all rigid; none said: none rigid
            object.__setattr__(self, "rigid", (self.n_disk_modes == 0,) * self.n_disks)
        assert len(self.rigid) == self.n_disks, "one flag per disk"

    @property
    def elastic(self) -> tuple[int, ...]:
        """The disks with plate modes, in order."""
        return tuple(i for i, rigid in enumerate(self.rigid) if not rigid)

    def elastic_slot(self, i: int) -> int | None:
        """Disk i's place among the elastic disks (their plate blocks), None for a rigid disk."""
        return None if self.rigid[i] else self.elastic.index(i)

    @property
    def n_shaft(self) -> int:
        return self.n_bending + self.n_shear

    @property
    def n(self) -> int:
        return self.n_shaft + len(self.elastic) * self.n_disk_modes + self.n_pedestals

    @property
    def pedestals(self) -> slice:
        """The pedestals' coordinates (the last ones)."""
        return slice(self.n - self.n_pedestals, self.n)

    @property
    def supports(self) -> torch.Tensor:
        """The coordinates the bearings act on: the shaft's, then the pedestals' (index into Z)."""
        return torch.cat([torch.arange(self.n_shaft), torch.arange(self.pedestals.start, self.n)])

    @property
    def bending(self) -> slice:
        return slice(0, self.n_bending)

    @property
    def shear(self) -> slice:
        return slice(self.n_bending, self.n_shaft)

    def disk(self, i: int) -> slice:
        """Disk i's plate coordinates (empty for a rigid disk)."""
        slot = self.elastic_slot(i)
        if slot is None:
            return slice(self.n_shaft, self.n_shaft)
        start = self.n_shaft + slot * self.n_disk_modes
        return slice(start, start + self.n_disk_modes)


def shaft_blocks(layout: DofLayout, shaft: ShaftMatrices, disks: DiskMatrices, masses: RigidBodyMatrices):
    """The shaft-coordinate blocks summed over the substructures (sparse, (B, NS, NS)):
    translational mass M_t, diametral and polar inertia R_d, R_p (the shaft's, every disk's
    rigid-body part and the point masses'), shaft stiffness, and the elastic disks' coupling G
    (B, M_e ND, NS)."""
    L = layout
    ns, nb = (L.n_shaft,) * 2, L.n_bending
    rigid = disks.rigid_body + masses
    Mt = shaft.translational_mass + rigid.translational_mass
    Rd = (shaft.diametral_inertia + rigid.diametral_inertia).placed(0, 0, ns)
    Rp = (shaft.polar_inertia + rigid.polar_inertia).placed(0, 0, ns)
    Ks = shaft.bending_stiffness.placed(0, 0, ns) + shaft.shear_stiffness.placed(nb, nb, ns)
    # disk coupling G (B, M ND, NS), zero on the shear columns
    B = disks.coupling.shape[0]
    G = Sparse.from_dense(disks.coupling.reshape(B, -1, nb), drop_zeros=True)
    return Mt, Rd, Rp, Ks, G.placed(0, 0, (G.shape[0], L.n_shaft))


#: SystemMatrices' speed-split matrices of eq. (17), in the order M, C0, C1, K0, K1, K2
MATRIX_FIELDS = ("mass", "damping", "gyroscopic", "stiffness", "stiffness_1", "stiffness_2")


def at_speeds(C0, C1, K0, K1, K2, omega: torch.Tensor, tables: BearingTables | None = None):
    """C(Omega) = C0 + Omega C1 and K(Omega) = K0 + Omega K1 + Omega^2 K2 (B, S, n, n) at speeds
    omega (B, S) rad/s, plus the tabulated bearings' terms: eq. (17)'s speed dependence, written
    once for the assembled matrices and for any congruence or projection of them."""
    om = omega.to(torch.complex128)[..., None, None]
    C = C0[:, None] + om * C1[:, None]
    K = K0[:, None] + om * K1[:, None] + om**2 * K2[:, None]
    if tables is not None:
        wC, wK = tables.weights(omega)
        units = tables.units.to(torch.complex128)
        C = C + torch.einsum("bsk,bkij->bsij", wC, units)
        K = K + torch.einsum("bsk,bkij->bsij", wK, units)
    return C, K


@dataclass(frozen=True)
class BearingTables:
    """Bearings whose coefficients are tabulated against speed: at each speed eq. (17) gets, per
    bearing b, the difference between its coefficients there and those the speed-independent
    matrices carry (RotorBatch.bearing_k etc.: each table's mean), on its unit matrix
    U_b = Phi_b^T Phi_b (as `bearings.py` weights every bearing):

        C += (dc - j dc_x) U_b,   K += (dk - j dk_x + Omega (dc_x + j dc)) U_b.

    `units` (B', n_bearings, n, n) may be any congruence or projection of the assembled ones
    (transformed); `members` says which members of the batch they belong to (None: all)."""

    units: torch.Tensor
    batch: RotorBatch
    members: tuple[int, ...] | None = None

    def transformed(self, f, members: tuple[int, ...] | None = None) -> BearingTables:
        """The same tables on f(units) (a congruence, a projection), for `members` of this one's."""
        mine = self.members if self.members is not None else tuple(range(len(self.batch)))
        return BearingTables(f(self.units), self.batch, mine if members is None else tuple(mine[i] for i in members))

    def weights(self, omega: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(wC, wK) (B', S, n_bearings) complex at speeds omega (B', S) rad/s."""
        changes = self.batch.bearing_coefficient_changes(omega, self.members).to(torch.complex128)
        dk, dkx, dc, dcx = changes.unbind(-1)  # each a change (delta) of a coefficient
        om = omega.to(torch.complex128)[..., None]
        return dc - 1j * dcx, dk - 1j * dkx + om * (dcx + 1j * dc)


@dataclass(frozen=True)
class SystemMatrices:
    """Eq. (17) for a batch of rotors, split by the power of Omega, with the substructures' own
    matrices it was summed from; built by `assemble` (or `with_matrices`) only.

    The six speed-split matrices are kept sparse (`sparse(field)`, sparse_matrix.Sparse); `mass`,
    `damping`, `gyroscopic`, `stiffness`, `stiffness_1`, `stiffness_2` are their dense (B, N, N)
    tensors, made on first use and kept (a long rotor's sparse solve never asks for them)."""

    layout: DofLayout
    #: M (real symmetric), C0, C1, K0, K1, K2 (complex), in MATRIX_FIELDS' order: each Sparse, or a
    #: dense tensor (`with_matrices`)
    matrices: tuple
    shaft: ShaftMatrices
    disks: DiskMatrices
    bearings: BearingMatrices
    masses: RigidBodyMatrices
    shaft_basis: ShaftBasis  #: the admissible functions Phi_S1, Phi_S2 it was built on
    batch: RotorBatch
    #: bearings tabulated against speed (None: every coefficient constant, in the six matrices)
    bearing_tables: BearingTables | None = None
    _dense: dict = field(default_factory=dict, compare=False, repr=False)

    def sparse(self, name: str) -> Sparse:
        """A speed-split matrix (MATRIX_FIELDS) as Sparse."""
        X = self.matrices[MATRIX_FIELDS.index(name)]
        return X if isinstance(X, Sparse) else Sparse.from_dense(X)

    def dense(self, name: str) -> torch.Tensor:
        """A speed-split matrix (MATRIX_FIELDS) as a dense (B, N, N) tensor (made once)."""
        if name not in self._dense:
            X = self.matrices[MATRIX_FIELDS.index(name)]
            self._dense[name] = X.dense() if isinstance(X, Sparse) else X
        return self._dense[name]

    def finite(self) -> torch.Tensor:
        """(B,) bool: every entry of every speed-split matrix finite (the dense ones where made:
        they are what a dense solve uses, changed in place or not)."""
        checks = [
            torch.isfinite(self._dense[f]).flatten(1).all(1) if f in self._dense else self.sparse(f).finite()
            for f in MATRIX_FIELDS
        ]
        return torch.stack(checks).all(0)

    def with_matrices(self, **changes: torch.Tensor) -> SystemMatrices:
        """The same system with some speed-split matrices replaced (dense (B, N, N) tensors)."""
        matrices = tuple(changes.get(f, X) for f, X in zip(MATRIX_FIELDS, self.matrices))
        kept = {f: X for f, X in self._dense.items() if f not in changes}
        return dataclasses.replace(self, matrices=matrices, _dense=kept)

    @property
    def device(self) -> torch.device:
        X = self.matrices[0]
        return X.values.device if isinstance(X, Sparse) else X.device

    @property
    def mass(self) -> torch.Tensor:
        return self.dense("mass")

    @property
    def damping(self) -> torch.Tensor:  # C0, complex
        return self.dense("damping")

    @property
    def gyroscopic(self) -> torch.Tensor:  # C1, complex
        return self.dense("gyroscopic")

    @property
    def stiffness(self) -> torch.Tensor:  # K0, complex
        return self.dense("stiffness")

    @property
    def stiffness_1(self) -> torch.Tensor:  # K1, complex
        return self.dense("stiffness_1")

    @property
    def stiffness_2(self) -> torch.Tensor:  # K2, complex
        return self.dense("stiffness_2")

    def at(self, omega: torch.Tensor):
        """(M, C, K) at spin speeds omega (rad/s), shape (B, S) or (S,) -> (B, S, N, N)."""
        om = speeds_per_member(omega, len(self.batch), self.device)
        M = self.mass[:, None].to(torch.complex128).expand(-1, om.shape[1], -1, -1)
        C, K = at_speeds(
            self.damping, self.gyroscopic, self.stiffness, self.stiffness_1, self.stiffness_2, om, self.bearing_tables
        )
        return M, C, K

    def disk_radial_shapes(self, disk: int, r) -> torch.Tensor:
        """The plate functions Phi_D(r) of disk `disk` at radii r (P,) m, per member: (B, ND, P)."""
        slot = self.layout.elastic_slot(disk)
        assert slot is not None, "a rigid disk has no plate functions"
        phi = np.stack([self.disks.modes[b][slot].radial(np.asarray(r)) for b in range(len(self.batch))])
        return torch.as_tensor(phi, device=self.device)


def on_supports(layout: DofLayout, X):
    """(..., S, S) on the support coordinates (the shaft's, then the pedestals') as (..., N, N):
    a dense tensor or a Sparse one."""
    idx = layout.supports.to(X.rows.device if isinstance(X, Sparse) else X.device)
    if isinstance(X, Sparse):
        return X.renumbered(idx, idx, (layout.n, layout.n))
    out = X.new_zeros(*X.shape[:-2], layout.n, layout.n)
    out[..., idx[:, None], idx[None, :]] = X
    return out


def assemble(batch: RotorBatch, shaft_basis: ShaftBasis, n_disk_modes: int | None = None) -> SystemMatrices:
    """Build the speed-independent parts of eq. (17) for every rotor of the batch on the shaft
    functions `shaft_basis` and n_disk_modes plate modes per disk (None: the rotors' ND).  Pure:
    choosing the functions (a mesh for a tolerance) is the front door's (analyses/discretise.py)."""
    nd = batch.basis.n_disk_modes if n_disk_modes is None else n_disk_modes
    basis = shaft_basis
    rigid = tuple(disk.rigid for disk in batch.rotors[0].disks)  # the batch shares them (its layout)
    layout = DofLayout(basis.n_bending, basis.n_shear, batch.n_disks, nd, rigid, len(batch.pedestal_bearings))
    shaft = shaft_matrices(batch, basis)
    disks = disk_matrices(batch, basis, nd, layout.elastic)
    bearings = bearing_matrices(batch, basis)
    masses = mass_matrices(batch, basis)
    Mt, Rd, Rp, Ks, G = shaft_blocks(layout, shaft, disks, masses)
    N, d0 = layout.n, layout.n_shaft  # the plate coordinates start after the shaft's
    full = (N, N)
    sh = lambda X: X.placed(0, 0, full)  # noqa: E731  (shaft rows and columns)
    dd = lambda X: Sparse.block_diagonal(X).placed(d0, d0, full)  # noqa: E731  (the plate blocks)
    coupling = G.placed(d0, 0, full) + G.mT.placed(0, d0, full)  # G below the shaft block, G^T beside it
    on = lambda a: on_supports(layout, a)  # noqa: E731
    # the pedestals: a translational mass each (as M_t: 2 j Omega m_p, -Omega^2 m_p), held by k_p, c_p
    Mp = on(bearings.pedestal_mass)
    M = sh(Mt + Rd) + dd(disks.mass) - coupling + Mp
    K0 = sh(Ks) + dd(disks.elastic)
    K2 = sh(Rp - Mt - Rd) + dd(disks.centrifugal) - coupling - Mp
    j = 1j
    br = bearings
    c_direct, k_direct = br.damping + br.pedestal_damping, br.stiffness + br.pedestal_stiffness
    matrices = (
        M,
        on(c_direct.to(torch.complex128) - j * br.cross_damping),
        j * (sh(2 * Mt + 2 * Rd - Rp) + 2 * Mp).to(torch.complex128),
        K0.to(torch.complex128) + on(k_direct.to(torch.complex128) - j * br.cross_stiffness),
        on(br.cross_damping.to(torch.complex128) + j * c_direct),
        K2.to(torch.complex128),
    )
    units = on_supports(layout, bearings.units) if batch.speed_dependent_bearings else None
    return SystemMatrices(
        layout,
        tuple(X.coalesced() for X in matrices),
        shaft=shaft,
        disks=disks,
        bearings=bearings,
        masses=masses,
        shaft_basis=basis,
        batch=batch,
        bearing_tables=BearingTables(units, batch) if units is not None else None,
    )
