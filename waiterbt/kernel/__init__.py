"""The simulator's hot arithmetic in a fixed, written-down order, and its compiled kernel.

Every product of vectors or matrices on the simulator's per-tick paths (the IR frame, the
base's exact step, the guests' step, the collision tests, the follower's slosh trace) is
written as separate, correctly rounded multiplications and additions, summed left to right
over the inner index: ``a[0] * b[0] + a[1] * b[1] + ...``, never NumPy's ``@``, ``dot`` or
``einsum`` (``@`` calls BLAS, whose kernels fuse multiply-adds in an order that depends on
the CPU and the matrix size, docs/benchmarks.md "Issue 27, fourth round"). The same order
can then be compiled: :data:`KERNEL` is :mod:`waiterbt.kernel.compiled` (numba, the ``fast``
extra, ``fastmath`` off, so no multiply-add is fused) when numba is installed and the
environment variable ``WAITERBT_KERNEL`` is not ``python``, else None and the callers use
their NumPy/plain-float forms. Both give the same bits (tests/kernel/).
"""

from __future__ import annotations

import os
from types import ModuleType

import numpy as np


def matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` for small 2-D arrays, summed left to right over the inner index with
    separately rounded products and sums (no BLAS, no fused multiply-add)."""
    out = a[:, 0:1] * b[0:1, :]
    for k in range(1, a.shape[1]):
        out = out + a[:, k : k + 1] * b[k : k + 1, :]
    return out


def _load() -> ModuleType | None:
    if os.environ.get("WAITERBT_KERNEL", "").strip().lower() == "python":
        return None
    try:
        from waiterbt.kernel import compiled
    except ImportError:  # numba not installed: the fallback
        return None
    return compiled


KERNEL: ModuleType | None = _load()
"""The compiled kernel module, or None for the NumPy/plain-float fallback."""

NAME = "numba" if KERNEL is not None else "python"
"""Which path this process runs: ``numba`` or ``python``."""
