"""The speed cap holds inside a turn's blend too (docs/navigation.md#slowing-down-before-people)."""

from __future__ import annotations

import math

from waiterbt.motion.engine import MotionEngine, MotionState
from waiterbt.motion.limits import Limits, stopping_distance
from waiterbt.motion.slosh import Glass
from waiterbt.nav.follow import PathFollower

#: the limits of missions/evening.yaml
EVENING = Limits(0.3, 0.3, 0.5)
PATH = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0)]


def test_a_cap_that_falls_to_zero_in_a_turn_stops_the_robot_at_the_missions_limits() -> None:
    """Restaurant evening seed 1 at 146 s (3206066): the cap fell to 0 as the follower
    entered a corner's blend, the blend ran on at the corner's speed (0.16 m/s) for 1.4 s,
    and the guard e-stopped at 0.196 m. Now the blend ends along the new leg at the cap."""
    dt = 0.05
    engine = MotionEngine(EVENING)
    follower = PathFollower(PATH, EVENING, Glass(), 0.5, 0.05, dt)
    motion, t = MotionState(), 0.0
    while follower.phase != "corner" and t < 30.0:
        follower.step(engine, motion.position, motion)
        motion = engine.step(motion, dt).state
        t += dt
    assert follower.phase == "corner"
    v0 = math.hypot(*motion.velocity)
    assert v0 > 0.05
    start = motion.position
    for _ in range(round(3.0 / dt)):  # the cap falls to 0: someone on the path
        follower.step(engine, motion.position, motion, 0.0)
        motion = engine.step(motion, dt).state
    run_on = math.dist(start, motion.position)  # 0.404 m before: the blend ran on, then braked
    # no farther than a stop at the mission's limits from that speed, plus the blend's
    # acceleration already under way (0.171 m from 0.233 m/s, against 0.160 m from rest)
    assert run_on <= stopping_distance(v0, EVENING.accel, EVENING.jerk) + 0.02
    assert math.hypot(*motion.velocity) < 1e-6  # at rest
