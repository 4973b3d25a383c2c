"""``guest_ahead``: is there a guest to serve in front of the robot?"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from py_trees.common import Status

from waiterbt.core.params import Param
from waiterbt.nav import require
from waiterbt.nodes.base import Leaf


class GuestAhead(Leaf):
    """A condition: is a guest within reach in front of the robot, so that a serve is an offer?

    Reads: the latest IR frame, the odometry and the map. An echo is a guest when the map
    does not explain it (farther than ``explained`` from every outline of the map, as
    ``seek_guest`` tells them: ``docs/navigation.md#finding-guests``). Commands: nothing.

    SUCCESS when such an echo is at most ``reach`` from the robot's rim and its sensor's
    bearing is within ``angle`` of the heading of travel (the direction of the last motion
    commanded: the way the robot came in to dock; any bearing before it has moved) -- the
    same reach and angle the simulator judges an offer by (``docs/serving.md``). FAILURE
    otherwise: the guest walked off, or what the robot docked at was not a guest; a serve
    now would be a wasted dock. FAILURE too when the robot has no map. Never RUNNING.
    """

    TYPE = "guest_ahead"
    SUMMARY = "condition: SUCCESS when a guest (an echo the map does not explain) is in front"
    CONDITION = True
    PARAMS = (
        Param("reach", "float", "m", 0.9, "the guest's echo within this of the robot's rim", min=0),
        Param("angle", "float", "deg", 60.0, "... and this near the heading of travel", min=0),
        Param("explained", "float", "m", 0.3, "echoes this near the map are furniture", min=0),
    )

    def __init__(self, name: str, reach: float, angle: float, explained: float):
        super().__init__(name)
        self.reach_m = reach
        self.angle_rad = math.radians(angle)
        self.explained_m = explained
        self.outlines: Any = None
        self._bearings = np.zeros(0)

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        self._bearings = np.radians(np.array(self.run.robot.ir.bearings_deg, dtype=float))

    def update(self) -> Status:
        run = self.run
        if run.nav_map is None or run.obs is None:
            return Status.FAILURE
        from waiterbt.nav.localise import to_map
        from waiterbt.nav.people import guest_in_front, map_outlines, unexplained_mask

        if self.outlines is None:
            require()
            self.outlines = map_outlines(run.nav_map)
        obs = run.obs
        here = to_map(run, run.pose())  # corrected, as the roam's (waiterbt/nav/localise.py)
        r = run.robot.radius_m
        ranges, bearings = obs.ranges, self._bearings
        mask = unexplained_mask(self.outlines, here, ranges, bearings, r, self.explained_m)
        sensor = guest_in_front(
            mask, obs.ranges, self._bearings, run.heading, self.reach_m, self.angle_rad
        )
        if sensor is None:
            return Status.FAILURE
        run.emit(f"guest ahead {sensor}")
        return Status.SUCCESS
