"""Liquid in an open glass: the first slosh mode as a linear oscillator.

The model and its sources are in docs/motion.md#the-slosh-model.

Per planar axis the wall rise of the first antisymmetric mode obeys

    eta'' + 2 zeta w1 eta' + w1^2 eta = -C (R w1^2 / g) a(t),   C = 2 / (xi1^2 - 1),

and the remaining share of the quasi-static tilt follows the acceleration at once:
``rise = eta - (1 - C) R a / g``. The rise of the glass is the norm of the two axes' rises.
At a constant acceleration the rise settles at ``R a / g``. The glass spills when the rise
exceeds the freeboard; ``peak_ratio`` is the largest rise over the freeboard.

Everything is in SI units: metres, seconds, m/s^2. Discretisations are exact for the input
they assume (a first-order hold for :func:`simulate_slosh`, a zero-order hold for
:class:`SloshState`), so results do not depend on the step beyond that assumption.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

import waiterbt.kernel as _kernel
from waiterbt.motion.lti import foh, zoh

if TYPE_CHECKING:
    from waiterbt.robot.profile import GlassConfig

G = 9.80665  # m/s^2
XI1 = 1.8412  # first zero of J1', the first antisymmetric mode of a cylinder


@dataclass(frozen=True)
class Glass:
    """A cylindrical glass: inner radius, liquid height and freeboard in metres, damping ratio."""

    radius_m: float = 0.035
    fill_m: float = 0.08
    freeboard_m: float = 0.01
    damping: float = 0.01

    @classmethod
    def from_config(cls, cfg: GlassConfig) -> Glass:
        return cls(cfg.radius_m, cfg.fill_m, cfg.freeboard_m, cfg.damping)

    @property
    def omega1(self) -> float:
        """Natural angular frequency of the first mode, rad/s."""
        r = self.radius_m
        return math.sqrt(G * XI1 / r * math.tanh(XI1 * self.fill_m / r))

    @property
    def frequency_hz(self) -> float:
        return self.omega1 / (2.0 * math.pi)

    @property
    def period_s(self) -> float:
        return 2.0 * math.pi / self.omega1

    @property
    def modal_share(self) -> float:
        """``C``: the first mode's share of the quasi-static tilt (about 0.837)."""
        return 2.0 / (XI1 * XI1 - 1.0)

    @property
    def gain(self) -> float:
        """``K = C R w1^2 / g``: input gain of the modal equation, 1/s^2 per m/s^2 of tray."""
        return self.modal_share * self.radius_m * self.omega1**2 / G

    @property
    def static_gain(self) -> float:
        """``(1 - C) R / g``: rise in metres per m/s^2 that follows the acceleration at once."""
        return (1.0 - self.modal_share) * self.radius_m / G

    def modal_system(self) -> tuple[np.ndarray, np.ndarray]:
        """``(A, B)`` of the modal state ``[eta, eta']`` driven by the acceleration."""
        w, z = self.omega1, self.damping
        a = np.array([[0.0, 1.0], [-w * w, -2.0 * z * w]])
        b = np.array([[0.0], [-self.gain]])
        return a, b


def slosh_jerk(accel: float, speed: float, glass: Glass, max_jerk: float = math.inf) -> float:
    """The slosh-tuned jerk (m/s³): its jerk phase lasts ``k`` slosh periods of ``glass``.

    The phase ``tau = k * T1`` uses the smallest whole ``k >= 1`` for which the jerk stays at
    most ``max_jerk``. When the speed change ``speed`` allows the acceleration ``accel`` to be
    reached (``speed >= accel * tau``) the jerk is ``accel / tau``; otherwise the profile's
    acceleration peaks below ``accel`` and the jerk is ``speed / tau²``, which makes that
    shorter, triangular phase last ``tau`` too
    (docs/motion.md#formulas-rest-to-rest-moves-and-stops).
    """
    period = glass.period_s
    k = 1
    while True:
        tau = k * period
        jerk = accel / tau if speed >= accel * tau else speed / (tau * tau)
        if jerk <= max_jerk or k >= 1000:
            return jerk
        k += 1


def simulate_slosh(t: np.ndarray, ax: np.ndarray, ay: np.ndarray, glass: Glass) -> np.ndarray:
    """The rise in metres at every sample of a whole acceleration trace (glass at rest at t[0]).

    ``t`` in seconds (increasing), ``ax``/``ay`` the tray's planar acceleration in m/s^2 at
    those times, taken as linear between samples (exact first-order-hold discretisation).
    """
    t = np.asarray(t, dtype=float)
    acc = np.column_stack([np.asarray(ax, dtype=float), np.asarray(ay, dtype=float)])
    if t.ndim != 1 or acc.shape[0] != t.size:
        raise ValueError("t, ax and ay must be 1-D arrays of the same length")
    n = t.size
    eta = np.zeros((n, 2))
    if n == 0:
        return np.zeros(0)
    a_mat, b_mat = glass.modal_system()
    steps = np.diff(t)
    if np.any(steps <= 0):
        raise ValueError("t must be strictly increasing")
    cache: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    maps = []
    for h in steps.tolist():
        key = round(h, 12)
        if key not in cache:
            cache[key] = foh(a_mat, b_mat, h)
        maps.append(cache[key])
    if maps:
        # the input terms G0 a[k-1] and G1 a[k] of every step at once: each is a column
        # times a row, one product per entry (what ``@`` gives for one term), so only Phi x
        # is left to the loop (docs/benchmarks.md, "Issue 27, third round")
        g0 = np.array([m[1][:, 0] for m in maps])
        g1 = np.array([m[2][:, 0] for m in maps])
        u0 = g0[:, :, None] * acc[:-1, None, :]
        u1 = g1[:, :, None] * acc[1:, None, :]
        # Phi x summed in a fixed order, separately rounded (no BLAS ``@``), so the compiled
        # trace (waiterbt.kernel) gives the same bits: entry (i, j) of the new state is
        # ((phi[i,0] x[0,j] + phi[i,1] x[1,j]) + u0[i,j]) + u1[i,j]
        kernel = _kernel.KERNEL
        if kernel is not None:
            phis = np.array([m[0] for m in maps])
            eta[1:] = kernel.slosh_trace(phis, u0, u1)
        else:
            eta[1:] = _trace(maps, u0.tolist(), u1.tolist())
    rise = eta - glass.static_gain * acc
    return np.hypot(rise[:, 0], rise[:, 1])


def _trace(maps: list, u0: list, u1: list) -> list:
    """The modal state's first row after each step, in plain floats (2 x 2 state)."""
    phis: dict[int, tuple[float, float, float, float]] = {}
    x00 = x01 = x10 = x11 = 0.0  # rows: eta, eta'; columns: axes x, y
    rows = []
    for (phi, _, _), (a0, a1), (b0, b1) in zip(maps, u0, u1):
        p = phis.get(id(phi))
        if p is None:
            p = phis[id(phi)] = tuple(phi.ravel().tolist())
        p00, p01, p10, p11 = p
        x00, x01, x10, x11 = (
            ((p00 * x00 + p01 * x10) + a0[0]) + b0[0],
            ((p00 * x01 + p01 * x11) + a0[1]) + b0[1],
            ((p10 * x00 + p11 * x10) + a1[0]) + b1[0],
            ((p10 * x01 + p11 * x11) + a1[1]) + b1[1],
        )
        rows.append((x00, x01))
    return rows


@dataclass
class SloshState:
    """The liquid in one glass, stepped one interval at a time.

    :meth:`step` takes the tray's planar acceleration in m/s^2, held constant over ``dt_s``,
    and returns the rise in metres at the end of the interval.
    """

    glass: Glass
    state: np.ndarray = field(default_factory=lambda: np.zeros((2, 2)))  # [eta, eta'] x axes
    rise_m: float = 0.0
    peak_m: float = 0.0
    _maps: dict[float, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict, repr=False)

    def step(self, ax: float, ay: float, dt_s: float) -> float:
        maps = self._maps.get(dt_s)
        if maps is None:
            maps = self._maps[dt_s] = zoh(*self.glass.modal_system(), dt_s)
        phi, gamma = maps
        # Phi x + Gamma a in the fixed order of simulate_slosh (no BLAS ``@``)
        acc = np.array([ax, ay])
        x = self.state
        self.state = (phi[:, 0:1] * x[0] + phi[:, 1:2] * x[1]) + gamma[:, 0:1] * acc
        static = self.glass.static_gain
        self.rise_m = math.hypot(self.state[0, 0] - static * ax, self.state[0, 1] - static * ay)
        self.peak_m = max(self.peak_m, self.rise_m)
        return self.rise_m

    @property
    def ratio(self) -> float:
        """Current rise over the freeboard."""
        return self.rise_m / self.glass.freeboard_m

    @property
    def peak_ratio(self) -> float:
        return self.peak_m / self.glass.freeboard_m

    @property
    def spilled(self) -> bool:
        return self.peak_m > self.glass.freeboard_m
