"""The compiled kernel (numba, the ``fast`` extra): the same sums in the same order as the
fallbacks in waiterbt/world/raycast.py, waiterbt/sim/base.py and waiterbt/motion/slosh.py.

``fastmath=False`` (numba's default, written out): LLVM then neither fuses a product and a
sum into one multiply-add nor reorders sums, so every operation is rounded as NumPy's
elementwise ``*`` and ``+`` round it. ``error_model="numpy"``: a division by zero gives inf
or NaN as in NumPy, not an exception. ``cache=True``: compiled once per machine into
``__pycache__`` (or ``NUMBA_CACHE_DIR``), later processes load it.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_jit = numba.jit(nopython=True, cache=True, fastmath=False, error_model="numpy", nogil=True)


@_jit
def ir_frame(x, y, rays, seg, ep, discs, guest_c, guest_rr, sensors):  # pragma: no cover
    """IRArray.true_ranges after the cull: ``rays`` (R, 8) is d0 d1 o0 o1 off_d off_off dp0
    dp1 per ray; ``seg`` (3, R, S) tt, tu, inv; ``ep`` (2, S) e_perp; ``discs`` (N, 3) the
    near static discs' centre and squared radius; ``guest_rr`` (G, 2) the guests' squared
    radius and squared reach."""
    n_rays = rays.shape[0]
    n_seg = seg.shape[2]
    n_disc = discs.shape[0]
    n_guest = guest_c.shape[0]
    pe = np.empty(n_seg)
    for s in range(n_seg):
        pe[s] = ep[0, s] * x + ep[1, s] * y
    # the circles: the near static discs, then the guests within reach in index order
    cx = np.empty(n_disc + n_guest)
    cy = np.empty(n_disc + n_guest)
    cr2 = np.empty(n_disc + n_guest)
    n = 0
    for i in range(n_disc):
        cx[n], cy[n], cr2[n] = discs[i, 0], discs[i, 1], discs[i, 2]
        n += 1
    for j in range(n_guest):
        r0 = guest_c[j, 0] - x
        r1 = guest_c[j, 1] - y
        if r0 * r0 + r1 * r1 < guest_rr[j, 1]:
            cx[n], cy[n], cr2[n] = guest_c[j, 0], guest_c[j, 1], guest_rr[j, 0]
            n += 1
    per = n_rays // sensors
    out = np.empty(sensors)
    for k in range(sensors):
        out[k] = np.inf
    for r in range(n_rays):
        best = np.inf
        pd = rays[r, 6] * x + rays[r, 7] * y
        for s in range(n_seg):
            inv = seg[2, r, s]
            t = seg[0, r, s] - pe[s] * inv
            u = seg[1, r, s] - pd * inv
            if t >= 0 and u >= 0 and u <= 1 and t < best:
                best = t
        d0, d1, o0, o1 = rays[r, 0], rays[r, 1], rays[r, 2], rays[r, 3]
        off_d, off_off = rays[r, 4], rays[r, 5]
        for i in range(n):
            dz0 = x - cx[i]
            dz1 = y - cy[i]
            bq = (d0 * dz0 + d1 * dz1) + off_d
            q = (2.0 * (o0 * dz0 + o1 * dz1) + ((dz0 * dz0 + dz1 * dz1) - cr2[i])) + off_off
            disc = bq * bq - q
            t = -bq - math.sqrt(disc if disc > 0.0 else 0.0)
            if disc >= 0 and t >= 0 and t < best:
                best = t
        k = r // per
        if best < out[k]:
            out[k] = best
    for k in range(sensors):
        out[k] = out[k] + 0.0
    return out


@_jit
def ir_frames(xs, ys, rays, seg, ep, discs, sensors):  # pragma: no cover
    """:func:`ir_frame` with no guest at each point (xs[i], ys[i]), after their cull: one
    (P, sensors) array, row i what ``ir_frame`` gives at point i."""
    out = np.empty((xs.shape[0], sensors))
    guest_c = np.zeros((0, 2))
    guest_rr = np.zeros((0, 2))
    for i in range(xs.shape[0]):
        out[i] = ir_frame(xs[i], ys[i], rays, seg, ep, discs, guest_c, guest_rr, sensors)
    return out


@_jit
def base_step(m, x, u_term):  # pragma: no cover
    """OmniBase.advance: ``out = m x + u_term`` summed over m's columns left to right, and
    the largest and the last squared rise of rows 4..."""
    rows = m.shape[0]
    out = np.empty((rows, 2))
    for i in range(rows):
        for j in range(2):
            out[i, j] = (
                ((m[i, 0] * x[0, j] + m[i, 1] * x[1, j]) + m[i, 2] * x[2, j]) + m[i, 3] * x[3, j]
            ) + u_term[i, j]
    peak2 = -np.inf
    last2 = 0.0
    for i in range(4, rows):
        last2 = out[i, 0] * out[i, 0] + out[i, 1] * out[i, 1]
        if last2 > peak2:
            peak2 = last2
    return out, peak2, last2


@_jit
def slosh_trace(phis, u0, u1):  # pragma: no cover
    """simulate_slosh's loop: the modal state's first row after each step."""
    steps = phis.shape[0]
    rows = np.empty((steps, 2))
    x00 = x01 = x10 = x11 = 0.0
    for k in range(steps):
        p00, p01, p10, p11 = phis[k, 0, 0], phis[k, 0, 1], phis[k, 1, 0], phis[k, 1, 1]
        n00 = ((p00 * x00 + p01 * x10) + u0[k, 0, 0]) + u1[k, 0, 0]
        n01 = ((p00 * x01 + p01 * x11) + u0[k, 0, 1]) + u1[k, 0, 1]
        n10 = ((p10 * x00 + p11 * x10) + u0[k, 1, 0]) + u1[k, 1, 0]
        n11 = ((p10 * x01 + p11 * x11) + u0[k, 1, 1]) + u1[k, 1, 1]
        x00, x01, x10, x11 = n00, n01, n10, n11
        rows[k, 0] = x00
        rows[k, 1] = x01
    return rows
