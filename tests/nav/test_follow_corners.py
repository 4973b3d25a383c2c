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


def _drive_slosh(shaped: bool) -> tuple[float, float, float, list[float]]:
    """Two 45° corners with the slosh profile at 0.4879 m/s, 1.4 m/s², 256 m/s³ on the
    simulator's base (0.1 s lag) and glass: (time s, peak rise / freeboard, closest the base
    comes to a corner m, corner speeds)."""
    from waiterbt.robot.profile import DEFAULT
    from waiterbt.sim.base import OmniBase

    path = [(0.0, 0.0), (2.0, 0.0), (3.414, 1.414), (3.414, 3.414)]
    limits, glass, dt = Limits(0.4879, 1.4, 256.0), Glass(), 0.05
    engine = MotionEngine(limits, profile="slosh", glass=glass)
    base = OmniBase(DEFAULT.wheels, DEFAULT.wheels.motor_lag_s, glass)
    shaper = engine.shaper if shaped else None
    follower = PathFollower(path, limits, glass, 0.5, 0.05, dt, lag_s=0.1, shaper=shaper)
    motion, peak, t, closest = MotionState(), 0.0, 0.0, math.inf
    while not follower.step(engine, tuple(base.position), motion) and t < 60.0:
        motion = engine.step(motion, dt).state
        base.command(*motion.velocity)
        peak, t = max(peak, base.advance(dt)), t + dt
        closest = min(closest, *(math.dist(base.position, c) for c in path[1:3]))
    for _ in range(60):
        peak = max(peak, base.advance(dt))
    return t, peak / glass.freeboard_m, closest, [turn.speed for turn in follower.turns]


def test_slosh_profile_corners_are_judged_shaped_braking_and_lag_included() -> None:
    """Judged unshaped, a 45° corner of the slosh profile was taken at 0.172 m/s; judged as
    the engine drives it (shaped, through the lag, braking and speeding up included) it is
    taken at the top speed, the route faster and the true peak inside the margin."""
    t_old, peak_old, _, speeds_old = _drive_slosh(False)
    t_new, peak_new, closest, speeds_new = _drive_slosh(True)
    assert max(speeds_old) < 0.2  # measured 0.172
    assert speeds_new[1] == speeds_new[2] == pytest.approx(0.4879)
    assert t_new < t_old - 0.2  # measured 13.3 s against 13.6 s
    assert peak_new <= 0.5  # measured 0.485 (0.506 judged unshaped)
    assert closest <= 0.05
