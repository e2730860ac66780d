"""Results: mode shapes, energy split, views, and the CLI."""

import json

import numpy as np
import pytest
import torch
from conftest import PAPER_ROTOR

import torchrotor as tr
from torchrotor import Basis, Bearing, Disk, Material, Rotor, Section
from torchrotor.cli import main
from torchrotor.testing import STEEL


def test_pinned_beam_first_mode_shape_is_a_half_sine():
    L = 2.0
    rotor = Rotor(
        material=STEEL,
        sections=(Section(0.0, L, 0.05),),
        bearings=(Bearing(0.0, 1e13), Bearing(L, 1e13)),
        basis=Basis(30, 30, 0, "paper"),
    )
    first = tr.solve(rotor, rpm=[0.0]).lowest(1, "forward")
    x = torch.linspace(0, L, 41)
    u = first.shaft_deflection(x)[0, 0, 0]
    u = u / u[20]  # real-valued, unit at mid-span
    # exact Timoshenko pinned-pinned mode is sin(pi x / L); the basis converges slowly at
    # supports (about 1/NS1), so 1e-2 is what 30 functions give
    assert u.imag.abs().max() < 1e-9
    assert (u.real - torch.sin(torch.pi * x / L)).abs().max() < 1e-2
    # bending + shear parts add up to the total
    total = first.shaft_deflection(x, "bending") + first.shaft_deflection(x, "shear")
    assert (total - first.shaft_deflection(x)).abs().max() < 1e-14


def test_disk_dominated_mode_on_a_rigid_shaft_has_the_plate_shape():
    stiff = Material(7800.0, 2.1e16, 0.3)
    a, b = 0.05, 0.4
    rotor = Rotor(
        material=stiff,
        sections=(Section(0.0, 0.2, a),),
        disks=(Disk(0.1, a, b, 0.01, material=STEEL),),
        bearings=(Bearing(0.0, 1e14), Bearing(0.2, 1e14)),
        basis=Basis(6, 2, 3, "paper"),
    )
    modes = tr.solve(rotor, rpm=[0.0])
    first = modes.lowest(1, "forward")
    shares = first.strain_energy_fractions()[0, 0, 0]
    assert shares[first.part_names.index("disk_0")] > 0.999  # the disk holds the strain energy
    r = np.linspace(a, b, 30)
    w = first.disk_deflection(0, r)[0, 0, 0].numpy()
    plate = modes.system.disks.modes[0][0].radial(r)[0]  # the first clamped-free mode
    w = w / w[-1] * plate[-1]
    assert np.abs(w - plate).max() < 1e-6 * np.abs(plate).max()


def test_views_follow_eqs_18_and_21(paper_rotor):
    rotor = paper_rotor.with_basis(family="paper", bending=12, shear=4)
    m = tr.solve(rotor, rpm=[3000.0])
    spin = 50.0
    assert torch.allclose(m.shaft_view_hz, m.rotating_hz + spin, atol=1e-12)
    dv = m.disk_view_hz
    assert torch.allclose(dv[..., 0], m.rotating_hz.abs() + spin, atol=1e-12)
    assert torch.allclose(dv[..., 1], (m.rotating_hz.abs() - spin).abs(), atol=1e-12)
    # ordering by |shaft view| and whirl = its sign
    f = m.shaft_view_hz.abs()[0, 0]
    assert torch.all(f[1:] >= f[:-1] - 1e-6)
    assert torch.equal(m.whirl, torch.sign(m.shaft_view_hz))
    fwd, bwd = m.lowest(5, "forward"), m.lowest(5, "backward")
    assert (fwd.shaft_view_hz > 0).all() and (bwd.shaft_view_hz < 0).all()


def test_damping_ratio_and_log_decrement_agree(paper_rotor):
    m = tr.solve(paper_rotor.with_basis(family="paper", bending=12, shear=4), rpm=[0.0]).lowest(10, "forward")
    zeta, delta = m.damping_ratio, m.log_decrement
    # delta = 2 pi zeta / sqrt(1 - zeta^2) for an underdamped mode
    assert torch.allclose(delta, 2 * torch.pi * zeta / torch.sqrt(1 - zeta**2), rtol=1e-10)
    assert (zeta > 0).all()


def test_strain_energy_fractions_sum_to_one(paper_rotor):
    m = tr.solve(paper_rotor.with_basis(family="paper", bending=12, shear=4), rpm=[0.0, 3000.0]).lowest(10, "forward")
    E = m.strain_energy_fractions()
    assert torch.allclose(E.sum(-1), torch.ones((), dtype=torch.float64), atol=1e-12) and (E >= -1e-12).all()
    assert E.shape[-1] == len(m.part_names) == 3 + 4


def test_cli_modes_prints_the_table(capsys):
    assert main(["modes", str(PAPER_ROTOR), "-n", "3"]) == 0
    out = capsys.readouterr().out
    # the converged first frequency (26/10/2 gave 14.8794) and the header naming basis and estimate
    assert "14.6694" in out and "damped" in out and "local basis" in out and "error estimate" in out


def test_cli_json_and_rigid_disks(capsys):
    assert main(["modes", str(PAPER_ROTOR), "--rigid-disks", "--rpm", "0", "-n", "2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["basis"]["disk"] == 0
    # converged, rigid disks (the paper basis's Table 3, ND = 0 row: 14.8902221); the FE check
    # of this number is tests/test_converged_default.py
    assert abs(data["modes"][0]["shaft_view_hz"] - 14.6796108) < 1e-6


def test_cli_bad_file_exits_2_naming_the_field(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(PAPER_ROTOR.read_text().replace("outer_radius = 0.769", "outer_raduis = 0.769", 1))
    assert main(["modes", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "outer_raduis" in err and "bad.toml" in err


def test_cli_missing_file_exits_2(capsys):
    assert main(["modes", "no/such/rotor.toml"]) == 2
    assert "no/such/rotor.toml" in capsys.readouterr().err


def test_cli_tables_prints_ours_beside_the_papers(capsys):
    assert main(["tables", str(PAPER_ROTOR)]) == 0
    out = capsys.readouterr().out
    # Table 1's 26/10/2 row: ours 14.879 Hz under the paper's 15.100, 5.34 % rms apart
    assert out.count("Table") == 3 and "14.879" in out and "15.100" in out and "rms 5.34 %" in out


def test_modes_methods_refuse_bad_arguments_naming_them(paper_rotor):
    modes = tr.solve(paper_rotor, rpm=[0.0])
    with pytest.raises(ValueError, match="whirl = 'sideways': must be 'forward', 'backward', 'both' or None"):
        modes.lowest(3, "sideways")
    with pytest.raises(ValueError, match="n_modes = -1: must be a non-negative integer"):
        modes.lowest(-1)
    assert torch.equal(modes.lowest(5, "both").eigenvalues, modes.lowest(5).eigenvalues)
    with pytest.raises(ValueError, match=r"disk = 7: this rotor has disks 0\.\.3"):
        modes.disk_deflection(7, [1.0])
    with pytest.raises(ValueError, match=r"must lie on disk 0, from its hub 0\.38 to its rim"):
        modes.disk_deflection(0, [0.1, 1.0])
    with pytest.raises(ValueError, match=r"x = \[30\.0\]: must lie on the shaft, \[0, 23\.599\] m"):
        modes.shaft_deflection([0.0, 30.0])
    two = tr.solve([paper_rotor] * 2, rpm=[0.0])  # x (P,) against a batch of two
    with pytest.raises(ValueError, match=r"x = \[30\.0\]: must lie on the shaft"):
        two.shaft_deflection([0.0, 30.0])
    with pytest.raises(ValueError, match=r"x = \[nan\]: must lie on the shaft"):
        modes.shaft_deflection([float("nan")])


def test_rigid_disks_see_the_shaft_view(paper_rotor):
    """The paper (section 5.1): with rigid disks the disk view is the shaft view; eq. (21)
    would add a ghost branch (82.84 Hz beside the 17.16 Hz forward mode at 3000 rpm)."""
    rigid = tr.solve(paper_rotor.rigid_disks(), rpm=[3000.0]).lowest(4, "forward")
    f = rigid.shaft_view_hz.abs()
    assert torch.equal(rigid.disk_view_hz, torch.stack([f, f], dim=-1))
    elastic = tr.solve(paper_rotor, rpm=[3000.0]).lowest(4, "forward")
    w, spin = elastic.rotating_hz.abs(), 50.0
    assert torch.allclose(elastic.disk_view_hz[..., 0], w + spin) and torch.allclose(
        elastic.disk_view_hz[..., 1], (w - spin).abs()
    )
