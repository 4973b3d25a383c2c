"""``dock`` and ``decelerate``: smooth, jerk-limited stops."""

from __future__ import annotations

from py_trees.common import Status

from waiterbt.nodes.base import Leaf
from waiterbt.schema import Param


class Dock(Leaf):
    """Stop smoothly at a table or guest and count a dock (report 3.8).

    Reads: the motion engine's state and, with ``stop_at``, the range ahead. Commands: a
    smooth stop with the mission's limits; with ``stop_at``, a position target planned to
    end ``stop_at`` metres from the obstacle ahead. Counts one dock for the summary.

    RUNNING while the robot slows down; SUCCESS when it is at rest; FAILURE if the planned
    stop point cannot be reached without exceeding the mission's limits.
    """

    TYPE = "dock"
    SUMMARY = "smooth stop that counts as a dock (optionally ending stop_at from the obstacle)"
    PARAMS = (
        Param(
            "stop_at",
            "float",
            "m",
            None,
            "plan the stop to end this far from the obstacle ahead",
            min=0.0,
            exclusive_min=True,
        ),
    )

    def __init__(self, name: str, stop_at: float | None):
        super().__init__(name)
        self.stop_at_m = stop_at

    def update(self) -> Status:
        return self.not_implemented()


class Decelerate(Leaf):
    """Stop smoothly with the mission's limits; not counted as a dock.

    Reads: the motion engine's state. Commands: a smooth stop (mission limits).
    RUNNING while slowing down; SUCCESS at rest; never FAILURE.
    """

    TYPE = "decelerate"
    SUMMARY = "smooth stop with the mission's limits (not counted as a dock)"
    PARAMS = ()

    def update(self) -> Status:
        return self.not_implemented()
