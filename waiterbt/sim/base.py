"""The simulated omni base: wheel limits, motor lag, the true motion and the glass on it.

A command (vx, vy) in m/s goes to wheel speeds (:func:`waiterbt.motion.kinematics.inverse_matrix`),
is scaled so no wheel exceeds its limit (:func:`waiterbt.motion.kinematics.saturate`, direction
kept), and the wheels follow it with a first-order lag of time constant ``tau``. All wheels
share ``tau``, so the body velocity follows the saturated command with the same lag. Per axis
the state is ``[p, v, eta, eta']``: position, velocity and the glass's first slosh mode
(:mod:`waiterbt.motion.slosh`) driven by the true acceleration ``(u - v) / tau``. That system is
linear with the command held over a tick, so each tick is one exact matrix step
(:func:`waiterbt.motion.lti.zoh`), and the rise is also evaluated at sub-samples no more than
``sample_s`` apart to catch its peak between ticks.

The step's products are summed in a fixed order, separately rounded (no BLAS ``@``), so the
compiled step (:mod:`waiterbt.kernel`) gives the same bits: row ``i`` of the new state is
``((m[i,0] x[0] + m[i,1] x[1]) + m[i,2] x[2]) + m[i,3] x[3] + u_term[i]``.
"""

from __future__ import annotations

import math

import numpy as np

import waiterbt.kernel as _kernel
from waiterbt.kernel import matmul
from waiterbt.motion.kinematics import forward_matrix, inverse_matrix
from waiterbt.motion.lti import zoh
from waiterbt.motion.slosh import Glass
from waiterbt.robot.profile import WheelConfig

_ADD = np.add


class OmniBase:
    """True motion of the base and of the liquid in its glass (world frame, SI units)."""

    def __init__(
        self,
        wheels: WheelConfig,
        lag_s: float,
        glass: Glass,
        start: tuple[float, float] = (0.0, 0.0),
        sample_s: float = 0.004,
    ):
        self.glass = glass
        self.lag_s = lag_s
        self.sample_s = sample_s
        self.wheel_limit = wheels.max_speed_rad_s
        self.inverse = inverse_matrix(wheels.angles_rad, wheels.radius_m, wheels.base_m)
        self.forward = forward_matrix(wheels.angles_rad, wheels.radius_m, wheels.base_m)
        self._wheel_rows = [(float(a), float(b)) for a, b in self.inverse[:, :2]]
        self.x = np.zeros((4, 2))  # rows p, v, eta, eta'; columns: axes x, y
        self.x[0] = start
        self._position = (float(self.x[0, 0]), float(self.x[0, 1]))
        self.u = np.zeros(2)  # saturated commanded body velocity, m/s
        self._command = (0.0, 0.0, 1.0, 1.0)  # the last command (m/s) and its signs
        self.rise_m = 0.0
        w, z, k = glass.omega1, glass.damping, glass.gain
        if lag_s > 0:
            self._a = np.array(
                [
                    [0.0, 1.0, 0.0, 0.0],
                    [0.0, -1.0 / lag_s, 0.0, 0.0],
                    [0.0, 0.0, 0.0, 1.0],
                    [0.0, k / lag_s, -w * w, -2.0 * z * w],
                ]
            )
            self._b = np.array([[0.0], [1.0 / lag_s], [0.0], [-k / lag_s]])
            static = glass.static_gain / lag_s  # rise = eta - static * (u - v)
            self._rise = np.array([0.0, static, 1.0, 0.0])
            self._rise_u = -static
        else:
            self._a = np.array(
                [[0, 1.0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1.0], [0, 0, -w * w, -2.0 * z * w]]
            )
            self._b = np.zeros((4, 1))
            self._rise = np.array([0.0, 0.0, 1.0, 0.0])
            self._rise_u = 0.0
        self._maps: dict[float, tuple[np.ndarray, np.ndarray, int]] = {}
        self._columns: dict[float, np.ndarray] = {}  # stack_x as (K, 4, 1)
        self._u_key: tuple[np.ndarray | None, np.ndarray | None] = (None, None)
        self._u_term = np.zeros(0)

    @property
    def position(self) -> tuple[float, float]:
        """Row 0 of the state, kept as floats by :meth:`advance` and :meth:`place` (read a
        few times a tick)."""
        return self._position

    def place(self, p: tuple[float, float]) -> None:
        """Put the base at ``p`` (m): the simulator's stop at a contact."""
        self.x[0] = p
        x, y = self.x[0].tolist()
        self._position = (x, y)

    @property
    def velocity(self) -> tuple[float, float]:
        vx, vy = self.x[1].tolist()
        return (vx, vy)

    @property
    def max_speed_m_s(self) -> float:
        """The fastest the base can move in any direction with its wheel limit (m/s), with
        1 % to spare for the sampling of directions."""
        angles = np.linspace(0.0, 2.0 * math.pi, 3600, endpoint=False)
        dirs = np.column_stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)])
        wheels = np.abs(matmul(dirs, self.inverse.T)).max(axis=1)
        return 1.01 * self.wheel_limit / float(wheels.min())

    def wheel_speeds(self, vx: float, vy: float) -> np.ndarray:
        """Wheel speeds in rad/s for a body velocity (no rotation)."""
        return matmul(self.inverse, np.array([[vx], [vy], [0.0]]))[:, 0]

    def command(self, vx: float, vy: float) -> None:
        """Set the commanded body velocity (m/s), scaled down if a wheel would exceed its
        limit. With no motor lag the velocity changes at once, kicking the liquid."""
        command = (vx, vy, math.copysign(1.0, vx), math.copysign(1.0, vy))  # -0.0 is new
        if self.lag_s > 0 and command == self._command:
            return  # most ticks repeat the command: u stays as it is
        self._command = command
        # saturate() in plain floats: one command per tick, three wheels
        peak = max(abs(a * vx + b * vy) for a, b in self._wheel_rows)
        factor = self.wheel_limit / peak if peak > self.wheel_limit else 1.0
        self.u = np.array([vx * factor, vy * factor])
        if self.lag_s == 0:
            self._kick(self.u - self.x[1])
            self.x[1] = self.u

    def _kick(self, dv: np.ndarray) -> None:
        """An instant velocity change ``dv`` (m/s) is an acceleration impulse on the liquid."""
        self.x[3] -= self.glass.gain * dv

    def halt(self) -> None:
        """Stop dead (a collision): velocity to zero at once, and the liquid feels it."""
        self._kick(-self.x[1])
        self.x[1] = 0.0

    def _map(self, dt_s: float) -> tuple[np.ndarray, np.ndarray, int]:
        """Rows 0..3: the state after ``dt_s``; rows 4..: the rise at each sub-sample."""
        maps = self._maps.get(dt_s)
        if maps is None:
            n = max(1, math.ceil(dt_s / self.sample_s - 1e-9))
            phi, gamma = zoh(self._a, self._b, dt_s / n)
            rows_x, rows_u = [], []
            p, g = np.eye(4), np.zeros((4, 1))
            for _ in range(n):
                p, g = matmul(phi, p), matmul(phi, g) + gamma
                rows_x.append(matmul(self._rise[None, :], p)[0])
                rows_u.append(float(matmul(self._rise[None, :], g)[0, 0]) + self._rise_u)
            stack_x = np.vstack([p, np.array(rows_x)])
            stack_u = np.concatenate([g[:, 0], rows_u])
            maps = self._maps[dt_s] = (np.ascontiguousarray(stack_x), stack_u, n)
            self._columns[dt_s] = stack_x[:, :, None].copy()
        return maps

    def advance(self, dt_s: float) -> float:
        """Integrate ``dt_s`` seconds; return the largest rise (m) during the interval."""
        stack_x, stack_u, _ = self._map(dt_s)
        # the command's term is the same tick after tick until the command or dt changes
        key = (self.u, stack_u)
        if key[0] is not self._u_key[0] or key[1] is not self._u_key[1]:
            self._u_key = key
            self._u_term = stack_u[:, None] * self.u
        kernel = _kernel.KERNEL
        if kernel is not None:
            out, peak2, last2 = kernel.base_step(stack_x, self.x, self._u_term)
        else:
            # m x as products (K, 4, 2) summed over the middle axis strictly left to right
            # (accumulate never sums pairwise): ((m0 x0 + m1 x1) + m2 x2) + m3 x3
            out = _ADD.accumulate(self._columns[dt_s] * self.x, axis=1)[:, 3] + self._u_term
            sq = out[4:] * out[4:]
            rise2 = (sq[:, 0] + sq[:, 1]).tolist()
            peak2, last2 = max(rise2), rise2[-1]
        self.x = out[:4]
        x, y = out[0].tolist()
        self._position = (x, y)
        self.rise_m = math.sqrt(last2)
        return math.sqrt(peak2)
