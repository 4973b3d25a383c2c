"""Emergency stops from the glass's state (the ``slosh`` profile, docs/motion.md).

The engine keeps a model of what its commands do to the glass: the command ``u`` (held over
each step) drives the base through the motor lag ``v' = (u - v) / tau`` and the true
acceleration ``(u - v) / tau`` drives the first slosh mode (the simulator's own model,
:mod:`waiterbt.motion.slosh`). An emergency stop tries a ladder of jerk-limited stops, from
the hardest to the gentlest, each simulated on that model from the glass's present state
(whatever phase its sloshing is in) until the liquid has had a period to settle, and keeps
the *shortest* one (in distance) whose predicted peak rise stays under :data:`SPARE` times the
freeboard; if none does, the one with the lowest peak.
"""

from __future__ import annotations

import math

import numpy as np

from waiterbt.motion.limits import Limits
from waiterbt.motion.lti import zoh
from waiterbt.motion.slosh import Glass

#: a stop is kept when its predicted peak rise is under this share of the freeboard
SPARE = 0.8
#: rise sub-samples per step in the prediction
SUB = 4
#: the accelerations tried (m/s²); each with jerk phases (``a / j``) of one and of half a
#: slosh period (a jerk phase of a whole period leaves no residual of its own, docs/motion.md)
STOP_ACCELS = (4.0, 3.0, 2.5, 2.0, 1.8, 1.6, 1.4, 1.2, 1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3)
JERK_PHASES = (1.0, 0.5)
#: commands folded into the glass's state at once (one matrix product per this many ticks)
BATCH = 64


class GlassObserver:
    """The base's true velocity and the liquid's mode, per axis, driven by the commands.

    The commands are kept and folded into the state :data:`BATCH` at a time (and before any
    prediction), one matrix product for the lot: the observer costs a list append a tick.
    """

    def __init__(self, glass: Glass, lag_s: float) -> None:
        self.glass = glass
        self.lag_s = max(lag_s, 1e-3)
        w, z, k, tau = glass.omega1, glass.damping, glass.gain, self.lag_s
        self._a = np.array([[-1 / tau, 0.0, 0.0], [0.0, 0.0, 1.0], [k / tau, -w * w, -2 * z * w]])
        self._b = np.array([[1 / tau], [0.0], [-k / tau]])
        self.static = glass.static_gain / tau  # rise = eta - static (u - v)
        self._x = np.zeros((3, 2))  # rows v, eta, eta'; columns x, y
        self._maps: dict[float, tuple] = {}
        self._pending: list[tuple[float, float]] = []
        self._pending_dt = 0.0
        self._batches: dict[tuple[float, int], tuple[np.ndarray, np.ndarray]] = {}

    @property
    def x(self) -> np.ndarray:
        """The state now (rows v, eta, eta'; columns x, y), every command folded in."""
        self._flush()
        return self._x

    @x.setter
    def x(self, value: np.ndarray) -> None:
        self._pending.clear()
        self._x = value

    def maps(self, dt: float) -> tuple:
        found = self._maps.get(dt)
        if found is None:
            subs = [zoh(self._a, self._b, dt * (m + 1) / SUB) for m in range(SUB)]
            found = self._maps[dt] = (subs[-1], subs)
        return found

    def advance(self, u: tuple[float, float], dt: float) -> None:
        """The command ``u`` held for ``dt``."""
        if dt != self._pending_dt:
            self._flush()
            self._pending_dt = dt
        self._pending.append(u)
        if len(self._pending) >= BATCH:
            self._flush()

    def _flush(self) -> None:
        pending = self._pending
        if not pending:
            return
        dt, k = self._pending_dt, len(pending)
        found = self._batches.get((dt, k))
        if found is None:
            (phi, gam), _ = self.maps(dt)
            cols = [gam[:, 0]]
            power = np.eye(3)
            for _ in range(k - 1):
                power = phi @ power
                cols.append(power @ gam[:, 0])
            found = (phi @ power, np.column_stack(cols[::-1]))  # phi^k; phi^(k-1-i) gam
            self._batches[(dt, k)] = found
        phik, stack = found
        self._x = phik @ self._x + stack @ np.array(pending)
        pending.clear()

    def rise(self, x: np.ndarray, u: np.ndarray) -> float:
        r = x[1] - self.static * (u - x[0])
        return math.hypot(float(r[0]), float(r[1]))

    def predict_peak(
        self, commands: list[tuple[float, float]], dt: float, settle_s: float
    ) -> float:
        """The largest rise (m) over ``commands`` (one per step), then at rest ``settle_s``."""
        _, subs = self.maps(dt)
        x = self.x.copy()
        peak = 0.0
        tail = [(0.0, 0.0)] * max(1, math.ceil(settle_s / dt))
        for u in [*commands, *tail]:
            uu = np.array(u)
            for phi, gam in subs:
                xs = phi @ x + gam @ uu[None, :]
                r = xs[1] - self.static * (uu - xs[0])
                peak = max(peak, math.hypot(float(r[0]), float(r[1])))
            x = xs
        return peak


def stop_ladder(speed_limit: float, glass: Glass) -> list[Limits]:
    """The stops tried: every acceleration of :data:`STOP_ACCELS` with each jerk phase."""
    period = glass.period_s
    return [Limits(speed_limit, a, a / (k * period)) for a in STOP_ACCELS for k in JERK_PHASES]
