"""The whole robot emulated: a Multiflex and a Dynamixel bus on ptys, and a profile for them.

    with emulated_robot(tmp_path, ranges=lambda t_s: [1.0] * 8) as robot:
        driver = HardwareDriver.open(load_robot(robot.path))
        ...  # or: waiterbt run MISSION --driver hardware --robot robot.path

``ranges`` is what the IR array sees (8 ranges in m, or a callable of the time since start
in s: a simulator can supply it); the wheels follow their Goal Velocity with ``lag_s`` and
``robot.bus.goal(servo)`` gives what was commanded (0.229 rpm units).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from tests.drivers.emulated_dynamixel import EmulatedDynamixelBus
from tests.drivers.emulated_multiflex import EmulatedMultiflex, RangeSource


@dataclass
class EmulatedRobot:
    path: Path  # the robot profile YAML pointing at both ptys
    ir: EmulatedMultiflex
    bus: EmulatedDynamixelBus


@contextlib.contextmanager
def emulated_robot(
    tmp_path: Path,
    ranges: RangeSource = (1.0,) * 8,
    rate_hz: float = 50.0,
    lag_s: float = 0.05,
    max_age_s: float = 0.2,
    watchdog_s: float = 0.5,
    velocity_limit: int = 210,
) -> Iterator[EmulatedRobot]:
    """Start both emulated devices and write ``tmp_path/robot.yaml`` for them."""
    with (
        EmulatedMultiflex(ranges=ranges, rate_hz=rate_hz) as ir,
        EmulatedDynamixelBus(lag_s=lag_s, velocity_limit=velocity_limit) as bus,
    ):
        path = Path(tmp_path) / "robot.yaml"
        path.write_text(
            "robot: emulated\n"
            "ir:\n"
            f"  port: {ir.port}\n"
            f"  max_age: {max_age_s} s\n"
            "wheels:\n"
            f"  port: {bus.port}\n"
            f"  watchdog: {watchdog_s} s\n"
        )
        yield EmulatedRobot(path, ir, bus)
