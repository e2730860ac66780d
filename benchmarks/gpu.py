"""Where should each step run?  CPU vs CUDA, side by side: `python benchmarks/gpu.py`.

torch.linalg.eig on CUDA loops one cuSOLVER call per matrix (there is no batched general
eigensolver), while batched eigh exists.  This measures, on the same matrices: assembly,
the full solve (state-space eig), the reduced solve (batched eigh + small eig), and checks
that both devices agree.  Without a GPU it says so and exits 0.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import torchrotor as tr  # noqa: E402


def timed(fn, device, repeat=3):
    fn()
    best = float("inf")
    for _ in range(repeat):
        if device == "cuda":
            torch.cuda.synchronize()
        t0 = time.perf_counter()
        out = fn()
        if device == "cuda":
            torch.cuda.synchronize()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main():
    if not torch.cuda.is_available():
        print("no CUDA device: nothing to measure (run this on a GPU machine)")
        return 0
    print(f"torch {torch.__version__}, {torch.cuda.get_device_name(0)}")
    base = tr.Rotor.from_toml(ROOT / "data" / "turbine_generator.toml")
    for family, rotor in (
        ("paper 26/10/2", base),
        ("local 2/span", base.with_basis(family="local", elements_per_span=2)),
    ):
        rotors = [rotor.with_value("disks[0].rim_radius", 1.70 + 0.002 * i) for i in range(64)]
        rpm = torch.linspace(0, 3000, 16)
        results = {}
        for dev in ("cpu", "cuda"):
            t_asm, system = timed(lambda: tr.discretise(rotors, device=dev), dev, 1)
            t_full, full = timed(lambda: tr.solve(system, rpm=rpm.to(dev)), dev, 2)
            t_red, red = timed(lambda: tr.solve(system, rpm=rpm.to(dev), cutoff_hz=150.0), dev, 2)
            results[dev] = (
                full.lowest(10, "forward").shaft_view_hz.cpu(),
                red.lowest(10, "forward").shaft_view_hz.cpu(),
            )
            print(
                f"[{family}] {dev:4}: assembly {t_asm:7.3f} s, full solve {t_full:7.3f} s,"
                f" reduced solve {t_red:7.3f} s  (64 geometries x 16 speeds, N = {system.layout.n})"
            )
        agree = max(float(((results["cpu"][i] - results["cuda"][i]).abs() / results["cpu"][i]).max()) for i in (0, 1))
        print(f"[{family}] cpu and cuda agree to {agree:.1e} (relative)")
        steps(tr.discretise(rotors), rpm, family)
    return 0


def steps(system, rpm, family):
    """Each step alone on each device, on the same matrices: where should it run?"""
    from torchrotor.solve import StateSpace, eig
    from torchrotor.solve.dense import generalized_eigh
    from torchrotor.units import RAD_S_PER_RPM

    A = StateSpace.of(system).matrix((rpm * RAD_S_PER_RPM).expand(len(system.batch), -1))
    K, M = system.stiffness.real, system.mass
    A_gpu, K_gpu, M_gpu = A.cuda(), K.cuda(), M.cuda()
    for name, cpu_fn, gpu_fn in (
        (f"eig {tuple(A.shape)}", lambda: eig(A), lambda: torch.linalg.eig(A_gpu)),
        (f"generalised eigh {tuple(M.shape)}", lambda: generalized_eigh(K, M), lambda: generalized_eigh(K_gpu, M_gpu)),
    ):
        t_cpu, _ = timed(cpu_fn, "cpu", 1)
        t_gpu, _ = timed(gpu_fn, "cuda", 1)
        print(f"[{family}] step {name}: cpu {t_cpu:.3f} s, cuda {t_gpu:.3f} s, cpu/cuda {t_cpu / t_gpu:.2f}")


if __name__ == "__main__":
    sys.exit(main())
