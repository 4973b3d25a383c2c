"""The ``slosh`` profile: the S-curve shaped for the glass's first mode (docs/motion.md)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from waiterbt.mission import load_mission
from waiterbt.motion.engine import MotionEngine, MotionState
from waiterbt.motion.limits import Limits
from waiterbt.motion.shaping import SHAPERS, Shaper
from waiterbt.motion.slosh import Glass
from waiterbt.robot.profile import DEFAULT
from waiterbt.sim.base import OmniBase

DT = 0.05
GLASS = Glass()
LEG = (1.03, 1.03)


def drive(engine: MotionEngine, legs, glass: Glass = GLASS, settle_s: float = 3.0):
    """Drive ``legs`` on the lagging simulated base: (ticks, peak rise m, residual m, states)."""
    base = OmniBase(DEFAULT.wheels, DEFAULT.wheels.motor_lag_s, glass)
    state, ticks, peak, states = MotionState(), 0, 0.0, []
    for dx, dy in legs:
        engine.move_by(dx, dy)
        for _ in range(10000):
            out = engine.step(state, DT)
            state = out.state
            states.append(state)
            base.command(*state.velocity)
            peak = max(peak, base.advance(DT))
            ticks += 1
            if out.reached:
                break
        else:
            raise AssertionError("the move never ended")
    base.command(0.0, 0.0)
    residual = 0.0
    for k in range(round(settle_s / DT)):
        rise = base.advance(DT)
        peak = max(peak, rise)
        if k * DT >= 1.0:
            residual = max(residual, rise)
    return ticks, peak, residual, states


@pytest.mark.parametrize("kind", SHAPERS)
def test_shapers_sum_to_one_and_cancel_the_modelled_mode(kind):
    shaper = Shaper.design(kind, GLASS.omega1, GLASS.damping)
    assert sum(shaper.amplitudes) == pytest.approx(1.0, abs=1e-12)
    assert all(a > 0 for a in shaper.amplitudes)
    expected = 0.05 if kind == "ei" else 0.0  # EI is designed for a 5 % residual at the mode
    assert shaper.residual(GLASS.omega1, GLASS.damping) == pytest.approx(expected, abs=0.01)


def test_robust_shapers_leave_less_residual_off_the_model():
    off = 0.9 * GLASS.omega1  # a glass 20 % wider rings about 10 % lower
    res = {k: Shaper.design(k, GLASS.omega1, GLASS.damping).residual(off, 0.01) for k in SHAPERS}
    assert res["zvd"] < res["zv"] and res["ei"] < res["zv"]


def test_slosh_profile_lands_exactly_within_the_limits():
    lim = Limits(0.5, 1.4, 64.0)
    engine = MotionEngine(lim, profile="slosh", glass=GLASS)
    _, _, _, states = drive(engine, [LEG, (1.03, -1.03)])
    assert states[-1].position == pytest.approx((2.06, 0.0), abs=1e-9)
    assert states[-1].velocity == (0.0, 0.0)
    v = np.array([s.velocity for s in states])
    a = np.array([s.acceleration for s in states])
    assert np.hypot(v[:, 0], v[:, 1]).max() <= lim.speed * (1 + 1e-9)
    assert np.hypot(a[:, 0], a[:, 1]).max() <= lim.accel * (1 + 1e-9)
    jerk = np.diff(a, axis=0) / DT
    assert np.hypot(jerk[:, 0], jerk[:, 1]).max() <= lim.jerk * (1 + 1e-6)


def test_slosh_profile_leaves_no_residual_where_the_s_curve_rings():
    # the same brisk limits: the plain S-curve rings after each leg, the shaped one does not
    lim = Limits(0.5, 1.4, 64.0)
    _, _, plain, _ = drive(MotionEngine(lim), [LEG])
    _, _, shaped, _ = drive(MotionEngine(lim, profile="slosh", glass=GLASS), [LEG])
    assert plain > 2e-3  # measured 2.55 mm
    assert shaped < 0.15 * plain  # measured 0.25 mm (the 20 Hz command steps)


def test_slosh_profile_is_faster_than_the_tuned_s_curve_under_half_the_freeboard():
    # the rhombus: ZV-shaped at 1.4 / 64 against the best S-curve of bench/motion_quality.py
    # (0.8 / 16); both under half the freeboard
    route = [LEG, (1.03, -1.03), (-1.03, -1.03), (-1.03, 1.03)]
    ticks_s, peak_s, _, _ = drive(
        MotionEngine(Limits(0.5, 1.4, 64.0), profile="slosh", glass=GLASS), route
    )
    ticks_o, peak_o, _, _ = drive(MotionEngine(Limits(0.5, 0.8, 16.0)), route)
    assert peak_s < 0.5 * GLASS.freeboard_m and peak_o < 0.5 * GLASS.freeboard_m
    assert ticks_s * DT == pytest.approx(13.8, abs=0.01)
    assert ticks_o * DT == pytest.approx(14.4, abs=0.01)


@pytest.mark.parametrize(
    "field,factor", [("fill_m", 0.8), ("fill_m", 1.2), ("radius_m", 0.8), ("radius_m", 1.2)]
)
def test_slosh_profile_never_spills_with_the_glass_20_percent_off(field, factor):
    real = replace(GLASS, **{field: getattr(GLASS, field) * factor})
    route = [LEG, (1.03, -1.03)]
    engine = MotionEngine(Limits(0.5, 1.4, 64.0), profile="slosh", glass=GLASS)
    _, peak, _, _ = drive(engine, route, glass=real)
    assert peak < 0.6 * GLASS.freeboard_m  # measured at most 0.589 (R + 20 %)


def test_a_retarget_mid_move_stays_within_the_limits_and_lands():
    lim = Limits(0.5, 1.4, 64.0)
    engine = MotionEngine(lim, profile="slosh", glass=GLASS)
    state = MotionState()
    engine.move_to(2.0, 0.0)
    for _ in range(20):
        state = engine.step(state, DT).state
    engine.move_to(1.0, 1.0)  # off the line of motion, at speed
    for _ in range(400):
        out = engine.step(state, DT)
        dvx, dvy = (out.state.velocity[k] - state.velocity[k] for k in (0, 1))
        assert math.hypot(dvx, dvy) <= lim.accel * DT * (1 + 1e-9)
        assert math.hypot(*out.state.acceleration) <= lim.accel * (1 + 1e-9)
        state = out.state
        if out.reached:
            break
    assert out.reached and state.position == pytest.approx((1.0, 1.0), abs=1e-9)


def test_unknown_shaper_is_a_value_error():
    with pytest.raises(ValueError, match="shaper"):
        MotionEngine(Limits(0.1, 0.1, 0.1), profile="slosh", shaper="zzv")


def test_limits_profile_slosh_in_a_mission(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(
        "mission: s\nlimits: {speed: 0.5, accel: 1.4, jerk: 64, profile: slosh}\ntree: dock\n"
    )
    assert load_mission(path).profile == "slosh"
    path.write_text("mission: s\nlimits: {speed: 0.5}\ntree: dock\n")
    assert load_mission(path).profile == "optimal"
