"""Batched sparse matrices with one pattern for the batch: how eq. (17) is assembled.

In the local basis a shaft function lives on one or two elements and a disk, bearing or point
mass couples only the functions that are not zero at its point, so every matrix of eq. (17) has
O(N) entries; the members of a batch share the mesh's topology, so they share where the entries
sit and differ only in their values.  `Sparse` holds (rows, cols) once and values (B, nnz);
repeated positions add.  Every substructure's integrals are made here (`Sparse.gram`: a quadrature
over the functions that are not zero at each point), assembly.py places and sums them, and a
dense (B, N, N) tensor is made only where a dense algorithm asks for it (`dense()`); the sparse
solve takes one member's CSR matrix (`csr(b)`).  A global basis (the paper's cosines) is dense:
its integrals are made dense and kept with the full pattern.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import torch

#: coordinates from which the reduction's algebra is sparse (measured on trains of paper rotors:
#: at 282 coordinates the dense solve took 0.24 s and the sparse one 0.32 s; at 530, 0.71 s and 0.42 s)
SPARSE_FROM = 400
#: a gram whose points see more than this share of the functions is made dense (a global basis)
DENSE_SHARE = 0.25


@dataclass(frozen=True)
class Sparse:
    """(B, n, m) matrices: member b's entry k is values[b, k] at (rows[k], cols[k]); repeated
    positions add (module docstring)."""

    rows: torch.Tensor  # (nnz,) int64
    cols: torch.Tensor  # (nnz,) int64
    values: torch.Tensor  # (B, nnz)
    shape: tuple[int, int]

    # -- making ---------------------------------------------------------------------------------
    @classmethod
    def from_dense(cls, X: torch.Tensor, drop_zeros: bool = False) -> Sparse:
        """X (B, n, m) with the full pattern, or (drop_zeros) without the entries zero in every member."""
        B, n, m = X.shape
        if drop_zeros:
            rows, cols = torch.nonzero((X != 0).any(0), as_tuple=True)
            return cls(rows, cols, X[:, rows, cols], (n, m))
        r = torch.arange(n, device=X.device)
        c = torch.arange(m, device=X.device)
        return cls(r.repeat_interleave(m), c.repeat(n), X.reshape(B, n * m), (n, m))

    @classmethod
    def zeros(cls, B: int, n: int, m: int, like: torch.Tensor) -> Sparse:
        empty = torch.zeros(0, dtype=torch.int64, device=like.device)
        return cls(empty, empty, like.new_zeros(B, 0), (n, m))

    @classmethod
    def gram(cls, weight: torch.Tensor, a: torch.Tensor, b: torch.Tensor | None = None) -> Sparse:
        """sum_q weight_q a_iq b_jq: weight (B, Q), a (B, n, Q), b (B, m, Q) (default a) -> (B, n, m),
        on the pairs of functions that are not zero together at a point."""
        b = a if b is None else b
        B, n, Q = a.shape
        m = b.shape[1]
        ia, va = _active(a)
        ib, vb = _active(b)
        if ia.shape[0] > DENSE_SHARE * n or ib.shape[0] > DENSE_SHARE * m:
            return cls.from_dense(torch.einsum("bq,biq,bjq->bij", weight, a, b))
        A, A2 = ia.shape[0], ib.shape[0]
        rows = ia[:, None, :].expand(A, A2, Q).reshape(-1)
        cols = ib[None, :, :].expand(A, A2, Q).reshape(-1)
        values = (weight[:, None, None, :] * va[:, :, None, :] * vb[:, None, :, :]).reshape(B, -1)
        return cls(rows, cols, values, (n, m)).coalesced()

    @classmethod
    def block_diagonal(cls, blocks: torch.Tensor) -> Sparse:
        """(B, K, n, n) -> (B, K n, K n)."""
        B, K, n, _ = blocks.shape
        r = torch.arange(n, device=blocks.device)
        k = torch.arange(K, device=blocks.device)
        rows = (k[:, None, None] * n + r[None, :, None]).expand(K, n, n).reshape(-1)
        cols = (k[:, None, None] * n + r[None, None, :]).expand(K, n, n).reshape(-1)
        return cls(rows, cols, blocks.reshape(B, -1), (K * n, K * n))

    # -- arithmetic -----------------------------------------------------------------------------
    def __add__(self, other: Sparse) -> Sparse:
        assert self.shape == other.shape, f"shapes {self.shape} and {other.shape}"
        dtype = torch.promote_types(self.values.dtype, other.values.dtype)
        values = torch.cat([self.values.to(dtype), other.values.to(dtype)], dim=1)
        return Sparse(torch.cat([self.rows, other.rows]), torch.cat([self.cols, other.cols]), values, self.shape)

    def __neg__(self) -> Sparse:
        return self.with_values(-self.values)

    def __sub__(self, other: Sparse) -> Sparse:
        return self + (-other)

    def __mul__(self, factor) -> Sparse:
        """A number, or one per member (B,)."""
        if isinstance(factor, torch.Tensor) and factor.dim() == 1:
            factor = factor[:, None]
        return self.with_values(self.values * factor)

    __rmul__ = __mul__

    def with_values(self, values: torch.Tensor) -> Sparse:
        return Sparse(self.rows, self.cols, values, self.shape)

    def to(self, dtype: torch.dtype) -> Sparse:
        return self.with_values(self.values.to(dtype))

    @property
    def real(self) -> Sparse:
        return self.with_values(self.values.real) if self.values.is_complex() else self

    @property
    def imag(self) -> Sparse:
        return self.with_values(self.values.imag if self.values.is_complex() else torch.zeros_like(self.values))

    @property
    def mT(self) -> Sparse:
        """The transpose of every member."""
        return Sparse(self.cols, self.rows, self.values, (self.shape[1], self.shape[0]))

    def renumbered(self, rows: torch.Tensor, cols: torch.Tensor, shape: tuple[int, int]) -> Sparse:
        """The same entries in a larger numbering: old row i becomes rows[i], old column j cols[j]."""
        return Sparse(rows[self.rows], cols[self.cols], self.values, shape)

    def placed(self, row: int, col: int, shape: tuple[int, int]) -> Sparse:
        """Embedded at (row, col) of a (shape) matrix."""
        n, m = self.shape
        dev = self.rows.device
        return self.renumbered(torch.arange(n, device=dev) + row, torch.arange(m, device=dev) + col, shape)

    def select(self, rows: torch.Tensor, cols: torch.Tensor) -> Sparse:
        """The (rows, cols) block, renumbered 0.. in the order given."""
        dev = self.rows.device
        new_row = torch.full((self.shape[0],), -1, dtype=torch.int64, device=dev)
        new_col = torch.full((self.shape[1],), -1, dtype=torch.int64, device=dev)
        new_row[rows] = torch.arange(len(rows), device=dev)
        new_col[cols] = torch.arange(len(cols), device=dev)
        r, c = new_row[self.rows], new_col[self.cols]
        keep = (r >= 0) & (c >= 0)
        return Sparse(r[keep], c[keep], self.values[:, keep], (len(rows), len(cols)))

    def coalesced(self) -> Sparse:
        """Each position once (repeated ones summed), in row-major order."""
        key = self.rows * self.shape[1] + self.cols
        unique, inverse = torch.unique(key, sorted=True, return_inverse=True)
        values = self.values.new_zeros(self.values.shape[0], len(unique)).index_add_(1, inverse, self.values)
        return Sparse(unique // self.shape[1], unique % self.shape[1], values, self.shape)

    # -- using ----------------------------------------------------------------------------------
    def dense(self) -> torch.Tensor:
        """(B, n, m); refused (MemoryError, with the estimate) where it would not fit in memory."""
        B = self.values.shape[0]
        n, m = self.shape
        check_fits(B * n * m * self.values.element_size(), f"a dense ({B}, {n}, {m}) {self.values.dtype} matrix")
        out = self.values.new_zeros(B, n * m)
        out.index_add_(1, self.rows * m + self.cols, self.values)
        return out.reshape(B, n, m)

    def csr(self, b: int) -> sp.csr_matrix:
        """Member b as a scipy CSR matrix (repeated positions summed)."""
        v = self.values[b].detach().cpu().numpy()
        r, c = self.rows.cpu().numpy(), self.cols.cpu().numpy()
        return sp.csr_matrix((v, (r, c)), shape=self.shape)

    def __matmul__(self, X: torch.Tensor) -> torch.Tensor:
        """Every member times X (B, m, k) -> (B, n, k) (on the CPU by scipy's CSR product, member by
        member: no (nnz, k) intermediate)."""
        dtype = torch.promote_types(self.values.dtype, X.dtype)
        if X.device.type == "cpu":
            each = [self.csr(b) @ X[b].detach().numpy() for b in range(self.batch_size)]
            return torch.as_tensor(np.stack(each)).to(dtype)
        B, k = self.values.shape[0], X.shape[-1]
        out = torch.zeros(B, self.shape[0], k, dtype=dtype, device=X.device)
        products = self.values.to(dtype)[:, :, None] * X.to(dtype)[:, self.cols, :]
        return out.index_add_(1, self.rows, products)

    def finite(self) -> torch.Tensor:
        """(B,) bool: every entry of the member finite."""
        return torch.isfinite(self.values).all(1)

    @property
    def nnz(self) -> int:
        return int(self.rows.numel())

    @property
    def batch_size(self) -> int:
        return int(self.values.shape[0])


def wants_sparse(system, sparse: bool | None = None) -> bool:
    """Whether `system`'s reduction uses the sparse algebra: `sparse` if said, else for a local
    basis on the CPU with at least SPARSE_FROM coordinates."""
    if sparse is not None:
        return bool(sparse)
    local = getattr(system.shaft_basis, "family", None) == "local"
    return local and system.device.type == "cpu" and system.layout.n >= SPARSE_FROM


def available_memory_bytes() -> int:
    """The memory the system can still give (Linux: /proc/meminfo's MemAvailable), else a large number."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 1 << 62


def check_fits(nbytes: int, what: str) -> None:
    """Refuse, before allocating, an array of nbytes that would not fit in the memory left."""
    free = available_memory_bytes()
    if nbytes > free:
        raise MemoryError(
            f"{what} needs {nbytes / 1e9:.3g} GB and {free / 1e9:.3g} GB of memory is available: the rotor has "
            f"too many coordinates for this dense analysis (the default reduced solve and Campbell diagram keep "
            f"its matrices sparse; fewer elements per span, basis.tolerance, or fewer rotors per batch help)"
        )


def _active(a: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The functions not zero at each point (in any member): indices (A, Q) and their values
    (B, A, Q), A the most at any point (padded with a zero-valued function)."""
    nonzero = (a != 0).any(0)  # (n, Q)
    A = max(1, int(nonzero.sum(0).max())) if a.shape[-1] else 1
    order = torch.argsort((~nonzero).to(torch.int8), dim=0, stable=True)[:A]  # active ones first
    return order, a.gather(1, order[None].expand(a.shape[0], -1, -1))
