"""``cruise``: constant speed until something is close ahead or a goal is reached."""

from __future__ import annotations

from py_trees.common import Status

from waiterbt.nodes.accelerate import SPEED
from waiterbt.nodes.base import Leaf
from waiterbt.schema import Param


class Cruise(Leaf):
    """Keep the current velocity until it is time to dock (report 3.7).

    Reads: the IR ranges covering the direction of motion (latest observation), the robot's
    position and the world's goal points (if any). Commands: a constant velocity (its
    current one, or ``speed`` along the current direction when given).

    RUNNING while the range ahead is at least ``dock_range`` and no goal point is within
    ``dock_radius``; SUCCESS when the range ahead drops below ``dock_range`` or a goal point
    is within ``dock_radius``; FAILURE if the robot is not moving and no direction is known.
    """

    TYPE = "cruise"
    SUMMARY = "hold the speed until the range ahead is below dock_range (or a goal is near)"
    PARAMS = (
        Param(
            "dock_range",
            "float",
            "m",
            0.8,
            "dock when the range ahead drops below this",
            min=0.0,
            exclusive_min=True,
        ),
        Param("dock_radius", "float", "m", 0.2, "dock within this of a goal point", min=0.0),
        SPEED,
    )

    def __init__(self, name: str, dock_range: float, dock_radius: float, speed: float | None):
        super().__init__(name)
        self.dock_range_m = dock_range
        self.dock_radius_m = dock_radius
        self.speed = speed  # m/s; None: keep the current speed

    def update(self) -> Status:
        return self.not_implemented()
