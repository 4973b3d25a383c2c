"""Corners limited by the liquid and the room (docs/motion.md#corners-limited-by-the-liquid)."""

from __future__ import annotations

import math

import pytest

from waiterbt.motion.engine import MotionEngine, MotionState
from waiterbt.motion.limits import Limits
from waiterbt.motion.slosh import Glass, SloshState
from waiterbt.nav.follow import PathFollower, corner_room

shapely = pytest.importorskip("shapely")

PATH = [(0.0, 0.0), (3.0, 0.0), (3.0, 3.0)]
#: the limits of missions/evening.yaml
EVENING = Limits(0.3, 0.3, 0.5)


def test_corner_room_is_the_free_space_round_the_corner() -> None:
    free = shapely.box(-1.0, -1.0, 4.0, 4.0)
    assert corner_room(PATH, free) == pytest.approx([1.0])
    assert corner_room([(0.0, 0.0), (3.9, 0.0), (3.9, 3.0)], free) == pytest.approx([0.1])
    assert corner_room([(0.0, 0.0), (3.0, 0.0), (3.0, 9.0)], free) == [0.0]  # leaves it


def test_a_right_angle_with_room_round_it_is_a_wider_arc_at_the_top_speed() -> None:
    """With only the fixed 5 cm cut a right angle is taken at 0.233 m/s; with 30 cm of room
    round the corner the arc is wider and the corner is taken at the top speed, the rise
    inside the margin."""
    tight = PathFollower(PATH, EVENING, Glass(), 0.5, 0.05, 0.05).turns[1]
    roomy = PathFollower(PATH, EVENING, Glass(), 0.5, 0.05, 0.05, room=[0.3]).turns[1]
    assert tight.speed < 0.25 and tight.cut_m <= 0.05
    assert roomy.speed == pytest.approx(EVENING.speed)
    assert 0.05 < roomy.cut_m <= 0.35 and roomy.slosh_ratio <= 0.5


def _drive(room: list[float] | None) -> tuple[float, float, float]:
    """Follow PATH at the evening limits; (time s, peak rise / freeboard, closest to corner m)."""
    glass, dt = Glass(), 0.05
    engine = MotionEngine(EVENING)
    follower = PathFollower(PATH, EVENING, glass, 0.5, 0.05, dt, room=room)
    motion, slosh, closest, t = MotionState(), SloshState(glass), math.inf, 0.0
    while not follower.step(engine, motion.position, motion) and t < 60.0:
        step = engine.step(motion, dt)
        motion, t = step.state, t + dt
        slosh.step(*motion.acceleration, dt)
        closest = min(closest, math.dist(motion.position, PATH[1]))
    return t, slosh.peak_ratio, closest


def test_driving_the_corner_is_faster_and_keeps_the_liquid_and_the_cut() -> None:
    t_tight, peak_tight, closest_tight = _drive(None)
    t_roomy, peak_roomy, closest_roomy = _drive([0.3])
    assert t_roomy < t_tight - 0.4  # 21.65 s against 22.15 s
    assert peak_tight <= 0.5 and peak_roomy <= 0.5
    assert closest_tight <= 0.05 + 1e-3 and closest_roomy <= 0.35 + 1e-3
