"""The optimal profile of the motion engine: limits, landing, durations, retargets, stops."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from waiterbt.motion.engine import MotionEngine, MotionState
from waiterbt.motion.limits import EMERGENCY, Limits, rest_to_rest_duration, stopping_distance

REL = 1e-9
DTS = st.sampled_from([0.01, 0.02, 0.05])
LIMITS = st.builds(
    Limits,
    speed=st.floats(0.05, 1.5),
    accel=st.floats(0.05, 3.0),
    jerk=st.floats(0.05, 50.0),
)
ANGLES = st.floats(0.0, 2.0 * math.pi)


def run(engine, state, dt, max_steps=200_000, steps=None):
    """Step until reached (or ``steps`` steps); returns (steps, final state, reached)."""
    out_steps = []
    for _ in range(steps if steps is not None else max_steps):
        out = engine.step(state, dt)
        out_steps.append(out)
        state = out.state
        if steps is None and out.reached:
            break
    return out_steps, state


def assert_within(steps, lim: Limits, dt: float, accel=None, speed=None) -> None:
    """|v|, |a| and |jerk| of the engine's own outputs, as norms, within the limits."""
    v = np.array([s.state.velocity for s in steps])
    a = np.array([s.state.acceleration for s in steps])
    j = np.array([s.jerk for s in steps])
    speed = lim.speed if speed is None else speed
    accel = lim.accel if accel is None else accel
    assert np.hypot(*v.T).max() <= speed * (1 + REL)
    assert np.hypot(*a.T).max() <= accel * (1 + REL)
    assert np.hypot(*j.T).max() <= lim.jerk * (1 + REL)
    if len(v) > 1:  # the mean acceleration over each step, from the commanded velocities
        assert np.hypot(*(np.diff(v, axis=0) / dt).T).max() <= accel * (1 + REL)


def polar(r, angle):
    return (r * math.cos(angle), r * math.sin(angle))


@settings(max_examples=200, deadline=None)
@given(lim=LIMITS, dist=st.floats(0.001, 5.0), angle=ANGLES, dt=DTS)
def test_rest_to_rest_lands_in_time_within_limits(lim, dist, angle, dt):
    engine = MotionEngine(lim)
    start = MotionState(position=(0.3, -0.2))
    engine.move_by(*polar(dist, angle))
    steps, final = run(engine, start, dt)
    goal = np.add((0.3, -0.2), polar(dist, angle))
    assert steps[-1].reached
    assert math.dist(final.position, goal) <= 1e-6
    assert final.velocity == (0.0, 0.0)
    duration = rest_to_rest_duration(dist, lim)
    assert duration - 1e-9 <= len(steps) * dt <= duration + dt + 1e-9
    assert_within(steps, lim, dt)


@settings(max_examples=100, deadline=None)
@given(
    lim=LIMITS,
    first=st.tuples(st.floats(0.1, 1.0), ANGLES),
    second=st.tuples(st.floats(0.0, 1.0), ANGLES),
    fraction=st.floats(0.05, 0.95),
    dt=DTS,
)
def test_velocity_retarget_while_accelerating_never_overshoots(lim, first, second, fraction, dt):
    engine = MotionEngine(lim)
    v1 = polar(first[0] * lim.speed, first[1])
    engine.velocity(*v1)
    ramp, state = run(engine, MotionState(), dt)
    engine2 = MotionEngine(lim)
    engine2.velocity(*v1)
    k = max(1, int(len(ramp) * fraction))
    before, state = run(engine2, MotionState(), dt, steps=k)
    v2 = polar(second[0] * lim.speed, second[1])
    engine2.velocity(*v2)
    after, final = run(engine2, state, dt)
    assert after[-1].reached
    assert final.velocity == pytest.approx(v2, abs=1e-9)
    assert_within(before + after, lim, dt)


@settings(max_examples=60, deadline=None)
@given(lim=LIMITS, angle=ANGLES, fraction=st.floats(0.05, 0.9), dt=DTS)
def test_stop_while_accelerating_stays_within_limits(lim, angle, fraction, dt):
    engine = MotionEngine(lim)
    engine.velocity(*polar(lim.speed, angle))
    engine_steps = max(1, int(fraction * 200))
    before, state = run(engine, MotionState(), dt, steps=engine_steps)
    engine.stop("smooth")
    after, final = run(engine, state, dt)
    assert after[-1].reached and final.velocity == (0.0, 0.0)
    assert final.acceleration == (0.0, 0.0)
    assert_within(before + after, lim, dt)


def test_a_fresh_engine_holds_the_robot_at_rest():
    engine = MotionEngine(Limits(0.5, 0.5, 1.8))
    assert engine.target_kind == "stop" and engine.stop_kind == "smooth"
    out = engine.step(MotionState(position=(1.0, 1.0)), 0.05)
    assert out.reached and out.state == MotionState(position=(1.0, 1.0))


@settings(max_examples=60, deadline=None)
@given(
    lim=LIMITS,
    cruise_angle=ANGLES,
    dist=st.floats(0.001, 5.0),
    angle=ANGLES,
    dt=DTS,
    extra=st.integers(0, 40),
)
def test_new_displacement_while_cruising_lands_within_limits(
    lim, cruise_angle, dist, angle, dt, extra
):
    engine = MotionEngine(lim)
    engine.velocity(*polar(lim.speed, cruise_angle))
    before, state = run(engine, MotionState(), dt)
    more, state = run(engine, state, dt, steps=extra)
    goal = np.add(state.position, polar(dist, angle))
    engine.move_by(*polar(dist, angle))
    after, final = run(engine, state, dt)
    assert after[-1].reached
    assert math.dist(final.position, goal) <= 1e-6
    assert_within(before + more + after, lim, dt)


@settings(max_examples=40, deadline=None)
@given(lim=LIMITS, target=st.tuples(st.floats(-3, 3), st.floats(-3, 3)))
def test_varying_dt_and_manhattan_land(lim, target):
    for planar in ("synchronized", "manhattan"):
        engine = MotionEngine(lim, planar=planar)
        engine.move_to(*target)
        state, steps, k = MotionState(), [], 0
        while not (steps and steps[-1].reached):
            dt = (0.01, 0.05, 0.02)[k % 3]
            steps.append(engine.step(state, dt))
            state, k = steps[-1].state, k + 1
        assert math.dist(state.position, target) <= 1e-6
        v = np.array([s.state.velocity for s in steps])
        a = np.array([s.state.acceleration for s in steps])
        j = np.array([s.jerk for s in steps])
        if planar == "manhattan":  # the limits hold per axis
            v, a, j = np.abs(v), np.abs(a), np.abs(j)
        else:  # the limits hold on the norm
            v, a, j = (np.hypot(*x.T)[:, None] for x in (v, a, j))
        assert v.max() <= lim.speed * (1 + REL)
        assert a.max() <= lim.accel * (1 + REL)
        assert j.max() <= lim.jerk * (1 + REL)


def test_emergency_stop_from_cruise_within_two_centimetres():
    lim = Limits(speed=0.1, accel=0.5, jerk=1.8)
    engine = MotionEngine(lim)
    engine.velocity(0.1, 0.0)
    _, state = run(engine, MotionState(), 0.05)
    engine.stop("emergency")
    steps, final = run(engine, state, 0.05)
    travelled = final.position[0] - state.position[0]
    assert travelled == pytest.approx(stopping_distance(0.1, EMERGENCY.accel, EMERGENCY.jerk))
    assert travelled < 0.02
    assert_within(steps, EMERGENCY, 0.05, speed=lim.speed)
    assert engine.stop_kind == "emergency" and engine.reached


def test_emergency_stop_while_accelerating_keeps_jerk_and_speed():
    lim = Limits(speed=0.3, accel=0.8, jerk=2.0)
    engine = MotionEngine(lim)
    engine.velocity(0.3, 0.0)
    before, state = run(engine, MotionState(), 0.02, steps=20)
    assert state.acceleration[0] > 0.1  # mid-ramp
    engine.stop("emergency")
    after, final = run(engine, state, 0.02)
    assert final.velocity == (0.0, 0.0)
    assert_within(after, EMERGENCY, 0.02, speed=lim.speed)


def test_hard_stop_in_one_step():
    engine = MotionEngine(Limits(0.5, 0.5, 1.8))
    state = MotionState(position=(1.0, 2.0), velocity=(0.1, -0.05))
    engine.stop("hard")
    out = engine.step(state, 0.05)
    assert out.reached and out.state.velocity == (0.0, 0.0)
    assert out.state.position == (1.0, 2.0)
    assert out.state.acceleration == pytest.approx((-2.0, 1.0))


def test_infeasible_state_after_limit_change_never_exceeds_speed():
    # a = 0.5 cannot be brought to zero at j = 1 before passing 0.1 m/s: jerk is raised instead.
    lim = Limits(speed=0.1, accel=0.5, jerk=1.0)
    engine = MotionEngine(lim)
    engine.velocity(0.1, 0.0)
    state = MotionState(velocity=(0.09, 0.0), acceleration=(0.5, 0.0))
    steps, final = run(engine, state, 0.01)
    speeds = [math.hypot(*s.state.velocity) for s in steps]
    assert max(speeds) <= 0.1 * (1 + REL)
    assert final.velocity == pytest.approx((0.1, 0.0))


def test_setting_the_same_intent_each_tick_keeps_the_plan():
    lim = Limits(0.5, 0.5, 1.8)
    once, every = MotionEngine(lim), MotionEngine(lim)
    once.velocity(0.4, 0.1)
    s1 = s2 = MotionState()
    for _ in range(30):
        every.velocity(0.4, 0.1)
        s1, s2 = once.step(s1, 0.05).state, every.step(s2, 0.05).state
    assert s1 == s2
    assert every.target_kind == "velocity" and every.target == (0.4, 0.1)


def test_state_from_outside_is_taken_as_is():
    engine = MotionEngine(Limits(0.5, 0.5, 1.8))
    engine.move_to(1.0, 0.0)
    _, state = run(engine, MotionState(), 0.05, steps=20)
    nudged = MotionState((state.position[0] - 0.05, 0.02), state.velocity, state.acceleration)
    _, final = run(engine, nudged, 0.05)
    assert math.dist(final.position, (1.0, 0.0)) <= 1e-9


def test_velocity_target_is_capped_at_the_speed_limit():
    engine = MotionEngine(Limits(0.2, 0.5, 1.8))
    engine.velocity(3.0, 4.0)
    _, state = run(engine, MotionState(), 0.05)
    assert state.velocity == pytest.approx((0.12, 0.16))


def test_bad_arguments_raise_value_errors():
    lim = Limits(0.5, 0.5, 1.8)
    with pytest.raises(ValueError, match="profile"):
        MotionEngine(lim, profile="fast")
    with pytest.raises(ValueError, match="planar"):
        MotionEngine(lim, planar="diagonal")
    engine = MotionEngine(lim)
    with pytest.raises(ValueError, match="stop kind"):
        engine.stop("now")
    with pytest.raises(ValueError, match="finite"):
        engine.move_to(math.nan, 0.0)
    with pytest.raises(ValueError, match="dt"):
        engine.step(MotionState(), 0.0)


def test_move_on_ruckig_profile_boundary_lands():
    # 2a³/j² exactly (plus float noise): Ruckig 0.19.4 rejects it unless the limits are shaved.
    lim = Limits(speed=1.0, accel=0.05, jerk=0.5)
    engine = MotionEngine(lim)
    engine.move_by(0.0010000000000000009, 0.0)
    steps, final = run(engine, MotionState(), 0.01)
    assert final.position == (0.0010000000000000009, 0.0)
    assert len(steps) * 0.01 == pytest.approx(rest_to_rest_duration(0.001, lim), abs=0.01)


def test_emergency_limits_are_never_gentler_than_the_mission():
    # the fixed rule (a glass-aware stop may be gentler where the glass needs it,
    # docs/motion.md#glass-aware-emergency-stops)
    engine = MotionEngine(Limits(speed=1.0, accel=3.0, jerk=50.0), glass_stops=False)
    assert engine.emergency_limits == Limits(speed=1.0, accel=3.0, jerk=50.0)
    engine.velocity(1.0, 0.0)
    _, state = run(engine, MotionState(), 0.01, steps=10)  # accelerating at 3 m/s²
    engine.stop("emergency")
    steps, final = run(engine, state, 0.01)
    assert final.position[0] - state.position[0] < 0.05
    assert_within(steps, engine.emergency_limits, 0.01)


def test_a_motion_ruckig_cannot_plan_is_a_motion_error_not_a_raw_runtime_error():
    from waiterbt.core.errors import MotionError, WaiterbtError
    from waiterbt.motion.plan import Planner

    with pytest.raises(MotionError) as info:
        Planner()._solve(0.0, 0.0, 0.0, Limits(0.1, 0.1, 0.1), target_p=1e300)
    assert isinstance(info.value, WaiterbtError)
    assert str(info.value).startswith("motion engine: no jerk-limited trajectory from position 0")
    assert "to position 1e+300 m under speed 0.1 m/s" in str(info.value)
