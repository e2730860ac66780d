"""One thread policy for every LAPACK call: batched eig spread over the cores (one OpenMP thread
per worker), the small factorisations on one OpenMP thread.
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor

import threadpoolctl
import torch


def one_thread():
    """A context with one OpenMP thread in this thread, for the small dense factorisations
    (eigh, Cholesky) of one or a few matrices: on a small or busy machine a multi-threaded
    LAPACK call there is many times slower than a one-thread one (issue 11: 23 ms against 7 ms
    for a 234 x 234 eigh beside one busy process; 0.17 s against 2 ms right after an eig sweep,
    whose spinning OpenMP threads it competes with)."""
    global _CONTROLLER
    if _CONTROLLER is None:  # finding the libraries reads /proc/self/maps: once
        _CONTROLLER = threadpoolctl.ThreadpoolController()
    return _CONTROLLER.limit(limits=1, user_api="openmp")


_CONTROLLER: threadpoolctl.ThreadpoolController | None = None


_POOL: ThreadPoolExecutor | None = None


_POOL_LOCK = threading.Lock()


def _workers() -> int:
    return max(1, min(os.cpu_count() or 1, torch.get_num_threads()))


def _one_openmp_thread() -> None:
    """Pool initializer: one OpenMP thread in this worker.  OpenMP's thread count is a
    per-thread setting, so LAPACK runs single-threaded here while the caller's threads keep
    theirs.  Not torch.set_num_threads: it also switches MKL's dynamic threading off for the
    whole process, after which a batched LU (torch.linalg.solve / inv on a batch of large
    matrices) can hang or fail (pytorch/pytorch#141358, #142815)."""
    threadpoolctl.threadpool_limits(1, user_api="openmp")


def eig(A: torch.Tensor, workers: int | None = None, vectors: bool = True):
    """torch.linalg.eig over a batch (..., n, n), using every core on the CPU; vectors=False:
    the eigenvalues alone (torch.linalg.eigvals, about half the time) and None.

    LAPACK's geev is sequential per matrix and a batched call does not spread the batch over
    cores, so the batch is split into one chunk per core, each run by a worker thread with
    one OpenMP thread (about 2x on 2 cores, measured in benchmarks/).  On a GPU it is one call.
    """
    workers = workers or _workers()
    flat = A.reshape(-1, *A.shape[-2:])
    call = torch.linalg.eig if vectors else lambda X: (torch.linalg.eigvals(X), None)
    if A.device.type != "cpu":
        return call(A)
    if workers == 1 or flat.shape[0] < 2:
        with one_thread():  # geev is sequential: a thread team only spins
            return call(A)
    global _POOL
    with _POOL_LOCK:
        if _POOL is None or _POOL._max_workers < workers:
            _POOL = ThreadPoolExecutor(workers, thread_name_prefix="torchrotor-eig", initializer=_one_openmp_thread)
        parts = list(_POOL.map(call, flat.tensor_split(workers)))
    lam = torch.cat([p[0] for p in parts]).reshape(A.shape[:-1])
    if not vectors:
        return lam, None
    return lam, torch.cat([p[1] for p in parts if p[1] is not None]).reshape(A.shape)


def solve_each(A: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """x with A[i] x[i] = b[i] over the leading dimensions (A (..., n, n), b (..., n) or
    (..., n, k)), one matrix at a time on one thread: a batched LU (torch.linalg.solve on a batch)
    can hang on the CPU once torch.set_num_threads was called in the process (pytorch/pytorch#141358;
    a Lightning training in the process does it)."""
    flat_A = A.reshape(-1, *A.shape[-2:])
    flat_b = b.reshape(len(flat_A), *b.shape[A.dim() - 2 :])
    out = torch.empty_like(flat_b)
    with one_thread():
        for i in range(len(flat_A)):
            out[i] = torch.linalg.solve(flat_A[i], flat_b[i])
    return out.reshape(b.shape)
