"""The last straight lands on the goal in its own deceleration
(docs/navigation.md#following-a-path-waiterbtnavfollowpy)."""

from __future__ import annotations

import math

import pytest

from waiterbt.motion.engine import MotionEngine, MotionState
from waiterbt.motion.limits import Limits, rest_to_rest_duration
from waiterbt.motion.slosh import Glass
from waiterbt.nav.follow import PathFollower
from waiterbt.robot.profile import DEFAULT
from waiterbt.sim.base import OmniBase

#: the wheels' top speed along x (0.5441 m/s) is above it: no wheel saturates
TOP = Limits(0.4879, 0.3, 0.5)
DT = 0.05


def _drive(
    path: list[tuple[float, float]], limits: Limits, scale: float = 1.0, profile: str = "optimal"
) -> dict:
    """Follow ``path`` on the simulator's base (0.1 s motor lag) with the odometry off by
    ``scale`` (the belief: the true displacement times ``scale``); the time the follower
    says it is done, the phases it went through, the belief's and the truth's distance from
    the goal at the end, the farthest the base went along the last leg past the goal."""
    glass = Glass()
    lag = DEFAULT.wheels.motor_lag_s
    engine = MotionEngine(limits, profile=profile, glass=glass)
    base = OmniBase(DEFAULT.wheels, lag, glass)
    shaper = engine.shaper if profile == "slosh" else None
    follower = PathFollower(path, limits, glass, 0.5, 0.05, DT, lag_s=lag, shaper=shaper)
    motion, t, phases, beyond = MotionState(), 0.0, [], -math.inf
    goal, prev = path[-1], path[-2]
    n = math.dist(prev, goal)
    u = ((goal[0] - prev[0]) / n, (goal[1] - prev[1]) / n)
    while t < 60.0:
        x, y = base.position
        belief = (x * scale, y * scale)
        if follower.step(engine, belief, motion):
            break
        if not phases or phases[-1] != follower.phase:
            phases.append(follower.phase)
        motion = engine.step(motion, DT).state
        base.command(*motion.velocity)
        base.advance(DT)
        t = round(t + DT, 9)
        beyond = max(beyond, (x - goal[0]) * u[0] + (y - goal[1]) * u[1])
    for _ in range(20):  # the base comes to rest
        base.advance(DT)
    x, y = base.position
    return {
        "t": t,
        "phases": phases,
        "belief_off": math.dist((x * scale, y * scale), goal),
        "true_off": math.dist((x, y), goal),
        "beyond": beyond,
    }


@pytest.mark.parametrize("scale", [1.0, 0.98])
def test_a_straight_trip_ends_when_its_rest_to_rest_motion_does(scale: float) -> None:
    """3 m along x at the wheels' top speed through the motors' lag, the odometry exact or
    2 % short: before, the trip braked by a velocity intent, stopped more than 2 cm off the
    goal by its belief, waited for the wheels and landed the rest (9.95 and 10.2 s against
    8.38 and 8.50 s rest to rest); now it lands in its own deceleration and ends within two
    ticks of the rest-to-rest time (8.40 and 8.55 s), on the goal by its belief within the
    follower's 2 cm (0.0 and 0.1 cm)."""
    out = _drive([(0.0, 0.0), (3.0, 0.0)], TOP, scale)
    bound = rest_to_rest_duration(3.0 / scale, TOP)  # the belief's 3 m
    assert "land" not in out["phases"]
    assert out["t"] <= bound + 2 * DT + 1e-9
    assert out["belief_off"] <= 0.02


def test_a_last_corner_near_the_goal_brakes_in_time() -> None:
    """The last leg (0.6 m) shorter than the last turn's run-out plus the braking from its
    speed: before, the turn was taken at the top speed, the robot braked late, overshot the
    goal by 23 cm and came back (15.05 s); now the turn is taken slower (0.428 m/s), the
    robot lands on the goal (never more than a millimetre past it) without a landing move
    (11.85 s)."""
    path = [(0.0, 0.0), (4.0, 0.0), (4.59, 0.1)]
    out = _drive(path, TOP)
    assert "land" not in out["phases"]
    assert out["beyond"] <= 1e-3
    assert out["belief_off"] <= 0.02
    assert out["t"] <= 12.0


def test_the_slosh_profile_lands_in_its_deceleration_too() -> None:
    """With ``profile: slosh`` (the shaped command, 0.138 s longer than its reference) the
    same straight ends within two ticks of its rest-to-rest time plus the shaper's length
    (6.65 s against 6.64 s; before, 7.45 s with a landing)."""
    limits = Limits(0.4879, 1.4, 256.0)
    out = _drive([(0.0, 0.0), (3.0, 0.0)], limits, 1.0, "slosh")
    engine = MotionEngine(limits, profile="slosh")
    bound = rest_to_rest_duration(3.0, limits) + engine.shaper.delay_s
    assert "land" not in out["phases"]
    assert out["t"] <= bound + 2 * DT + 1e-9
    assert out["belief_off"] <= 0.02


def test_the_guard_lets_a_landing_finish_a_few_millimetres_across_its_line() -> None:
    """A landing ends on its line, the goal a few millimetres across it (the belief's drift):
    in its last millimetres the way to the path's end points far off the motion. Before,
    the guard took that for a robot off its path and judged the straight way over its whole
    range, so the place arrived at (an echo 0.25 m ahead) e-stopped it (a generated two-room
    route, seed 86, tests/nav/test_slowdown.py); with the path's end within the stopping
    distance it judges the stopping distance only."""
    from waiterbt.robot.corridor import ClearRule, SweptPath

    rule = ClearRule(DEFAULT, 0.3)
    ranges = [math.inf] * 3 + [0.25, 0.25] + [math.inf] * 3  # sensors 3, 4: +-22.5 deg
    swept = SweptPath(((-1.0, 0.0), (0.0018, 0.0056)))
    assert rule.blocked(ranges, (0.0, 0.0), 0.005, 0.0, swept, 0.035) is None
    # still judged over its whole range when the path's end is farther than that
    far = SweptPath(((-1.0, 0.0), (0.018, 0.056)))
    assert rule.blocked(ranges, (0.0, 0.0), 0.005, 0.0, far, 0.035) is not None


#: a path round a table's grown polygon (two small left turns 0.42 m apart), as the planner
#: gives in the ballroom
ROUND = [(0.0, 0.0), (3.0, 0.0), (3.4, 0.12), (5.5, 1.5)]


def test_two_close_corners_are_taken_as_one_wider_corner_at_the_top_speed() -> None:
    """Two small turns 0.42 m apart leave each blended turn only half of that straight: at
    the wheels' top speed they were taken at 0.408 m/s. Taken as one corner where the legs
    on either side meet (on the far side of the short straight from the table, the way there
    inside the free space), the turn is taken at the top speed (cut 3.7 cm, rise 0.11 of the
    freeboard) and the trip takes 14.6 s instead of 15.0 s."""
    from waiterbt.nav.follow import wider_corners

    shapely = pytest.importorskip("shapely")
    free = shapely.box(-1.0, -1.0, 7.0, 3.0).difference(shapely.Point(3.2, 0.75).buffer(0.55))
    assert shapely.covers(free, shapely.LineString(ROUND))
    wide = wider_corners(ROUND, free, TOP)
    assert len(wide) == 3 and wide[1] == pytest.approx((3.217, 0.0), abs=1e-3)
    assert shapely.covers(free, shapely.LineString(wide))
    tight = PathFollower(ROUND, TOP, Glass(), 0.5, 0.05, DT, lag_s=0.1)
    one = PathFollower(wide, TOP, Glass(), 0.5, 0.05, DT, lag_s=0.1)
    assert max(t.speed for t in tight.turns) < 0.42
    assert one.turns[1].speed == pytest.approx(TOP.speed) and one.turns[1].slosh_ratio <= 0.5
    assert _drive(wide, TOP)["t"] < _drive(ROUND, TOP)["t"] - 0.3


def test_close_corners_stay_two_where_the_meeting_point_is_not_free() -> None:
    from waiterbt.nav.follow import wider_corners

    shapely = pytest.importorskip("shapely")
    free = shapely.box(-1.0, -1.0, 7.0, 3.0).difference(shapely.Point(3.2, 0.75).buffer(0.55))
    free = free.difference(shapely.box(3.1, -0.5, 3.3, 0.01))  # something there
    assert shapely.covers(free, shapely.LineString(ROUND))
    assert wider_corners(ROUND, free, TOP) == ROUND


def test_close_corners_that_fit_at_the_top_speed_stay_two() -> None:
    """At the evening's 0.3 m/s the two turns' run-ins (0.11 m each) fit in the 0.42 m
    between them: taken as one the path would only be longer."""
    from waiterbt.nav.follow import wider_corners

    shapely = pytest.importorskip("shapely")
    free = shapely.box(-1.0, -1.0, 7.0, 3.0).difference(shapely.Point(3.2, 0.75).buffer(0.55))
    assert wider_corners(ROUND, free, Limits(0.3, 0.3, 0.5)) == ROUND
