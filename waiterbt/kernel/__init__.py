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

import importlib.util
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


MODE = os.environ.get("WAITERBT_KERNEL", "").strip().lower() or "auto"
"""``WAITERBT_KERNEL``: ``python`` never loads the kernel, ``numba`` loads it at import,
anything else (``auto``, the default) after :data:`AUTO_AFTER` IR frames in one process."""

AUTO_AFTER = 2000
"""IR frames (320 s of simulation at 0.16 s a frame) before ``auto`` loads the kernel:
loading numba and the kernel costs about 1 s of CPU per process, which a short run never
earns back (docs/benchmarks.md "Issue 27, fourth round"); a sweep's worker pays it once."""

KERNEL: ModuleType | None = None
"""The compiled kernel module once loaded, else None: the NumPy/plain-float fallback.
Callers read it as ``waiterbt.kernel.KERNEL`` at each call (it may change during a run:
both paths give the same bits)."""

NAME = "python"
"""Which path runs now: ``numba`` or ``python``."""

pending = MODE == "auto" and importlib.util.find_spec("numba") is not None
"""Is ``auto`` still counting frames towards loading the kernel?"""
_frames = 0


def load() -> ModuleType | None:
    """Load the compiled kernel now (None, and the fallback stays, without numba)."""
    global KERNEL, NAME, pending
    pending = False
    try:
        from waiterbt.kernel import compiled
    except ImportError:  # numba not installed: the fallback
        return None
    KERNEL, NAME = compiled, "numba"
    return compiled


def frame(n: int = 1) -> None:
    """``n`` more IR frames: ``auto`` loads the kernel at the :data:`AUTO_AFTER`-th."""
    global _frames
    _frames += n
    if _frames >= AUTO_AFTER:
        load()


if MODE == "numba":
    load()
