"""A lost IR reading (NaN) is no view of its cone: the guard judges it at the sensor's last
reading, brought nearer at the rate its echo was closing, for up to ``LOST_HOLD_S``
(docs/navigation.md#the-guards-blind-spots)."""

from __future__ import annotations

import math

import waiterbt
from waiterbt import testing
from waiterbt.nodes.estop_guard import LOST_HOLD_S

MISSION = """\
mission: an echo ahead
duration: 6
limits: {speed: 0.3, accel: 0.3, jerk: 0.5, emergency: {accel: 1.0, jerk: 5.0}}
tree:
  repeat:
    child:
      selector:
        - estop_guard: {range: 0.3}
        - sequence:
            - accelerate: {direction: 3, speed: 0.3}
            - wait: {seconds: 60}
"""


class Nodes:
    """The running leaf at each tick."""

    def __init__(self):
        self.rows: list[tuple[float, str]] = []

    def open(self, run):
        pass

    def tick(self, run, record):
        self.rows.append((record.t, record.node))

    def close(self, run):
        pass


def first_estop(sensor_3) -> float | None:
    """The time of the first e-stop when sensor 3 (22.5 degrees, beside the way at 0 degrees:
    sensor 4 sees nothing) reads ``sensor_3(t)`` and the robot cruises at 0.3 m/s."""

    def script(t: float):
        return (math.inf,) * 3 + (sensor_3(t), math.inf) + (math.inf,) * 3

    nodes = Nodes()
    waiterbt.run_mission(
        waiterbt.load_mission(MISSION), driver=testing.ScriptedDriver(script), recorders=[nodes]
    )
    return next((t for t, node in nodes.rows if node == "Estop Guard"), None)


def closing(t: float) -> float:
    # from 3 s an echo closes from 1.0 m at 0.7 m/s (a guest walking up): 0.3 m at 4.0 s
    return math.inf if t < 3.0 else max(1.0 - 0.7 * (t - 3.0), 0.05)


def test_a_closing_echo_lost_for_a_frame_or_two_still_stops_the_robot_in_time():
    seen = first_estop(closing)
    assert seen is not None and 3.95 <= seen <= 4.05  # the reading itself says 0.3 m at 4 s

    # lost from 3.85 s to 4.2 s (0.35 s): before, judged as nothing seen, since sensor 4 beside
    # it sees nothing, and the robot ran on until the reading came back, at 0.16 m (4.25 s)
    def lost(t: float) -> float:
        return math.nan if 3.85 <= t < 4.2 else closing(t)

    assert first_estop(lost) == seen


def test_a_steady_echo_lost_is_not_taken_nearer():
    # a guest standing 0.5 m off beside the way: lost now and then, never an e-stop
    def steady(t: float) -> float:
        return math.nan if int(t * 10) % 4 == 0 else 0.5

    assert first_estop(steady) is None


def test_a_reading_lost_for_longer_is_no_data_again():
    # lost from 3.3 s, its last reading 0.79 m closing at 0.7 m/s: it stands in until
    # LOST_HOLD_S after that reading, not for ever (extrapolated, it would reach 0.3 m by 4 s)
    def lost(t: float) -> float:
        return math.nan if 3.3 <= t < 4.5 else closing(t)

    seen = first_estop(lost)
    assert seen is not None and seen >= 4.5
    assert 3.3 + LOST_HOLD_S < 4.0
