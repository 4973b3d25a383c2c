"""The tick's answers kept between calls without changing one (docs/benchmarks.md, "Issue 27,
eleventh round"): ``Corridor.nearest`` keeps its last answer for the same frame (the same
tuple) and velocity, the guard's ``range_at`` its last for the same speed. Each is held to
measuring every time on random sequences of calls that repeat, and to measuring less."""

from __future__ import annotations

import math
import random
from types import SimpleNamespace

import pytest

from waiterbt.motion.limits import Limits, stopping_distance
from waiterbt.nodes import estop_guard
from waiterbt.nodes.estop_guard import STOP_SPARE_M, EstopGuard
from waiterbt.robot.corridor import Corridor
from waiterbt.robot.profile import DEFAULT

INF = math.inf


def _frame(rng: random.Random) -> tuple[float, ...]:
    return tuple(
        rng.choice([INF, math.nan, -INF, rng.uniform(0.0, 1.2), rng.uniform(0.0, 0.3)])
        for _ in range(8)
    )


def test_nearest_is_the_measured_answer_on_random_calls_that_repeat():
    rng = random.Random(11)
    kept = Corridor(DEFAULT)  # one corridor throughout: its kept answer must never go stale
    frames = [_frame(rng) for _ in range(6)]
    velocities = [(0.1, 0.0), (0.0, 0.1), (-0.0, 0.1), (0.07, -0.07), (0.1, 0.02), (-0.05, 0.08)]
    for _ in range(20_000):
        ranges = rng.choice(frames)
        vx, vy = rng.choice(velocities)
        margin = rng.choice([0.05, 0.05, 0.0])
        spread = rng.choice([None, None, True, False])
        got = kept.nearest(ranges, vx, vy, margin, spread)
        want = Corridor(DEFAULT).nearest(ranges, vx, vy, margin, spread)
        assert repr(got) == repr(want), (ranges, vx, vy, margin, spread)


def test_nearest_measures_a_frame_and_velocity_once(monkeypatch):
    c = Corridor(DEFAULT)
    calls = []
    measure = Corridor._nearest

    def counted(self, *args):
        calls.append(args)
        return measure(self, *args)

    monkeypatch.setattr(Corridor, "_nearest", counted)
    ranges = (INF, INF, INF, 0.4, 0.5, INF, INF, INF)
    first = c.nearest(ranges, 0.1, 0.02)
    assert c.nearest(ranges, 0.1, 0.02) == first
    assert len(calls) == 1
    # an equal frame in another tuple, another velocity, margin or spread: measured again
    again = tuple(list(ranges))
    assert again is not ranges
    c.nearest(again, 0.1, 0.02)
    c.nearest(again, 0.1, 0.01)
    c.nearest(again, 0.1, 0.01, 0.0)
    c.nearest(again, 0.1, 0.01, 0.0, True)
    assert len(calls) == 5
    # a zero component: kept for the same sign only
    c.nearest(again, 0.1, 0.0)
    c.nearest(again, 0.1, 0.0)
    c.nearest(again, 0.1, -0.0)
    c.nearest(again, -0.0, 0.1)
    c.nearest(again, 0.0, 0.1)
    assert len(calls) == 9


def test_nearest_measures_a_list_of_readings_every_time():
    # a list can change between two calls: never answered from the last call
    c = Corridor(DEFAULT)
    ranges = [INF] * 8
    assert c.nearest(ranges, 0.1, 0.0) == (INF, None)
    ranges[3] = ranges[4] = 0.4
    assert c.nearest(ranges, 0.1, 0.0) == Corridor(DEFAULT).nearest(list(ranges), 0.1, 0.0)
    assert c.nearest(ranges, 0.1, 0.0)[0] < 0.4


def _guard(emergency: Limits, top: float) -> EstopGuard:
    guard = EstopGuard("guard", 0.3, "restart", "emergency", 1.0, "corridor", [], 0.05)
    guard.run = SimpleNamespace(  # type: ignore[assignment]
        engine=SimpleNamespace(emergency_limits=emergency, limits=Limits(top, 0.3, 0.5)),
        robot=DEFAULT,
    )
    return guard


def _plain_range_at(speed: float, emergency: Limits, top: float) -> float:
    lag = DEFAULT.wheels.motor_lag_s
    if speed <= 0.0 or speed >= top:
        return 0.3
    keep = 0.3 - stopping_distance(top, emergency.accel, emergency.jerk, lag) - STOP_SPARE_M
    if keep <= 0.0:
        return 0.3
    return min(
        0.3, stopping_distance(speed, emergency.accel, emergency.jerk, lag) + STOP_SPARE_M + keep
    )


def test_range_at_is_the_plain_rule_on_random_speeds_that_repeat():
    rng = random.Random(12)
    e = Limits(1.0, 1.0, 5.0)
    guard = _guard(e, 0.3)
    speeds = [0.0, 0.05, 0.1, 0.1 - 1e-17, 0.2999, 0.3, 0.4, rng.uniform(0.0, 0.3)]
    for _ in range(5_000):
        if rng.random() < 0.01:  # the limits change now and then: the kept answer follows
            e = Limits(1.0, rng.choice([1.0, 2.0]), rng.choice([5.0, 3.0]))
            guard.run.engine.emergency_limits = e
        speed = rng.choice(speeds)
        assert repr(guard.range_at(speed)) == repr(_plain_range_at(speed, e, 0.3)), speed


@pytest.mark.parametrize("speed", [0.05, 0.2])
def test_range_at_works_out_a_speed_once(monkeypatch, speed):
    calls = []

    def counted(*args):
        calls.append(args)
        return stopping_distance(*args)

    monkeypatch.setattr(estop_guard, "stopping_distance", counted)
    guard = _guard(Limits(1.0, 1.0, 5.0), 0.3)
    first = guard.range_at(speed)
    before = len(calls)  # the top speed's stop (once) and this speed's
    for _ in range(5):
        assert guard.range_at(speed) == first
    assert len(calls) == before
    guard.range_at(speed * 0.5)
    assert len(calls) == before + 1


def test_emergency_limits_are_made_once_per_pair_of_limits():
    from waiterbt.motion.engine import MotionEngine

    engine = MotionEngine(Limits(0.3, 0.3, 0.5), emergency=Limits(0.5, 1.0, 5.0))
    first = engine.emergency_limits
    assert first == Limits(0.3, 1.0, 5.0)
    assert engine.emergency_limits is first  # not a new Limits a call (every tick's guard)
    engine.limits = Limits(0.2, 2.0, 0.5)  # the harder of each: the mission's accel now
    assert engine.emergency_limits == Limits(0.2, 2.0, 5.0)
    engine.emergency = Limits(0.5, 1.0, 9.0)
    assert engine.emergency_limits == Limits(0.2, 2.0, 9.0)
