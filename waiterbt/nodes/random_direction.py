"""``random_direction``: draw one of the eight directions until a free one is found."""

from __future__ import annotations

import math
from typing import Any

from py_trees.common import Access, Status

from waiterbt.bt.hold import ClearRules
from waiterbt.core.params import Param
from waiterbt.nodes.base import Leaf
from waiterbt.nodes.run_context import MissionContext

#: with ``hemmed_in: clearest``, this many blocked draws in a row (about eight of the eight
#: directions' worth) make the robot hemmed in: it takes the clearest way out
HEMMED_DRAWS = 8
#: ... if that way is clear beyond the guards' range by this much (m)
CLEAREST_SPARE_M = 0.15


class RandomDirection(Leaf):
    """Start of the cocktail loop: choose a free direction at random.

    The report's Start state: docs/report.md#35-the-cocktail-state-machine.

    Reads: the IR ranges of the latest observation (``sensors: cover`` takes the minimum
    over the sensors covering the heading, from the robot profile; ``report`` uses the
    report's table, docs/robot.md#directions) and the run's random generator (seeded by the mission
    seed). Commands: nothing (the robot stands still). Writes ``direction`` (1..8) on the
    run's blackboard.

    RUNNING during the warm-up (``warmup`` ticks, the first time only) and while it averages
    ``samples`` readings of the drawn direction. A direction is accepted when its averaged
    range exceeds ``clear_range`` (inf counts as free, NaN never does) -> SUCCESS. A blocked
    direction is drawn again (``fallback: redraw``) or replaced by forward, direction 3
    (``fallback: forward``, the report's behaviour: it then relied on the e-stop). With
    ``max_draws: 0`` (the default) it keeps drawing while everything is blocked -- a waiter
    hemmed in by guests waits for a way to open; otherwise FAILURE after ``max_draws``
    blocked draws. With ``hemmed_in: clearest`` (on in ``missions/cocktail.yaml``), after 8
    blocked draws in a row it takes the clearest of the eight directions the guards allow
    instead -- the longest free distance along the guards' corridor, never straight back the
    way the last such choice went unless nothing else is clear -- if that is more than the
    guards' range plus 0.15 m (trace: ``random_direction: hemmed in: the clearest way
    0.52 m``): the short moves that follow take the robot out of the pocket
    (``docs/navigation.md#a-roam-never-hemmed-in``).

    With an ``estop_guard`` in the tree, a direction is drawn only among those the guard
    would let the robot take (its :class:`~waiterbt.robot.corridor.ClearRule`, the same rule
    it stops the robot by): a direction its corridor already blocks is never accepted, so the
    roam does not start a move the guard stops at once. When the guard blocks every
    direction (a guest right beside the robot) it draws nothing and waits, saying so; the
    runner ends a run that waits like this for its hold limit as ``held``
    (``docs/outcomes.md``).
    """

    TYPE = "random_direction"
    #: the runner's hold watch counts a roam that keeps drawing as no progress (outcome.py)
    EXPECTS_PROGRESS = True
    SUMMARY = "draw directions 1..8 at random until one is free; writes 'direction'"
    PARAMS = (
        Param("warmup", "int", default=50, min=0, doc="ticks to let the IR array warm up (once)"),
        Param("samples", "int", default=3, min=1, max=100, doc="readings averaged per draw"),
        Param(
            "clear_range",
            "float",
            "m",
            0.8,
            "a direction is free when its averaged range exceeds this",
            min=0.0,
            exclusive_min=True,
        ),
        Param(
            "sensors",
            "choice",
            default="cover",
            choices=("cover", "report"),
            doc="min over covering sensors, or the report's table",
        ),
        Param(
            "fallback",
            "choice",
            default="redraw",
            choices=("redraw", "forward"),
            doc="on a blocked draw: draw again, or go forward (the report)",
        ),
        Param("max_draws", "int", default=0, min=0, doc="blocked draws before FAILURE (0: never)"),
        Param(
            "hemmed_in",
            "choice",
            default="wait",
            choices=("wait", "clearest"),
            doc="nothing clear beyond clear_range: keep drawing, or take the clearest way out",
        ),
    )

    def __init__(
        self,
        name: str,
        warmup: int,
        samples: int,
        clear_range: float,
        sensors: str,
        fallback: str,
        max_draws: int,
        hemmed_in: str = "wait",
    ):
        super().__init__(name)
        self.warmup_ticks = warmup
        self.samples = samples
        self.clear_range_m = clear_range
        self.sensors = sensors
        self.fallback = fallback
        self.max_draws = max_draws
        self.hemmed_in_mode = hemmed_in
        self.last_way: int | None = None  # the last way out chosen when hemmed in
        self.warmup_left = warmup
        self.drawn = 0  # the direction being sampled, 1..8
        self.readings: list[float] = []
        self.blocked_draws = 0
        self.best_m = 0.0  # the longest averaged range of the blocked draws so far
        self.hemmed_in = False
        self.clear: ClearRules = ClearRules(())  # no guard until setup asks for the run's

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        self.warmup_left = self.warmup_ticks  # once per run, not per loop
        self.blackboard.register_key("direction", access=Access.WRITE)
        if isinstance(self.context, MissionContext):
            # the guards' rules for "clear" (waiterbt/bt/hold.py), also those set up later
            self.clear = self.run.guard.clear_rules()

    def initialise(self) -> None:
        self.blocked_draws = 0
        self.best_m = 0.0
        self.drawn = 0
        self.hemmed_in = False
        if self.warmup_left == 0:
            self._draw()

    def _draw(self) -> None:
        """Draw a direction; one the guards block is replaced by a draw among the allowed."""
        self.readings = []
        drawn = self.run.rng.randint(1, 8)
        if self.clear and not self._allowed(drawn):
            allowed = [n for n in range(1, 9) if self._allowed(n)]
            drawn = self.run.rng.choice(allowed) if allowed else 0
        self.drawn = drawn
        self.hemmed_in = drawn == 0
        if self.hemmed_in:
            why = self._why_blocked(3) or "?"
            self.run.guard.hold.explain(
                f"random_direction '{self.name}': every direction blocked ({why})"
            )
            self.feedback_message = "every direction inside the e-stop range: waiting"
        else:
            self.run.guard.hold.withdraw("random_direction")

    def _why_blocked(self, n: int) -> str | None:
        """What the first guard that blocks direction ``n`` sees, or None if none does."""
        obs = self.run.obs
        if obs is None:
            return None
        ux, uy = self.run.unit_vector(n)
        why = self.clear.blocked(obs.ranges, obs.pose, ux, uy)
        return None if why is None else str(why)

    def _allowed(self, n: int) -> bool:
        return self._why_blocked(n) is None

    def update(self) -> Status:
        if self.warmup_left > 0:
            self.warmup_left -= 1
            self.feedback_message = "IR warming up"
            if self.warmup_left == 0:
                self._draw()
            return Status.RUNNING
        if self.drawn == 0:  # hemmed in: wait for the guards to allow a direction
            self._draw()
            if self.drawn == 0:
                return Status.RUNNING
        self.readings.append(self.run.range_for_direction(self.drawn, self.sensors == "report"))
        if len(self.readings) < self.samples:
            return Status.RUNNING
        usable = [r for r in self.readings if not math.isnan(r)]
        mean = sum(usable) / len(usable) if usable else math.nan
        if mean > self.clear_range_m and (not self.clear or self._allowed(self.drawn)):
            return self._choose(self.drawn)
        if self.fallback == "forward":
            return self._choose(3)
        self.blocked_draws += 1
        self.best_m = max(self.best_m, mean) if mean == mean else self.best_m
        if self.max_draws and self.blocked_draws >= self.max_draws:
            self.feedback_message = f"{self.blocked_draws} draws, every one blocked"
            return Status.FAILURE
        if self.hemmed_in_mode == "clearest" and self.blocked_draws >= HEMMED_DRAWS:
            way = self._clearest()
            if way is not None:  # hemmed in: the clearest way out beyond the guard's range
                n, r = way
                self.last_way = n
                self.run.emit(f"random_direction: hemmed in: the clearest way {r:.2f} m")
                return self._choose(n)
        self._draw()
        if not self.hemmed_in:  # say why it waits (the runner's held outcome names it)
            self.run.guard.hold.explain(
                f"random_direction '{self.name}': {self.blocked_draws} draws, none clear beyond"
                f" {self.clear_range_m:g} m (the best {self.best_m:.2f} m)"
            )
        return Status.RUNNING

    def _clearest(self) -> tuple[int, float] | None:
        """The direction with the longest free distance now (along the guards' corridor: the
        disc's swept path, where a gap between two tables is seen as one; without a guard,
        its range) among those the guards allow, if that is more than the guards' range
        plus ``CLEAREST_SPARE_M`` (room to move and brake before the guard would stop the
        robot), not back the way the last such choice went if another will do; None
        otherwise."""
        floor = max((rule.range_m for rule in self.clear), default=0.0) + CLEAREST_SPARE_M
        obs = self.run.obs
        best: tuple[int, float] | None = None
        back: tuple[int, float] | None = None
        for n in range(1, 9):
            if self.clear and obs is not None:  # the free distance the guards' corridors see
                ux, uy = self.run.unit_vector(n)
                r = min(
                    rule.corridor.clearance(obs.ranges, ux, uy, rule.margin_m)
                    for rule in self.clear
                )
            else:
                r = self.run.range_for_direction(n, self.sensors == "report")
            if r == r and r > floor and (best is None or r > best[1]) and self._allowed(n):
                if self._back(n):
                    back = (n, r) if back is None or r > back[1] else back
                else:
                    best = (n, r)
        return best if best is not None else back

    def _back(self, n: int) -> bool:
        """Would direction ``n`` go back the way the last hemmed-in choice came (more than
        90 degrees off it)? Chosen only when nothing else is, so a pocket is left, not paced."""
        last = self.last_way
        if last is None:
            return False
        ux, uy = self.run.unit_vector(n)
        lx, ly = self.run.unit_vector(last)
        return ux * lx + uy * ly < -1e-9

    def _choose(self, n: int) -> Status:
        self.run.guard.hold.withdraw("random_direction")
        self.blackboard.direction = n
        self.run.emit(f"direction {n}")
        self.feedback_message = f"direction {n}"
        return Status.SUCCESS
