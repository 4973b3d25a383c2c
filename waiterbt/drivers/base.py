"""The one small interface every driver implements, and choosing a driver by name.

Like python-can's ``BusABC``: the simulator (``drivers/sim.py``, the "virtual" device that
tests and users run without hardware) and the real robot (``drivers/hardware.py``) both
implement :class:`Driver`, and the runner picks one with ``--driver NAME``.

One control tick, in order (STYLE.md): ``read()`` -> tree tick -> engine step ->
``command(vx, vy)`` -> ``advance(dt_s)``.
"""

from __future__ import annotations

import contextlib
import importlib
import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from waiterbt.errors import UsageError

if TYPE_CHECKING:
    from waiterbt.robot import RobotProfile


@dataclass(frozen=True)
class Observation:
    """What the robot knows at one instant.

    ``ranges``: the 8 IR ranges in metres, sensor 0..7. ``math.inf``: nothing seen (out of
    range or a black object); ``-math.inf``: closer than the minimum range; ``math.nan``: no
    data (sensor masked or reading lost). ``pose`` and ``velocity`` are odometry (x, y) in the
    start frame, m and m/s.
    """

    t: float
    ranges: tuple[float, ...]
    pose: tuple[float, float] = (0.0, 0.0)
    velocity: tuple[float, float] = (0.0, 0.0)


@dataclass
class Truth:
    """Ground truth a simulator knows and a real robot does not."""

    x: float
    y: float
    slosh_ratio: float  # current liquid rise / freeboard
    slosh_peak_ratio: float  # largest so far
    spilled: bool
    collisions: int
    distance_m: float  # true path length so far
    events: list[str] = field(default_factory=list)  # events since the last advance()


class Driver(ABC):
    """A robot base with its IR array: the simulator or the real hardware."""

    #: name used with ``--driver``
    name: str = "?"

    @classmethod
    @abstractmethod
    def open(cls, robot: RobotProfile, world: Any, seed: int) -> Driver:
        """Open the device (or build the simulated world) for ``robot``."""

    @abstractmethod
    def read(self) -> Observation:
        """The latest observation. Raises :class:`~waiterbt.errors.DriverError` on a fault
        (including data older than allowed): a driver never returns stale data as fresh."""

    @abstractmethod
    def command(self, vx: float, vy: float) -> None:
        """Command a body velocity in m/s (x forward, y left) until the next command."""

    def advance(self, dt_s: float) -> None:  # noqa: B027 - optional, hardware lets time pass
        """Let ``dt_s`` seconds pass. The simulator integrates its world; hardware does nothing
        (the runner's clock waits)."""

    def stop(self) -> None:
        """Command zero velocity, with whatever can still be sent. Never raises."""
        # stopping must not fail on a broken device
        with contextlib.suppress(Exception):
            self.command(0.0, 0.0)

    @abstractmethod
    def close(self) -> None:
        """Stop the robot and release every port. Safe to call twice."""

    def truth(self) -> Truth | None:
        """Ground truth, in simulation only."""
        return None

    def __enter__(self) -> Driver:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


#: name -> "module:Class"; imported only when chosen, so the simulator never needs pyserial
#: drivers and the hardware never needs the simulator.
DRIVERS = {
    "sim": "waiterbt.drivers.sim:SimDriver",
    "hardware": "waiterbt.drivers.hardware:HardwareDriver",
}


def driver_class(name: str) -> type[Driver]:
    """The driver class registered under ``name``."""
    try:
        target = DRIVERS[name]
    except KeyError:
        raise UsageError(f"unknown driver '{name}' (known: {', '.join(DRIVERS)})") from None
    module, cls = target.split(":")
    return getattr(importlib.import_module(module), cls)


def open_driver(name: str, robot: RobotProfile, world: Any, seed: int) -> Driver:
    """Open the driver called ``name`` for ``robot`` (``world`` is used by the simulator)."""
    return driver_class(name).open(robot=robot, world=world, seed=seed)


def combine_ranges(readings: Sequence[float], mean: bool = False) -> float:
    """One range (m) from several sensors' readings: their minimum (or mean, report style).

    ``+inf`` is nothing seen; ``-inf`` (too close to measure) counts as 0 m; NaN readings are
    "no data" and are skipped; if every reading is NaN the result is NaN, which callers must
    never treat as free.
    """
    values = [0.0 if r == -math.inf else r for r in readings if r == r]
    if not values:
        return math.nan
    return sum(values) / len(values) if mean else min(values)
