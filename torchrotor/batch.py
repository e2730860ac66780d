"""RotorBatch: many rotors of one layout as float64 tensors with a leading batch dimension."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import torch

from .model import Rotor, annulus_area, annulus_second_moment, plate_mass, plate_polar_inertia
from .model.speed_tables import RAW, split, split_support
from .units import rad_s_to_rpm
from .validation import RotorValidationError


def _t(values, device) -> torch.Tensor:
    return torch.tensor(values, dtype=torch.float64, device=device)


@dataclass
class RotorBatch:
    """B rotors that share a layout (counts of sections, disks, bearings; basis sizes).

    Every tensor is (B, count) in SI units; `rotors` keeps the validated descriptions.
    """

    rotors: tuple[Rotor, ...]
    device: torch.device = field(default_factory=lambda: torch.device("cpu"))

    def __post_init__(self):
        if not self.rotors:
            raise RotorValidationError("rotors", "[]", "a batch needs at least one rotor")
        for i, r in enumerate(self.rotors):
            journal = next((b for b, bearing in enumerate(r.bearings) if bearing.journal is not None), None)
            if journal is not None:
                raise RotorValidationError(
                    f"rotors[{i}].bearings[{journal}]",
                    "journal",
                    "a journal bearing's coefficients come from the rotor's static equilibrium: pass the rotor"
                    " to the analysis (tr.solve, tr.campbell, ...), or tabulate them with tr.resolve_journals",
                )
        layout = self.rotors[0].layout()
        for i, r in enumerate(self.rotors[1:], start=1):
            if r.layout() != layout:
                raise RotorValidationError(
                    f"rotors[{i}]",
                    r.name or "<rotor>",
                    "has a different layout (counts, basis, options) from rotors[0]",
                )
        dev = self.device = torch.device(self.device)
        R = self.rotors
        self.length = _t([r.length for r in R], dev)
        sec = [[(s.start, s.end, s.outer_radius, s.inner_radius) for s in r.sections] for r in R]
        self.section_start, self.section_end, self.section_outer, self.section_inner = _t(sec, dev).unbind(-1)
        mats = [[r.section_material(i) for i in range(len(r.sections))] for r in R]
        self.section_density = _t([[m.density for m in ms] for ms in mats], dev)
        self.section_youngs = _t([[m.youngs_modulus for m in ms] for ms in mats], dev)
        self.section_shear_modulus = _t([[m.shear_modulus for m in ms] for ms in mats], dev)
        self.section_shear_coefficient = _t([list(r.shear_coefficients()) for r in R], dev)
        nd = len(R[0].disks)
        disk = [[(d.position, d.hub_radius, d.rim_radius, d.thickness) for d in r.disks] for r in R]
        dm = [[r.disk_material(i) for i in range(nd)] for r in R]
        shape = (len(R), nd)
        self.disk_position, self.disk_hub, self.disk_rim, self.disk_thickness = (
            _t(disk, dev).unbind(-1) if nd else [torch.zeros(shape, dtype=torch.float64, device=dev)] * 4
        )
        self.disk_density = _t([[m.density for m in ms] for ms in dm], dev).reshape(shape)
        self.disk_youngs = _t([[m.youngs_modulus for m in ms] for ms in dm], dev).reshape(shape)
        self.disk_poisson = _t([[m.poisson_ratio for m in ms] for ms in dm], dev).reshape(shape)
        nm = len(R[0].masses)
        lumped = [[(m.position, m.mass, m.polar_inertia, m.transverse_inertia) for m in r.masses] for r in R]
        zeros = [torch.zeros((len(R), nm), dtype=torch.float64, device=dev)] * 4
        self.mass_position, self.mass_mass, self.mass_polar_inertia, self.mass_transverse_inertia = (
            _t(lumped, dev).unbind(-1) if nm else zeros
        )
        nb = len(R[0].bearings)
        brg = [[(b.position, *b.reference) for b in r.bearings] for r in R]
        bshape = (len(R), nb)
        cols = _t(brg, dev).unbind(-1) if nb else [torch.zeros(bshape, dtype=torch.float64, device=dev)] * 5
        self.bearing_position, self.bearing_k, self.bearing_k_cross, self.bearing_c, self.bearing_c_cross = cols
        #: True where some bearing's coefficients are tabulated against speed (bearing_k etc. then
        #: hold each table's mean, and `bearing_coefficient_changes` the differences at each speed)
        self.speed_dependent_bearings = any(b.tabulated for r in R for b in r.bearings)
        if self.speed_dependent_bearings:
            self._speed_pieces(dev)
        #: the pedestals with a mass (coordinates of their own), in bearing order: (B, n_pedestals) each,
        #: the mass, the isotropic part of their stiffness and damping (k_xx + k_yy) / 2 ... and the
        #: anisotropic part (B, n_pedestals, 2): ((k_xx - k_yy) / 2, (c_xx - c_yy) / 2)
        self.pedestal_bearings = tuple(i for i, b in enumerate(R[0].bearings) if b.has_pedestal_coordinates)
        peds = [[r.bearings[i].pedestal for i in self.pedestal_bearings] for r in R]
        np_ = len(self.pedestal_bearings)
        cols = [[(p.mass, *p.stiffness_xy, *p.damping_xy) for p in row] for row in peds]
        m, kx, ky, cx, cy = _t(cols, dev).reshape(len(R), np_, 5).unbind(-1)
        (k, _), (dk, _) = split_support(kx, 0.0, 0.0, ky)
        (c, _), (dc, _) = split_support(cx, 0.0, 0.0, cy)
        self.pedestal_mass, self.pedestal_k, self.pedestal_c = m, k, c
        self.pedestal_anisotropy = torch.stack([dk, dc], -1)
        #: (B, n_bearings, 4) the anisotropic parts (dk, dk_x, dc, dc_x) that act on conj(U); zero if isotropic
        self.bearing_anisotropy = _t([[b.anisotropy for b in r.bearings] for r in R], dev).reshape(len(R), nb, 4)
        self.anisotropic_bearings = any(b.anisotropic for r in R for b in r.bearings)

    def check_bearing_speeds(self, omega: torch.Tensor) -> None:
        """Refuse speeds (B, S) rad/s outside a tabulated bearing's table (its outside = 'refuse')."""
        if not self.speed_dependent_bearings:
            return
        rpm = _rpm(omega)
        for b, r in enumerate(self.rotors):
            for i, bearing in enumerate(r.bearings):
                if bearing.tabulated:
                    bearing.table().check(rpm[b], f"bearings[{i}]")

    def _speed_pieces(self, dev: torch.device) -> None:
        """Every bearing's speed table as padded tensors, once: its speeds (B, nb, T), the number of
        its intervals (B, nb) and the cubics (B, nb, 4, 4, T - 1) of SpeedTable.pieces (a bearing
        with constants: one flat piece on [0, 1] rpm)."""
        pieces = [[b.table().pieces() if b.tabulated else _flat(b) for b in r.bearings] for r in self.rotors]
        width = max(len(x) for row in pieces for x, _ in row)
        shape = (len(self.rotors), self.n_bearings)
        x = np.zeros((*shape, width))
        c = np.zeros((*shape, len(RAW), 4, width - 1))
        n = np.zeros(shape, dtype=np.int64)
        for b, row in enumerate(pieces):
            for i, (xs, cs) in enumerate(row):
                x[b, i, : len(xs)], x[b, i, len(xs) :] = xs, xs[-1]  # padded with the last speed: still sorted
                c[b, i, ..., : len(xs) - 1] = cs
                n[b, i] = len(xs) - 1
        self.table_rpm = torch.as_tensor(x, device=dev)
        self.table_intervals = torch.as_tensor(n, device=dev)
        self.table_cubics = torch.as_tensor(c, device=dev)

    def bearing_coefficient_changes(self, omega: torch.Tensor, members: Sequence[int] | None = None) -> torch.Tensor:
        """(B', S, n_bearings, 4): the isotropic parts k, k_cross, c, c_cross of every bearing at
        speeds omega (B', S) rad/s less the speed-independent ones (bearing_k etc.: each table's
        mean), for `members` (None: all B)."""
        iso, _ = self._split_at(omega, members)
        reference = torch.stack([self.bearing_k, self.bearing_k_cross, self.bearing_c, self.bearing_c_cross], -1)
        return iso - reference[self._members(members)][:, None]

    def bearing_anisotropy_changes(self, omega: torch.Tensor, members: Sequence[int] | None = None) -> torch.Tensor:
        """(B', S, n_bearings, 4): the anisotropic parts dk, dk_x, dc, dc_x at speeds omega (B', S)
        less `bearing_anisotropy` (each table's mean; zero for constants)."""
        _, aniso = self._split_at(omega, members)
        return aniso - self.bearing_anisotropy[self._members(members)][:, None]

    def _members(self, members: Sequence[int] | None) -> list[int]:
        return list(range(len(self.rotors))) if members is None else list(members)

    def _split_at(self, omega: torch.Tensor, members: Sequence[int] | None):
        """(isotropic, anisotropic) parts (B', S, n_bearings, 4) each of the tables at omega (split)."""
        iso, aniso = split(self._table_values(omega, members).unbind(-1))  # of (B', S, nb, 8)
        return torch.stack(iso, -1), torch.stack(aniso, -1)

    def _table_values(self, omega: torch.Tensor, members: Sequence[int] | None) -> torch.Tensor:
        """(B', S, n_bearings, 8): every bearing's RAW coefficients at speeds omega (B', S) rad/s.
        Evaluated in torch on the batch's device: each table's PCHIP cubic on the interval holding
        the speed, the speed held at the table's ends (outside = 'hold'; speeds a table refuses were
        refused before any work, check_bearing_speeds)."""
        idx = self._members(members)
        x, n, c = self.table_rpm[idx], self.table_intervals[idx], self.table_cubics[idx]
        last = x.gather(-1, n[..., None])  # (B', nb, 1)
        rpm = rad_s_to_rpm(omega.to(x.device, torch.float64))[:, None, :].expand(-1, x.shape[1], -1)  # (B', nb, S)
        r = torch.minimum(torch.maximum(rpm, x[..., :1]), last)
        k = (torch.searchsorted(x, r.contiguous(), right=True) - 1).clamp(min=0)
        k = torch.minimum(k, n[..., None] - 1)
        dx = r - x.gather(-1, k)
        cubic = c.gather(-1, k[:, :, None, None, :].expand(-1, -1, len(RAW), 4, -1))  # (B', nb, 8 coefficients, 4, S)
        values = ((cubic[:, :, :, 0] * dx[:, :, None] + cubic[:, :, :, 1]) * dx[:, :, None] + cubic[:, :, :, 2]) * dx[
            :, :, None
        ] + cubic[:, :, :, 3]
        return values.permute(0, 3, 1, 2).to(omega.device)

    @classmethod
    def stack(cls, rotors: Sequence[Rotor] | Rotor, device="cpu") -> RotorBatch:
        """One rotor or several of one layout (same counts of sections, disks, bearings and the
        same basis) as batched tensors on `device`."""
        if isinstance(rotors, Rotor):
            rotors = [rotors]
        return cls(tuple(rotors), torch.device(device))

    def __len__(self) -> int:
        return len(self.rotors)

    @property
    def basis(self):
        return self.rotors[0].basis

    @property
    def n_disks(self) -> int:
        return len(self.rotors[0].disks)

    @property
    def n_bearings(self) -> int:
        return len(self.rotors[0].bearings)

    @property
    def n_masses(self) -> int:
        return len(self.rotors[0].masses)

    @property
    def rigid_disks(self) -> tuple[bool, ...]:
        """Per disk: True where it has no plate modes (its `rigid`, or basis.disk = 0): its inertia alone."""
        return self.rotors[0].layout().rigid_disks

    @property
    def elastic_disks(self) -> tuple[int, ...]:
        """The disks that carry plate modes (coordinates of their own in eq. 17), in order."""
        return tuple(i for i, rigid in enumerate(self.rigid_disks) if not rigid)

    @property
    def paper_shear_scaling(self) -> bool:
        return self.rotors[0].paper_shear_scaling

    # derived section properties (B, n_sections), by the parts' own formulas
    @property
    def section_area(self) -> torch.Tensor:
        return annulus_area(self.section_outer, self.section_inner)

    @property
    def section_second_moment(self) -> torch.Tensor:
        return annulus_second_moment(self.section_outer, self.section_inner)

    # rigid-body properties of the disks (B, n_disks), thin-plate kinematics as in the paper
    @property
    def disk_mass(self) -> torch.Tensor:
        return plate_mass(self.disk_density, self.disk_thickness, self.disk_hub, self.disk_rim)

    @property
    def disk_polar_inertia(self) -> torch.Tensor:
        """J_x about the spin axis."""
        return plate_polar_inertia(self.disk_density, self.disk_thickness, self.disk_hub, self.disk_rim)

    @property
    def disk_diametral_inertia(self) -> torch.Tensor:
        """J_y = J_x / 2 (thin plate)."""
        return self.disk_polar_inertia / 2


def _flat(bearing) -> tuple[np.ndarray, np.ndarray]:
    """SpeedTable.pieces of a bearing's constant coefficients (RAW, as the shaft sees them): one
    flat piece on [0, 1] rpm."""
    (kxx, kxy), (kyx, kyy) = bearing.stiffness_matrix
    (cxx, cxy), (cyx, cyy) = bearing.damping_matrix
    c = np.zeros((len(RAW), 4, 1))
    c[:, 3, 0] = (kxx, kxy, cxx, cxy, kyy, kyx, cyy, cyx)
    return np.array([0.0, 1.0]), c


def _rpm(omega: torch.Tensor) -> np.ndarray:
    """Speeds in rad/s as rev/min, on the CPU (the bearings' tables are in rpm)."""
    return rad_s_to_rpm(omega).cpu().numpy()
