"""Composite Gauss-Legendre rules over the shaft sections, batched."""

from __future__ import annotations

from functools import cache

import numpy as np
import torch


@cache
def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1], cached (numpy solves an eigenproblem per call)."""
    t, w = np.polynomial.legendre.leggauss(n)
    t.setflags(write=False)
    w.setflags(write=False)
    return t, w


def section_rule(start: torch.Tensor, end: torch.Tensor, n_sub: int, order: int = 16):
    """Nodes and weights on every section [start, end] (B, n_sec), each split into n_sub equal parts.

    Returns x (B, Q), w (B, Q) and section (B, Q), the section index of each node.
    """
    t, wt = gauss_legendre(order)
    # reference nodes on [0, 1] for n_sub subintervals
    ref = ((np.arange(n_sub)[:, None] + (t[None, :] + 1) / 2) / n_sub).ravel()
    refw = np.tile(wt / 2 / n_sub, n_sub)
    ref_t = torch.tensor(ref, dtype=torch.float64, device=start.device)
    refw_t = torch.tensor(refw, dtype=torch.float64, device=start.device)
    span = end - start
    x = start[..., None] + span[..., None] * ref_t  # (B, n_sec, q)
    w = span[..., None] * refw_t
    n_sec = start.shape[-1]
    section = torch.arange(n_sec, device=start.device).repeat_interleave(len(ref))
    return x.flatten(-2), w.flatten(-2), section.expand(start.shape[0], -1)
