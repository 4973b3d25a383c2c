"""What the run's parts outside the loop may read of a run: :class:`RunView`, read only.

The summary (:mod:`~waiterbt.runtime.summary`) and the recorders
(:mod:`~waiterbt.runtime.records`) are handed the running
:class:`~waiterbt.runtime.runner.Run`, but they see it through :class:`RunView` (read-only
properties: a recorder cannot tick the run or change it); the stop handling
(:mod:`~waiterbt.runtime.stopping`) through :class:`RunControl`, which may tick it. None of
them imports the runner (which imports them): the import graph stays free of cycles
(docs/architecture.md).
"""

from __future__ import annotations

from array import array
from typing import Any, Protocol

import py_trees

from waiterbt.drivers.base import Driver
from waiterbt.drivers.simulated import SimulatedDriver, Truth
from waiterbt.mission.model import Mission
from waiterbt.motion.engine import MotionEngine
from waiterbt.nodes.run_context import MissionContext
from waiterbt.robot.profile import RobotProfile
from waiterbt.runtime.interrupts import Interrupts
from waiterbt.runtime.outcome import Ending, StallWatch
from waiterbt.world.model import World


class RunView(Protocol):
    """A running run, read only: what its recorders and its summary see.

    A recorder is handed one in ``open``, ``tick`` and ``close``
    (:class:`~waiterbt.runtime.records.Recorder`); it may add summary fields to ``notes``
    and must change nothing else.
    """

    @property
    def mission(self) -> Mission:
        """The mission being run."""

    @property
    def seed(self) -> int:
        """The run's seed."""

    @property
    def dt(self) -> float:
        """The tick period, s."""

    @property
    def engine(self) -> MotionEngine:
        """The motion engine (read it; the nodes command it)."""

    @property
    def ctx(self) -> MissionContext:
        """The run's context: clock, observation, counters, the e-stop guards' rules."""

    @property
    def robot(self) -> RobotProfile:
        """The robot profile."""

    @property
    def world(self) -> World | None:
        """The concrete world of the run (None: an empty, unbounded one)."""

    @property
    def tree(self) -> py_trees.behaviour.Behaviour:
        """The tree's root (read its nodes; never tick it)."""

    @property
    def driver(self) -> Driver | None:
        """The driver (None until it is open)."""

    @property
    def sim(self) -> SimulatedDriver | None:
        """The driver as a simulated world (ground truth, guests); None for a real robot."""

    @property
    def driver_name(self) -> str:
        """What the summary calls the driver."""

    @property
    def ticks(self) -> int:
        """The ticks so far."""

    @property
    def vx(self) -> array[float]:
        """Every commanded forward velocity so far, m/s."""

    @property
    def vy(self) -> array[float]:
        """Every commanded leftward velocity so far, m/s."""

    @property
    def jitter(self) -> list[float]:
        """Each realtime tick's lateness, s."""

    @property
    def status(self) -> str:
        """``running``, then the outcome (``docs/outcomes.md``)."""

    @property
    def wall_start(self) -> float:
        """``time.monotonic()`` when the run started."""

    @property
    def truth(self) -> Truth | None:
        """The last ground truth (a simulated world's), else None."""

    @property
    def ending(self) -> Ending | None:
        """How the run ended (collided, spilled, held ...), once it has."""

    @property
    def stall(self) -> StallWatch:
        """The no-progress watch (held detection, e-stops in place)."""

    @property
    def notes(self) -> dict[str, Any]:
        """Extra summary fields a part of the run adds (a capped trace says where)."""


class RunControl(RunView, Protocol):
    """A run as its stop handling (:mod:`~waiterbt.runtime.stopping`) drives it: the view,
    its pace, and one more tick or wait of the loop."""

    @property
    def realtime(self) -> bool:
        """Whether the loop waits for wall-clock deadlines (always on something real)."""

    @property
    def interrupts(self) -> Interrupts:
        """Ctrl-C and kills noted since the loop started (:mod:`~waiterbt.runtime.interrupts`)."""

    def tick(self, tree: bool) -> py_trees.common.Status:
        """One pass of the loop (``tree=False``: without ticking the tree)."""

    def wait(self, deadline: float) -> float:
        """Sleep until the absolute ``deadline``; returns the next one."""
