"""Using both cores must not leave the process in a state where other torch calls misbehave.

torch.set_num_threads switches MKL's dynamic threading off process-wide; after that a batched
LU (torch.linalg.solve / inv on a batch of large matrices) can hang on the CPU
(pytorch/pytorch#141358).  The solver's eig workers therefore limit OpenMP per thread instead,
and the reduced solve factorises by Cholesky.  Each check runs in a fresh interpreter with a
timeout, so that a regression fails instead of hanging the suite.
"""

import subprocess
import sys
import textwrap

import pytest
import threadpoolctl
import torch
from conftest import PAPER_ROTOR

import torchrotor as tr

TIMEOUT_S = 120  # each script takes about 5 s here


def _run(script: str):
    code = textwrap.dedent(f"""
        import torch, torchrotor as tr
        rotor = tr.Rotor.from_toml({str(PAPER_ROTOR)!r})
        def batched_lu():
            K = torch.randn(3, 300, 300, dtype=torch.float64)
            K = K @ K.mT + 300 * torch.eye(300)
            x = torch.linalg.solve(K, torch.ones(3, 300, 2, dtype=torch.float64))
            assert (K @ x - 1).abs().max() < 1e-8
    """) + textwrap.dedent(script)
    try:
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"hung for more than {TIMEOUT_S} s")
    assert done.returncode == 0, done.stderr[-2000:]


def test_a_batched_lu_after_a_multi_core_solve_still_works():
    _run("""
        modes = tr.solve([rotor] * 4, rpm=[0.0, 1000.0, 2000.0, 3000.0])   # eig split over workers
        assert torch.isfinite(modes.eigenvalues).all()
        batched_lu()
    """)


def test_the_reduced_solve_of_a_batch_works_after_the_user_sets_threads():
    _run("""
        torch.set_num_threads(torch.get_num_threads())   # enough to trigger the torch bug
        local = rotor.with_basis(family="local", elements_per_span=2)
        rotors = [local.with_value("material.density", f * local.material.density) for f in (1.0, 0.5, 2.0)]
        modes = tr.solve(rotors, rpm=[0.0, 3000.0], cutoff_hz=100.0)
        assert torch.isfinite(modes.eigenvalues).all()
    """)


def test_a_tune_works_after_the_user_sets_threads():
    """The sensitivities' inverse-iteration step solved one batched LU of every (crossing, mode)
    matrix: after torch.set_num_threads (a Lightning training in the same process does it) MKL
    failed in ZLASWP and the process hung in this tune; each matrix is now solved alone."""
    _run(
        """
        import numpy as np
        n = torch.get_num_threads()
        torch.set_num_threads(1)
        torch.set_num_threads(n)
        space = tr.DesignSpace.from_toml(str(PAPER_ROTOR.parent / "design_spaces" / "turbine_generator.toml"))
        design = space.rotor_at([1.75, 1.55, 0.2, 0.38, 0.824, 2.613, 7.971, 2e9, 6.5e5], as_solved=False)
        result = tr.tune(design, {"bearings[each].k": (1e9, 5e9)}, (806.0, 856.0), margin=0.05, max_iterations=3,
                         initial={f"bearings[{i}].k": 4.6e9 for i in range(4)})
        assert len(result.margins_after) > 0
    """.replace("PAPER_ROTOR", f"__import__('pathlib').Path({str(PAPER_ROTOR)!r})")
    )


def test_eig_workers_leave_the_callers_thread_settings_alone(paper_rotor):
    before = torch.get_num_threads(), [i["num_threads"] for i in threadpoolctl.threadpool_info()]
    tr.solve([paper_rotor] * 2, rpm=[0.0, 3000.0])
    after = torch.get_num_threads(), [i["num_threads"] for i in threadpoolctl.threadpool_info()]
    assert after == before
