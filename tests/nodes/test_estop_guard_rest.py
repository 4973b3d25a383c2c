"""The guard's "at rest" is the base's, not the command's, and a person pressed close at a
cone's edge is judged as the round body they may be (docs/navigation.md#the-guards-blind-spots)."""

from __future__ import annotations

import math

import waiterbt
from waiterbt import testing
from waiterbt.nodes.estop_guard import REST_M_S
from waiterbt.robot.corridor import Corridor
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


# Evening, randomised ballroom, seed 105 (main at 2bfa95e, 367.55 s): e-stopped beside two
# guests, navigate started again east towards the bar (its path's first leg along +x). The
# guest on the right stood 0.097 m off the rim (ground truth) at -56 degrees, in the gap
# beside cone 5 (-67.5 degrees), which read them at its edge, 0.12 m: judged at the cone and
# the wedges at that range, every point lay 2.6-3.4 cm outside the corridor, the start was
# clear, and the robot slid along them to 0.043 m (e-stopped at 0.074 m, then held for
# 428.7 s pressed against them). A round body (of 0.2 m or more) whose rim cone 5 sees at its
# edge at 0.12 m may lie 0.065 m off along a ray 7 degrees beyond: in the corridor.
SEED_105 = (0.19, 1.19, 0.22, math.inf, math.inf, 0.12, 0.83, math.inf)
PEOPLE = [r != math.inf for r in SEED_105]


def test_a_person_close_at_a_cone_s_edge_blocks_a_start_along_them():
    corridor = Corridor(DEFAULT)
    east = [(0.0, 0.0), (1.0, 0.0)]
    free, sensor = corridor.along_path(SEED_105, east, 0.05, spread=PEOPLE)
    assert free < 0.3 and sensor == 5  # before: inf, nothing in the corridor
    # farther, the reading is the body's nearest (as before): at 0.2 m the way east is clear
    far = SEED_105[:5] + (0.2,) + SEED_105[6:]
    assert corridor.along_path(far, east, 0.05, spread=PEOPLE)[0] == math.inf
    # the guard's straight way judges the same
    assert corridor.nearest(SEED_105, 1.0, 0.0, 0.05, spread=PEOPLE)[0] < 0.3


def test_a_guest_seen_by_two_neighbouring_cones_is_not_taken_for_one_in_the_way():
    # tests/nav/test_navigate.py's bar between two guests, 5 cm off either side: cones 3 and
    # 4 (and 0 and 7) see each guest at their facing edges, 0.10-0.12 m. One body between
    # the two cones explains both echoes, so the way north, square to them, stays clear
    bar = (0.118, 0.577, 0.594, 0.103, 0.112, 0.588, 0.595, 0.111)
    corridor = Corridor(DEFAULT)
    north = [(0.0, 0.0), (0.0, 0.1)]
    assert corridor.along_path(bar, north, 0.05, spread=True)[0] == math.inf
