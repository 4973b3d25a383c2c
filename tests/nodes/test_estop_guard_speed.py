"""The guard's range at the present speed (docs/navigation.md#the-guards-blind-spots): a slow
robot is not e-stopped for an echo it can stop short of by as much as the range leaves at the
mission's top speed; it still is for one nearer, and at the top speed nothing changed."""

from __future__ import annotations

import math

import pytest

import waiterbt
from waiterbt import testing
from waiterbt.motion.limits import stopping_distance
from waiterbt.nodes.estop_guard import STOP_SPARE_M
from waiterbt.robot.corridor import Corridor
from waiterbt.robot.profile import DEFAULT

from .test_guard_protocol import Glide

MISSION = """\
mission: slow robot
duration: 8
limits: {{speed: 0.3, accel: 0.3, jerk: 0.5, emergency: {{accel: 1.0, jerk: 5.0}}}}
tree:
  selector:
    - estop_guard: {{range: 0.3, mode: resume}}
    - sequence:
        - glide: {{distance: 0.6, speed: {speed}}}
"""


def _ahead(reading: float):
    """From 2 s on, the two sensors facing +x read ``reading`` (someone stepping in)."""
    echo = (math.inf,) * 3 + (reading, reading) + (math.inf,) * 3

    def script(t: float) -> tuple[float, ...]:
        return echo if t >= 2.0 else testing.CLEAR

    return script


def _run(speed: float, reading: float):
    registry = waiterbt.default_registry().with_leaves(Glide)
    mission = waiterbt.load_mission(MISSION.format(speed=speed), registry=registry)
    return waiterbt.run_mission(mission, driver=testing.ScriptedDriver(_ahead(reading)))


def _free(reading: float) -> float:
    ranges = (math.inf,) * 3 + (reading, reading) + (math.inf,) * 3
    return Corridor(DEFAULT).clearance(ranges, 1.0, 0.0)


@pytest.mark.parametrize(
    ("speed", "reading", "estops"),
    [
        (0.1, 0.28, 0),  # 0.251 m free at 0.1 m/s: the range there is 0.219 m
        (0.1, 0.22, 1),  # 0.184 m free: nearer than that, an e-stop
        (0.3, 0.28, 1),  # at the mission's top speed the range is 0.3 m, as before
    ],
)
def test_the_range_follows_the_present_speed(speed, reading, estops):
    # before (the fixed range): every one of these e-stopped, the first included
    lag = DEFAULT.wheels.motor_lag_s
    keep = 0.3 - stopping_distance(0.3, 1.0, 5.0, lag) - STOP_SPARE_M
    within = stopping_distance(0.1, 1.0, 5.0, lag) + STOP_SPARE_M + keep
    assert _free(0.22) < within < _free(0.28) < 0.3
    summary = _run(speed, reading)
    assert summary.estops == estops
    assert summary.collisions == 0
    if estops == 0:
        assert summary.status == "success"
