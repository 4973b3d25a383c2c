import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from waiterbt.motion.kinematics import forward_matrix, inverse_matrix, saturate
from waiterbt.motion.slosh import Glass, simulate_slosh
from waiterbt.robot.profile import DEFAULT, WheelConfig
from waiterbt.sim.base import OmniBase

WHEELS = DEFAULT.wheels
speeds = st.floats(-0.6, 0.6, allow_nan=False)


def _wheels_by_hand(vx: float, vy: float, wz: float) -> list[float]:
    """docs/hardware.md's kinematics, written out: w_i = (-sin a_i vx + cos a_i vy + L wz) / r."""
    r, length = WHEELS.radius_m, WHEELS.base_m
    return [(-math.sin(a) * vx + math.cos(a) * vy + length * wz) / r for a in WHEELS.angles_rad]


@settings(max_examples=50, deadline=None)
@given(speeds, speeds, st.floats(-2.0, 2.0))
def test_the_kinematics_match_the_written_out_formula(vx, vy, wz):
    """Both matrices against the formula, not against each other: a sign error in the
    inverse is not cancelled by the same error in the forward matrix."""
    m = inverse_matrix(WHEELS.angles_rad, WHEELS.radius_m, WHEELS.base_m)
    f = forward_matrix(WHEELS.angles_rad, WHEELS.radius_m, WHEELS.base_m)
    wheels = _wheels_by_hand(vx, vy, wz)
    np.testing.assert_allclose(m @ [vx, vy, wz], wheels, atol=1e-12)
    np.testing.assert_allclose(f @ wheels, [vx, vy, wz], atol=1e-12)


def test_the_kinematics_at_hand_checked_points():
    m = inverse_matrix(WHEELS.angles_rad, WHEELS.radius_m, WHEELS.base_m)
    r, length = WHEELS.radius_m, WHEELS.base_m
    # spinning in place: every wheel turns the same way at L wz / r
    np.testing.assert_allclose(m @ [0.0, 0.0, 1.0], [length / r] * 3, atol=1e-12)
    # straight ahead (x): wheel 0 at angle 0 does not turn; wheels 1 and 2 turn opposite ways
    w = m @ [0.1, 0.0, 0.0]
    assert w[0] == pytest.approx(0.0, abs=1e-12)
    assert w[1] == pytest.approx(-math.sin(math.radians(120)) * 0.1 / r) and w[1] < 0 < w[2]


@settings(max_examples=50, deadline=None)
@given(st.floats(0.0, 2 * math.pi), st.floats(0.05, 3.0))
def test_wheel_saturation_keeps_the_direction(angle, speed):
    base = OmniBase(WHEELS, 0.1, Glass())
    vx, vy = speed * math.cos(angle), speed * math.sin(angle)
    base.command(vx, vy)
    ux, uy = base.u
    assert ux * vy - uy * vx == pytest.approx(0.0, abs=1e-12)  # parallel
    assert ux * vx + uy * vy > 0  # same sense
    wheels = base.wheel_speeds(ux, uy)
    assert np.max(np.abs(wheels)) <= WHEELS.max_speed_rad_s * (1 + 1e-12)
    _, factor = saturate(base.wheel_speeds(vx, vy), WHEELS.max_speed_rad_s)
    assert math.hypot(ux, uy) == pytest.approx(speed * factor)


def test_motor_lag_step_response_is_63_percent_at_tau():
    tau = 0.1
    base = OmniBase(WHEELS, tau, Glass())
    base.command(0.2, 0.0)
    for _ in range(10):
        base.advance(tau / 10)
    assert base.velocity[0] == pytest.approx(0.2 * (1 - math.exp(-1)), rel=1e-9)
    assert base.velocity[0] / 0.2 == pytest.approx(0.632, abs=0.001)
    # and the position is the exact integral of the exponential approach
    assert base.position[0] == pytest.approx(0.2 * (tau - tau * (1 - math.exp(-1))), rel=1e-9)


def test_step_size_does_not_change_the_motion():
    a, b = OmniBase(WHEELS, 0.1, Glass()), OmniBase(WHEELS, 0.1, Glass())
    for base, dt, n in ((a, 0.05, 40), (b, 0.01, 200)):
        base.command(0.1, -0.05)
        for _ in range(n):
            base.advance(dt)
    np.testing.assert_allclose(a.x, b.x, atol=1e-12)


def test_liquid_follows_the_true_acceleration_of_the_lagged_base():
    # the base's built-in slosh equals simulate_slosh fed the analytic acceleration
    tau, glass = 0.1, Glass()
    base = OmniBase(WHEELS, tau, glass, sample_s=0.001)
    base.command(0.1, 0.0)
    rises = [base.advance(0.001) for _ in range(1000)]
    t = np.arange(0, 1001) * 0.001
    ax = 0.1 / tau * np.exp(-t / tau)
    ax[0] = 0.0  # the command arrives at t = 0+
    reference = simulate_slosh(t, ax, 0 * t, glass)
    assert max(rises) == pytest.approx(reference.max(), rel=0.01)


def test_without_lag_a_speed_step_kicks_the_liquid_like_an_impulse():
    glass = Glass()
    base = OmniBase(WHEELS, 0.0, glass)
    base.command(0.1, 0.0)
    assert base.velocity == pytest.approx((0.1, 0.0))
    peak = max(base.advance(0.01) for _ in range(100))
    assert peak == pytest.approx(0.0068, rel=0.05)


def test_halt_stops_dead():
    base = OmniBase(WheelConfig(), 0.1, Glass())
    base.command(0.3, 0.0)
    for _ in range(20):
        base.advance(0.05)
    base.halt()
    assert base.velocity == (0.0, 0.0)


def test_place_moves_the_base_and_its_position_follows_every_step():
    """position is kept as floats beside the state: place() (the simulator's stop at a
    contact) and advance() must both move it, to the state's own row 0."""
    glass = Glass.from_config(DEFAULT.glass)
    base = OmniBase(WHEELS, WHEELS.motor_lag_s, glass, (1.0, 2.0))
    assert base.position == (1.0, 2.0)
    base.command(0.3, -0.2)
    base.advance(0.05)
    assert base.position == tuple(base.x[0].tolist()) != (1.0, 2.0)
    base.place((0.5, 0.25))
    assert base.position == (0.5, 0.25) == tuple(base.x[0].tolist())
    base.advance(0.05)
    assert base.position == tuple(base.x[0].tolist()) != (0.5, 0.25)
