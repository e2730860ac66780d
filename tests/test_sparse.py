"""The sparse path for rotors with many coordinates (torchrotor/sparse_matrix.py, solve/sparse.py):
the same integrals, modes and answers as the dense path, without a dense N x N matrix.
Its cost against the rotor's length is measured in benchmarks/long_train.py."""

from __future__ import annotations

import numpy as np
import pytest
import torch

import torchrotor as tr
import torchrotor.sparse_matrix as sparse_matrix
from torchrotor.modes.error_estimate import reduction_errors
from torchrotor.solve import ModalReduction
from torchrotor.solve.dense import generalized_eigh
from torchrotor.solve.sparse import MemberMatrices, lowest_modes, scaled_mass_extremes
from torchrotor.sparse_matrix import Sparse, wants_sparse
from torchrotor.testing import chained


@pytest.fixture(scope="module")
def paper_system(paper_rotor):
    return tr.discretise(paper_rotor)


@pytest.fixture(scope="module")
def train_2(paper_rotor):
    """Two paper rotors end to end: 8 disks, 8 bearings, 270 coordinates (both paths are cheap)."""
    return tr.discretise(chained(paper_rotor, 2))


def _relative(a: torch.Tensor, b: torch.Tensor) -> float:
    return float((a - b).abs().max() / b.abs().max())


def test_the_gram_of_local_functions_is_the_dense_integral_on_a_few_entries(paper_system):
    basis, batch = paper_system.shaft_basis, paper_system.batch
    x, w, _ = basis.quadrature(batch)
    for f in (basis.bending(x, 2), basis.bending(x, 0), basis.shear(x, 1)):
        dense = torch.einsum("bq,biq,bjq->bij", w, f, f)
        gram = Sparse.gram(w, f)
        assert _relative(gram.dense(), dense) < 1e-14
        assert gram.nnz < 0.2 * f.shape[1] ** 2  # banded (and the two rigid-body rows)


def test_sparse_operations_are_the_dense_ones(paper_system):
    K = paper_system.sparse("stiffness")
    D = K.dense()
    X = torch.randn(1, K.shape[1], 3, dtype=torch.complex128, generator=torch.Generator().manual_seed(0))
    assert _relative(K @ X, D @ X) < 1e-14
    assert _relative(K.mT.dense(), D.transpose(-1, -2)) == 0.0
    assert _relative(torch.as_tensor(K.csr(0).toarray())[None], D) == 0.0
    rows, cols = torch.tensor([5, 2, 40]), torch.tensor([7, 2, 3, 90])
    assert torch.equal(K.select(rows, cols).dense(), D[:, rows][:, :, cols])
    assert torch.equal((K + K).coalesced().dense(), 2 * D)
    assert torch.equal(K.real.dense(), D.real) and torch.equal(K.imag.dense(), D.imag)


def test_lanczos_gives_the_lowest_undamped_modes_of_the_dense_eigh(train_2):
    Kr = train_2.stiffness.real
    hz, psi = generalized_eigh(0.5 * (Kr + Kr.transpose(-1, -2)), train_2.mass)
    member = MemberMatrices(train_2, 0)
    w2, shapes = lowest_modes(member, lambda found: len(found) >= 30, 10)  # grown from 10 to 40
    assert w2.shape[0] >= 30
    lanczos_hz = w2.clamp_min(0).sqrt() / (2 * np.pi)
    # the dense eigh's own round-off on a low mode: eps (w_max / w)^2 / 2 ~ 1e-11 here; 2.6e-12 measured
    assert _relative(lanczos_hz[:30], hz[0, :30]) < 1e-10
    gram = shapes.T @ train_2.mass[0] @ shapes
    assert (gram - torch.eye(gram.shape[0], dtype=gram.dtype)).abs().max() < 1e-12
    # each Lanczos mode is the dense one up to its sign (the frequencies are apart)
    mac = (psi[0, :, :30].T @ train_2.mass[0] @ shapes[:, :30]).diagonal().abs()
    assert (mac - 1).abs().max() < 1e-9


def test_the_mass_check_by_lanczos_is_the_dense_one(train_2):
    M = train_2.mass[0]
    s = M.diagonal().rsqrt()
    w = torch.linalg.eigvalsh(M * s[:, None] * s[None, :])
    lowest, highest = scaled_mass_extremes(train_2.sparse("mass").csr(0))
    assert lowest == pytest.approx(float(w[0]), rel=1e-7)
    assert highest == pytest.approx(float(w[-1]), rel=1e-7)


def _both_paths(system, omega):
    out = []
    for sparse in (False, True):
        reduction = ModalReduction(system, sparse=sparse)
        lam, q, _ = reduction.solve(omega, [None])
        out.append((reduction, lam, reduction_errors(lam, q, omega, system, reduction)))
    return out


@pytest.mark.parametrize("which", ["paper", "train_2"])
def test_the_sparse_and_dense_reductions_give_the_same_modes(which, paper_system, train_2):
    """Where both paths run, the modes below the cutoff agree to 1e-10 (measured 1e-13 on the paper
    rotor, 1e-11 on the train, whose modes come in close pairs), with their error bounds."""
    system = {"paper": paper_system, "train_2": train_2}[which]
    omega = torch.tensor([[0.0, 3000.0 * np.pi / 30]])
    (dense, lam_d, est_d), (sparse, lam_s, est_s) = _both_paths(system, omega)
    assert sparse.sparse is not None and dense.sparse is None
    assert sparse.sizes.tolist() == dense.sizes.tolist()
    assert float(sparse.excluded_hz[0]) == pytest.approx(float(dense.excluded_hz[0]), rel=1e-12)
    f = (lam_d.imag + omega[..., None]).abs() / (2 * np.pi)
    below = f < float(dense.shift_hz[0])
    assert ((lam_s - lam_d).abs() / lam_d.abs())[below].max() < 1e-10
    trusted = below & (est_d < 1e-3)
    assert ((est_s - est_d).abs() / est_d)[trusted].max() < 1e-3


def test_a_free_rotor_takes_either_path_within_the_reductions_accuracy(paper_rotor):
    """No bearings: K_r is singular on the rigid-body modes.  Lanczos about -1 (rad/s)^2 finds them
    exactly; the dense eigh leaves round-off in them, whose Krylov vector adds one direction the
    exact ones do not (37 against 38 here).  So here the paths agree to the reduction's accuracy,
    not to round-off: each path's modes lie within its own error estimate of the full solve's
    (|delta lambda| / |lambda + j Omega|; the rigid-body modes, at 0 Hz, are exact in both)."""
    system = tr.discretise(paper_rotor.replace(bearings=()))
    omega = torch.tensor([[0.0, 3000.0 * np.pi / 30]])
    full = tr.solve(system, omega=omega, cutoff_hz=None).eigenvalues[0]
    for reduction, lam, est in _both_paths(system, omega):
        stationary = (lam + 1j * omega[..., None])[0]
        for s in range(2):
            f = stationary[s].abs() / (2 * np.pi)
            keep = (f < float(reduction.shift_hz[0])) & (f > 1e-3)
            mine = lam[0, s][keep]
            err = (mine[:, None] - full[s][None, :]).abs().min(1).values / stationary[s][keep].abs()
            # (plus the two full solves' round-off at rest, where the projection is exact: 2.4e-10)
            assert (err <= est[0, s][keep] + 1e-9).all()
            assert err.max() < 1e-4  # 2.8e-5 measured at 3000 rpm


def test_a_long_train_is_solved_without_a_dense_matrix(paper_rotor):
    """k = 8 copies (1058 coordinates): the default solve takes the sparse path, never makes a
    dense N x N matrix, and gives the dense path's modes below its cutoff to 1e-10 (1e-12
    measured; past the cutoff, where the basis is not trusted, 1e-9)."""
    rotor = chained(paper_rotor, 8)
    modes = tr.solve(rotor, rpm=[3000.0])
    system = modes.system
    assert wants_sparse(system) and modes.reduction.sparse is not None
    assert not system._dense  # no dense speed-split matrix was made
    omega = modes.omega
    dense = ModalReduction(system, sparse=False)
    lam_d = dense.solve(omega, [None], vectors=False)[0]
    lam_s = modes.reduction.solve(omega, [None], vectors=False)[0]
    below = (lam_d.imag + omega[..., None]).abs() / (2 * np.pi) < float(dense.shift_hz[0])
    assert int(below.sum()) >= 20
    assert ((lam_s - lam_d).abs() / lam_d.abs())[below].max() < 1e-10


def test_a_dense_matrix_that_would_not_fit_is_refused_with_its_size(paper_system, monkeypatch):
    system = tr.discretise(paper_system.batch.rotors[0])  # a fresh one: nothing dense made yet
    monkeypatch.setattr(sparse_matrix, "available_memory_bytes", lambda: 100_000)
    needs = r"a dense \(1, 142, 142\) torch.float64 matrix needs 0.000161 GB and 0.0001 GB"
    with pytest.raises(MemoryError, match=needs):
        system.dense("mass")
    monkeypatch.undo()
    assert system.mass.shape == (1, 142, 142)


def test_the_discretisation_error_estimate_on_sparse_blocks_is_the_dense_one(train_2):
    """error_estimate.mode_errors with the hierarchy's blocks sparse (each T_bb(lambda) by a sparse
    LU) and dense (a batched solve): the same estimates, to round-off of the eigenvalues (an
    estimate is a difference of two terms near lambda's size: 3e-12 absolute measured)."""
    import torchrotor.modes.error_estimate as E

    modes = tr.solve(train_2, rpm=[0.0, 3000.0])
    richer = E.richer_system(train_2)
    a, b = E.embedding(train_2, richer)
    pairs = ((b, a), (b, b), (a, a))
    dense = E.mode_errors(
        modes.eigenvalues, modes.vectors, modes.omega, [E._blocks(richer, r, c, False) for r, c in pairs]
    )
    sparse = E.mode_errors(
        modes.eigenvalues, modes.vectors, modes.omega, [E._blocks(richer, r, c, True) for r, c in pairs]
    )
    assert ((sparse - dense).abs() <= 1e-3 * dense + 1e-10).all()
    assert ((sparse - dense).abs() / dense)[dense > 1e-6].max() < 1e-5  # 4e-7 measured
