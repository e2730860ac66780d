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
recombines them.  docs/theory.md derives every block from the energies.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from .basis import ShaftBasis
from .batch import RotorBatch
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


def blockdiag(blocks: torch.Tensor) -> torch.Tensor:
    """(B, M, n, n) -> (B, M n, M n)."""
    B, M, n, _ = blocks.shape
    out = blocks.new_zeros(B, M * n, M * n)
    for i in range(M):
        out[:, i * n : (i + 1) * n, i * n : (i + 1) * n] = blocks[:, i]
    return out


def shaft_blocks(layout: DofLayout, shaft: ShaftMatrices, disks: DiskMatrices, masses: RigidBodyMatrices):
    """The shaft-coordinate blocks summed over the substructures: translational mass M_t,
    diametral and polar inertia R_d, R_p (the shaft's, every disk's rigid-body part and the point
    masses'), shaft stiffness, and the elastic disks' coupling G (B, M_e ND, NS)."""
    L = layout
    rigid = disks.rigid_body + masses
    Mt = shaft.translational_mass + rigid.translational_mass
    Rd = torch.zeros_like(Mt)
    Rp = torch.zeros_like(Mt)
    Rd[:, L.bending, L.bending] = shaft.diametral_inertia + rigid.diametral_inertia
    Rp[:, L.bending, L.bending] = shaft.polar_inertia + rigid.polar_inertia
    Ks = torch.zeros_like(Mt)
    Ks[:, L.bending, L.bending] = shaft.bending_stiffness
    Ks[:, L.shear, L.shear] = shaft.shear_stiffness
    # disk coupling G (B, M ND, NS), zero on the shear columns
    B = Mt.shape[0]
    G = Mt.new_zeros(B, len(L.elastic) * L.n_disk_modes, L.n_shaft)
    G[:, :, L.bending] = disks.coupling.reshape(B, -1, L.n_bending)
    return Mt, Rd, Rp, Ks, G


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
    """Eq. (17) for a batch of rotors, split by the power of Omega (B, N, N), with the
    substructures' own matrices it was summed from; built by `assemble` only."""

    layout: DofLayout
    mass: torch.Tensor  # real symmetric
    damping: torch.Tensor  # C0, complex
    gyroscopic: torch.Tensor  # C1, complex
    stiffness: torch.Tensor  # K0, complex
    stiffness_1: torch.Tensor  # K1, complex
    stiffness_2: torch.Tensor  # K2, complex
    shaft: ShaftMatrices
    disks: DiskMatrices
    bearings: BearingMatrices
    masses: RigidBodyMatrices
    shaft_basis: ShaftBasis  #: the admissible functions Phi_S1, Phi_S2 it was built on
    batch: RotorBatch
    #: bearings tabulated against speed (None: every coefficient constant, in the six matrices)
    bearing_tables: BearingTables | None = None

    def at(self, omega: torch.Tensor):
        """(M, C, K) at spin speeds omega (rad/s), shape (B, S) or (S,) -> (B, S, N, N)."""
        om = speeds_per_member(omega, len(self.batch), self.mass.device)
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
        return torch.as_tensor(phi, device=self.mass.device)


def on_supports(layout: DofLayout, X: torch.Tensor) -> torch.Tensor:
    """(..., S, S) on the support coordinates (the shaft's, then the pedestals') as (..., N, N)."""
    idx = layout.supports.to(X.device)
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
    B, N, ns = len(batch), layout.n, layout.n_shaft
    real = lambda: Mt.new_zeros(B, N, N)  # noqa: E731
    M, K0, K2 = real(), real(), real()
    sh, dd = slice(0, ns), slice(ns, layout.pedestals.start)
    M[:, sh, sh] = Mt + Rd
    M[:, dd, dd] = blockdiag(disks.mass)
    M[:, dd, sh] = -G
    M[:, sh, dd] = -G.transpose(1, 2)
    K0[:, sh, sh] = Ks
    K0[:, dd, dd] = blockdiag(disks.elastic)
    K2[:, sh, sh] = -Mt + Rp - Rd
    K2[:, dd, dd] = blockdiag(disks.centrifugal)
    K2[:, dd, sh] = -G
    K2[:, sh, dd] = -G.transpose(1, 2)
    # the pedestals: a translational mass each (as M_t: 2 j Omega m_p, -Omega^2 m_p), held by k_p, c_p
    Mp = on_supports(layout, bearings.pedestal_mass)
    M, K2 = M + Mp, K2 - Mp
    j = 1j
    cplx = lambda a: a.to(torch.complex128)  # noqa: E731
    big = lambda a: torch.nn.functional.pad(a, (0, N - ns, 0, N - ns))  # noqa: E731
    on = lambda a: on_supports(layout, a)  # noqa: E731
    br = bearings
    c_direct, k_direct = br.damping + br.pedestal_damping, br.stiffness + br.pedestal_stiffness
    return SystemMatrices(
        layout,
        mass=M,
        damping=on(cplx(c_direct) - j * br.cross_damping),
        gyroscopic=j * cplx(big(2 * Mt + 2 * Rd - Rp) + 2 * Mp),
        stiffness=cplx(K0) + on(cplx(k_direct) - j * br.cross_stiffness),
        stiffness_1=on(cplx(br.cross_damping) + j * c_direct),
        stiffness_2=cplx(K2),
        shaft=shaft,
        disks=disks,
        bearings=bearings,
        masses=masses,
        shaft_basis=basis,
        batch=batch,
        bearing_tables=BearingTables(on(bearings.units), batch) if batch.speed_dependent_bearings else None,
    )
