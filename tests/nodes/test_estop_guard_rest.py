"""The guard's "at rest" is the base's, not the command's
(docs/navigation.md#the-guards-blind-spots)."""

from __future__ import annotations

import math

import waiterbt
from waiterbt import testing
from waiterbt.nodes.estop_guard import REST_M_S
from waiterbt.robot.profile import DEFAULT

MISSION = """\
mission: coasting base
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


class LaggingBase(testing.ScriptedDriver):
    """The scripted driver with a first-order motor lag (0.1 s, as the profile's): the base
    coasts on after the command reaches zero, and the odometry says so."""

    def __init__(self, ranges):
        super().__init__(ranges)
        self.u = (0.0, 0.0)

    def command(self, vx: float, vy: float) -> None:
        self.u = (vx, vy)
        self.commands.append(self.u)

    def advance(self, dt_s: float) -> None:
        k = 1.0 - math.exp(-dt_s / DEFAULT.wheels.motor_lag_s)
        self.v = (self.v[0] + k * (self.u[0] - self.v[0]), self.v[1] + k * (self.u[1] - self.v[1]))
        super().advance(dt_s)


class Ticks:
    """Per tick: the time, the running leaf, the commanded and the measured velocity."""

    def __init__(self):
        self.rows: list[tuple[float, str, tuple[float, float], tuple[float, float]]] = []

    def open(self, run):
        pass

    def tick(self, run, record):
        self.rows.append((record.t, record.node, record.cmd, record.obs.velocity))

    def close(self, run):
        pass


def test_a_restart_waits_until_the_base_has_stopped_coasting():
    # from 2 s the two sensors facing the way read 0.25 m: the guard e-stops the robot at
    # 0.3 m/s. Before, it called the robot at rest (SUCCESS: the roam starts over) on the
    # tick the command reached zero, the base still rolling on at 3 cm/s under the motors'
    # lag; now only once the odometry says the base is below REST_M_S
    echo = (math.inf,) * 3 + (0.25, 0.25) + (math.inf,) * 3

    def script(t: float):
        return echo if t >= 2.0 else testing.CLEAR

    ticks = Ticks()
    mission = waiterbt.load_mission(MISSION)
    waiterbt.run_mission(mission, driver=LaggingBase(script), recorders=[ticks])
    rows = ticks.rows
    first = next(k for k, row in enumerate(rows) if row[1] == "Estop Guard")
    end = next(k for k in range(first, len(rows)) if rows[k][1] != "Estop Guard")
    assert rows[first][0] >= 2.0
    # the guard held the branch until the base itself was at rest
    assert math.hypot(*rows[end - 1][3]) < REST_M_S
    # and it did not wait for ever: well under a second after the command reached zero
    zero = next(k for k in range(first, end) if rows[k][2] == (0.0, 0.0))
    assert rows[end][0] - rows[zero][0] < 0.5
