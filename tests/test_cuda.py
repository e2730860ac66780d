"""device="cuda": the same answers as the CPU.  Skipped where no CUDA device is present (this
project's development machine has none; benchmarks/gpu.py measures speed on one)."""

import matplotlib
import pytest
import torch

import torchrotor as tr
from torchrotor.modes.types import mode_types
from torchrotor.plots.figures import plot_mode_shapes

matplotlib.use("Agg")
pytestmark = pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device")


@pytest.mark.parametrize("family", ["paper", "local"])
@pytest.mark.parametrize("cutoff_hz", [None, 150.0])
def test_cuda_gives_the_cpu_answer(paper_rotor, family, cutoff_hz):
    rotor = paper_rotor if family == "paper" else paper_rotor.with_basis(family="local", elements_per_span=2)
    rotors = [rotor.with_value("disks[0].rim_radius", r) for r in (1.70, 1.72)]
    rpm = [0.0, 1500.0, 3000.0]
    cpu = tr.solve(rotors, rpm=rpm, cutoff_hz=cutoff_hz).lowest(10, "forward")
    gpu = tr.solve(rotors, rpm=rpm, cutoff_hz=cutoff_hz, device="cuda").lowest(10, "forward")
    assert gpu.eigenvalues.device.type == "cuda"
    rel = (gpu.eigenvalues.cpu() - cpu.eigenvalues).abs() / cpu.eigenvalues.abs()
    assert rel.max() < 1e-9  # float64 on both: round-off, not a different answer
    assert (gpu.damping_ratio.cpu() - cpu.damping_ratio).abs().max() < 1e-9
    assert torch.equal(mode_types(gpu).cpu(), mode_types(cpu))
    assert (gpu.strain_energy_fractions().cpu() - cpu.strain_energy_fractions()).abs().max() < 1e-8
    assert gpu.residual().max() < 1e-6
    x = torch.linspace(0.0, float(rotor.length), 50)
    shapes = gpu.shaft_deflection(x).cpu().abs()
    assert (shapes - cpu.shaft_deflection(x).abs()).abs().max() < 1e-8 * shapes.max()


def test_mode_shape_plot_takes_cuda_modes(paper_rotor, tmp_path):
    modes = tr.solve(paper_rotor, rpm=[0.0], device="cuda")
    plot_mode_shapes([("cuda", modes)], n_modes=3, path=tmp_path / "shapes.png")
    assert (tmp_path / "shapes.png").stat().st_size > 0
