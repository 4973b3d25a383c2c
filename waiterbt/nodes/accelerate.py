"""``accelerate``: S-curve up to the cruise speed along the chosen direction."""

from __future__ import annotations

from py_trees.common import Status

from waiterbt.nodes.base import Leaf
from waiterbt.schema import Param

SPEED = Param(
    "speed",
    "float",
    "m/s",
    None,
    "target speed (default: the mission's limits.speed)",
    min=0.0,
    exclusive_min=True,
)


class Accelerate(Leaf):
    """Accelerate to ``speed`` along a direction with the mission's S-curve (report 3.6).

    Reads: ``direction`` from the run's blackboard (written by ``random_direction``) unless
    ``direction`` is fixed here; the motion engine's state. Commands: a velocity target of
    ``speed`` (default: the mission's ``limits.speed``) along that direction's unit vector.

    RUNNING while the engine ramps up; SUCCESS when the engine reports the target velocity
    reached; FAILURE if no direction is known.
    """

    TYPE = "accelerate"
    SUMMARY = "ramp up to the cruise speed along the chosen direction"
    PARAMS = (
        SPEED,
        Param(
            "direction",
            "int",
            default=None,
            min=1,
            max=8,
            doc="fixed direction 1..8 (default: the one random_direction chose)",
        ),
    )

    def __init__(self, name: str, speed: float | None, direction: int | None):
        super().__init__(name)
        self.speed = speed  # m/s; None: the mission's limits.speed
        self.direction = direction

    def update(self) -> Status:
        return self.not_implemented()
