"""The ``seed`` profile: the report's incremental constant-jerk rule (SPEC section 3, Appendix D).

Each *update* (the report's SMACH state call) changes one velocity component by ``dv`` and then
``dv`` itself by ``step``: ``dv`` grows while the component is at most half-way from where the
ramp started to its target, then shrinks; the component never passes the target, and ``dv``
never falls to zero before it (so a target that is not a multiple of the report's staircase is
still reached, at ``step`` per update at the end). Every ramp starts with ``dv = 0``, as the
report's states reset ``dvx``/``dvy`` on each change of phase.

Updates happen on *slots*: the first at once, the next one ``accel_period_s`` later while the
updated component is speeding up and ``decel_period_s`` later while it slows down (a slot that
changes nothing keeps the previous period). Between slots the velocity is held. With
``manhattan`` the slots alternate X, Y, X, ... (one axis per update, as the report's states
alternate); with ``synchronized`` both axes are updated on every slot with their share of
``step``, so the velocity moves on a straight line in velocity space at ``step`` per update.

Like the report, a ramp confirms its target by slots that change nothing (one per axis with
``manhattan``, one with ``synchronized``) and counts as reached when the last of those slots'
period has elapsed: that is what makes Appendix D's legs last 22 s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Slack (s) when comparing the slot clock with zero, against float drift of summed periods.
CLOCK_SLACK_S = 1e-9


@dataclass(frozen=True)
class SeedProfile:
    """The report's rule: ``step`` m/s per update (its ``j``), update periods in s."""

    step: float = 0.001
    accel_period_s: float = 0.05
    decel_period_s: float = 0.5

    def __post_init__(self) -> None:
        for name in ("step", "accel_period_s", "decel_period_s"):
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise ValueError(f"seed profile {name} must be a positive number, got {value!r}")


class SeedAxis:
    """One velocity component (m/s) ramping from ``start`` to ``target`` by the report's rule."""

    __slots__ = ("start", "target", "step", "dv", "sign", "half", "span", "tol")

    def __init__(self, start: float, target: float, step: float) -> None:
        self.start, self.target, self.step = start, target, step
        self.dv = 0.0
        self.sign = 1.0 if target >= start else -1.0
        self.span = abs(target - start)
        self.half = self.span / 2.0
        self.tol = step * 1e-6

    def update(self, v: float) -> tuple[float, bool]:
        """One update from component ``v``: (new component, whether anything changed)."""
        if abs(self.target - v) <= self.tol:
            return self.target, v != self.target
        if (v - self.start) * self.sign <= self.half:
            self.dv = self.dv + self.step
        else:
            self.dv = self.dv - self.step
            if self.dv < self.step / 2.0:  # never stall short of the target
                self.dv = self.step
        v = v + self.sign * self.dv
        if (v - self.target) * self.sign >= -self.tol:
            v = self.target
        return v, True


class SeedRamp:
    """The seed profile's ramp of both components to a target velocity, on update slots."""

    def __init__(
        self,
        v0: tuple[float, float],
        target: tuple[float, float],
        profile: SeedProfile,
        manhattan: bool,
    ) -> None:
        self.profile = profile
        self.manhattan = manhattan
        self.target = target
        if manhattan:
            sx = sy = profile.step
        else:
            span = math.hypot(target[0] - v0[0], target[1] - v0[1])
            share = profile.step / span if span > 0.0 else 0.0
            sx = max(abs(target[0] - v0[0]) * share, 1e-300)
            sy = max(abs(target[1] - v0[1]) * share, 1e-300)
        self.axes = (SeedAxis(v0[0], target[0], sx), SeedAxis(v0[1], target[1], sy))
        speeding = math.hypot(*target) > math.hypot(*v0)
        self.period = profile.accel_period_s if speeding else profile.decel_period_s
        self.next_in = 0.0  # s until the next slot
        self.axis = 0  # manhattan: the axis of the next slot
        self.idle = 0  # consecutive slots that changed nothing
        self.confirmed = False

    @property
    def slot_due(self) -> bool:
        """True when the next step starts with an update slot."""
        return self.next_in <= CLOCK_SLACK_S

    def advance(self, vx: float, vy: float, dt: float) -> tuple[float, float, bool]:
        """Run the slots falling in the next ``dt`` s: (vx, vy) m/s to hold, and reached."""
        while not self.confirmed and self.next_in <= CLOCK_SLACK_S:
            vx, vy = self._slot(vx, vy)
            self.next_in += self.period
        self.next_in -= dt
        return vx, vy, self.confirmed and self.next_in <= CLOCK_SLACK_S

    def _slot(self, vx: float, vy: float) -> tuple[float, float]:
        p = self.profile
        if self.manhattan:
            ax = self.axes[self.axis]
            old = vx if self.axis == 0 else vy
            new, changed = ax.update(old)
            if changed:
                speeding = abs(new) > abs(old)
                self.period = p.accel_period_s if speeding else p.decel_period_s
            if self.axis == 0:
                vx = new
            else:
                vy = new
            self.axis = 1 - self.axis
            needed = 2
        else:
            nx, cx = self.axes[0].update(vx)
            ny, cy = self.axes[1].update(vy)
            changed = cx or cy
            if changed:
                speeding = math.hypot(nx, ny) > math.hypot(vx, vy)
                self.period = p.accel_period_s if speeding else p.decel_period_s
            vx, vy = nx, ny
            needed = 1
        self.idle = 0 if changed else self.idle + 1
        self.confirmed = self.idle >= needed
        return vx, vy


def seed_stop_distance(speed: float, profile: SeedProfile, hold_factor: float) -> float:
    """Distance (m) the seed rule covers braking from ``speed`` m/s to rest.

    ``hold_factor`` is how many slot periods each value is held: 1 when both axes are updated
    together, 2 with ``manhattan`` (an axis waits for the other axis's slot).
    """
    axis = SeedAxis(abs(speed), 0.0, profile.step)
    v, dist, changed = abs(speed), 0.0, True
    while changed:
        v, changed = axis.update(v)
        dist += v * profile.decel_period_s * hold_factor
    return dist
