"""``estop_guard``: the emergency stop, placed first in a reactive selector."""

from __future__ import annotations

from typing import Any

from py_trees.common import Status

from waiterbt.errors import Diagnostics
from waiterbt.nodes.base import Leaf
from waiterbt.registry import ParamMarks
from waiterbt.schema import Param


class EstopGuard(Leaf):
    """Stop the robot when something is closer than ``range`` in the direction of motion.

    Place it first in a (reactive) ``selector`` so it is checked on every tick (report 3.9).
    Reads: the IR ranges covering the commanded direction of motion (latest observation;
    NaN is "no data" and counts as blocked while moving) and the motion engine's state.
    Commands: when triggered, a stop -- ``emergency`` (the mission's emergency limits,
    jerk-limited) or ``hard`` (velocity to zero in one step, the report's e-stop); counts one
    e-stop for the summary.

    FAILURE while the way is clear (the selector goes on to its next child). RUNNING from
    the trigger until the robot is at rest. Then, in ``restart`` mode, SUCCESS (the
    enclosing loop starts over at random_direction); in ``resume`` mode it keeps the robot
    stopped (RUNNING) until the way has been clear for ``clear_for`` s, then FAILURE again.
    """

    TYPE = "estop_guard"
    SUMMARY = "emergency stop when the range in the direction of motion is below range"
    PARAMS = (
        Param(
            "range",
            "float",
            "m",
            0.3,
            "trigger when the range ahead is below this",
            min=0.0,
            exclusive_min=True,
        ),
        Param(
            "mode",
            "choice",
            default="restart",
            choices=("restart", "resume"),
            doc="after the stop: SUCCESS (start over), or wait for a clear way",
        ),
        Param(
            "stop",
            "choice",
            default="emergency",
            choices=("emergency", "hard"),
            doc="jerk-limited emergency limits, or zero in one step",
        ),
        Param(
            "clear_for",
            "float",
            "s",
            1.0,
            "resume mode: how long the way must be clear before resuming",
            min=0.0,
        ),
    )

    @staticmethod
    def check(params: dict[str, Any], marks: ParamMarks, diags: Diagnostics) -> None:
        if params["mode"] == "restart" and marks.given("clear_for"):
            diags.warning(marks.of("clear_for"), "'clear_for' has no effect in mode restart")

    def __init__(self, name: str, range: float, mode: str, stop: str, clear_for: float):  # noqa: A002
        super().__init__(name)
        self.range_m = range
        self.mode = mode
        self.stop_kind = stop
        self.clear_for_s = clear_for

    def update(self) -> Status:
        return self.not_implemented()
