"""The fixed-rate mission loop: one tick is one pass down the page, never back.

    driver.read() -> context (observation, mission clock) -> tree tick (nodes set intents on
    the motion engine) -> [driver.notice(requests)] -> engine step -> driver.command() ->
    [driver.truth()] -> recorders -> driver.advance()

(the bracketed calls only on a :class:`~waiterbt.drivers.simulated.SimulatedDriver`).

Time is simulated by default (a run goes as fast as the CPU allows); with ``realtime`` the
loop waits for absolute deadlines ``start + k * dt`` (no drift) and records each tick's
lateness as jitter. However a run ends -- the tree finishing, the duration running out,
a collision or a spill (simulation), the robot held without progress, Ctrl-C or a driver
fault -- the robot is brought to rest (:mod:`~waiterbt.runtime.stopping`) and the records are
closed (:mod:`~waiterbt.runtime.records`, the summary in :mod:`~waiterbt.runtime.summary`).
The statuses and their exit codes are in :mod:`~waiterbt.runtime.outcome` and
``docs/outcomes.md``.
"""

from __future__ import annotations

import gc
import math
import time
from array import array
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import py_trees

from waiterbt.core.errors import DriverError, MotionError, UsageError
from waiterbt.drivers.base import Driver
from waiterbt.drivers.simulated import SimulatedDriver, Truth, time_is_simulated
from waiterbt.mission import Mission, build_tree
from waiterbt.mission.resolve import robot_option, world_option
from waiterbt.motion.engine import MotionEngine
from waiterbt.motion.slosh import Glass
from waiterbt.nodes.base import MotionLeaf
from waiterbt.nodes.run_context import MissionContext
from waiterbt.plugins import driver_class
from waiterbt.robot.perception import Observation
from waiterbt.robot.profile import RobotProfile
from waiterbt.runtime.interrupts import Interrupts, deferred
from waiterbt.runtime.outcome import (
    DEFAULT_SIM_DURATION_S,
    EXIT_CODES,
    HOLD_LIMIT_S,
    Ending,
    StallWatch,
)
from waiterbt.runtime.records import CsvTrace, Recorder, SummaryJson, TickRecord
from waiterbt.runtime.stopping import STOP_TIMEOUT_S, bring_to_rest, halt
from waiterbt.runtime.summary import summarise
from waiterbt.runtime.transitions import Transition, TransitionLog
from waiterbt.world.events import Collision, Spill, WorldEvent
from waiterbt.world.model import World
from waiterbt.world.places import NavMap
from waiterbt.world.randomise import sample_world

__all__ = ["EXIT_CODES", "STOP_TIMEOUT_S", "Run", "RunOptions", "RunResult", "run_mission"]

#: wall seconds between rewrites of the summary file (and progress reports) during a run
PROGRESS_PERIOD_S = 1.0
#: a simulator event that ends the run -> (status, reason)
INCIDENTS: dict[type[WorldEvent], tuple[str, str]] = {
    Collision: ("collided", "the robot touched a wall, an object or a guest"),
    Spill: ("spilled", "the drink rose over the rim of the glass"),
}

_NO_TRANSITIONS: Sequence[Transition] = ()


@dataclass
class RunOptions:
    """What ``waiterbt run`` was asked for; None means "as the mission says".

    ``robot`` and ``world`` are shipped names (``ballroom``), file paths relative to the
    working directory, or already loaded objects. ``recorders`` get every
    tick (:class:`~waiterbt.runtime.records.Recorder`); ``keep_transitions`` keeps every
    node status change of the run in :attr:`Run.transitions`. ``hold_limit_s``: mission
    time without progress while a motion node runs before the run ends ``held`` (None: the
    default, :data:`~waiterbt.runtime.outcome.HOLD_LIMIT_S`; ``inf``: never).
    """

    seed: int | None = None
    duration_s: float | None = None
    world: str | World | None = None
    driver: str = "sim"
    robot: str | RobotProfile | None = None
    #: tick on the wall clock (a driver of something real always does, whatever this says)
    realtime: bool = False
    trace: str | None = None
    summary: str | None = None
    progress: Callable[[dict[str, Any]], None] | None = None
    recorders: Sequence[Recorder] = ()
    keep_transitions: bool = False
    #: with ``realtime`` on simulated time: mission seconds per wall second (2.0 runs twice
    #: as fast as life); a driver of something real goes as fast as life
    speed: float = 1.0
    hold_limit_s: float | None = None


@dataclass
class RunResult:
    summary: dict[str, Any]
    exit_code: int
    jitter_s: list[float] = field(default_factory=list)
    transitions: list[Transition] = field(default_factory=list)


def _robot_of(value: str | RobotProfile | None, mission: Mission) -> RobotProfile:
    """The run's robot: an override (a profile, or a name or path read once here), else the
    mission's, resolved when it was loaded."""
    if isinstance(value, RobotProfile):
        return value
    return robot_option(value) if value else mission.robot


def _world_of(value: str | World | None, mission: Mission, seed: int) -> World | None:
    """The run's world: an override as given (a world, or a name or path read once here and
    sampled), else the mission's loaded world sampled with the run's seed."""
    if isinstance(value, World):
        return value
    # a randomised world is sampled from the run's seed: the same seed, the same evening
    return sample_world(world_option(value), seed) if value else mission.world_for(seed)


def _driver_name(driver: Driver, fallback: str) -> str:
    """The name a run reports for a driver passed open: its own ``name``, else ``fallback``."""
    return driver.name if driver.name != Driver.name else fallback


def _map_of(mission: Mission, world: World | None) -> NavMap | None:
    """The robot's map: the mission's ``map:`` file, else the run's world's static objects."""
    found = mission.map_of(world)
    return NavMap(found) if found is not None else None


class Run:
    """One run of one mission on one driver. Use :func:`run_mission` unless you need the parts."""

    def __init__(self, mission: Mission, options: RunOptions, driver: Driver | None = None):
        self.mission = mission
        self.options = options
        self.seed = mission.seed if options.seed is None else options.seed
        self.duration_s = (
            options.duration_s if options.duration_s is not None else mission.duration_s
        )
        #: the driver's class: what it implements decides the cap, the truth and the requests
        self.driver_cls: type[Driver] = (
            type(driver) if driver is not None else driver_class(options.driver)
        )
        simulated = time_is_simulated(self.driver_cls)
        #: a run on simulated time with no duration would run for ever: it gets the default cap
        self.capped = self.duration_s is None and simulated
        if self.capped:
            self.duration_s = DEFAULT_SIM_DURATION_S
        self.robot: RobotProfile = _robot_of(options.robot, mission)
        self.world: World | None = _world_of(options.world, mission, self.seed)
        self.dt = 1.0 / mission.tick_hz
        #: the loop waits for wall-clock deadlines: when asked, and always on something real
        self.realtime = options.realtime or not simulated
        self.wall_dt = self.dt / options.speed if simulated else self.dt  # the realtime period
        self.engine = MotionEngine(
            mission.limits,
            mission.emergency,
            profile=mission.profile,
            planar=mission.planar,
            seed_profile=mission.seed_profile,
            glass=Glass.from_config(self.robot.glass),
            lag_s=self.robot.wheels.motor_lag_s,
        )
        # odometry (and so every node) works in the start frame: the robot starts at (0, 0)
        goals: tuple[tuple[float, float], ...] = ()
        if self.world is not None:
            sx, sy = self.world.start
            goals = tuple((gx - sx, gy - sy) for gx, gy in self.world.goals)
        self.ctx = MissionContext(
            robot=self.robot,
            engine=self.engine,
            dt_s=self.dt,
            seed=self.seed,
            goals=goals,
            nav_map=_map_of(mission, self.world),
        )
        self.tree = build_tree(mission)
        self.driver = driver
        self.driver_name = (
            options.driver if driver is None else _driver_name(driver, type(driver).__name__)
        )
        # --trace and --summary (and RunOptions.trace, .summary) are recorders like the rest
        recorders: list[Recorder] = [CsvTrace(options.trace)] if options.trace else []
        recorders += [SummaryJson(options.summary)] if options.summary else []
        recorders += list(options.recorders)
        self.recorders = recorders
        #: the recorders told of each summary the run makes (``on_summary``: --summary)
        self.summary_readers = [r for r in recorders if callable(getattr(r, "on_summary", None))]
        wants = options.keep_transitions or any(
            getattr(r, "wants_transitions", False) for r in recorders
        )
        self.transition_log = (
            TransitionLog(self.tree, keep=options.keep_transitions) if wants else None
        )
        self.ticks = 0
        self.vx = array("d")
        self.vy = array("d")
        self.jitter: list[float] = []
        self.status = "running"
        self.ending: Ending | None = None
        limit = HOLD_LIMIT_S if options.hold_limit_s is None else options.hold_limit_s
        self.stall = StallWatch(limit)
        #: extra summary fields set by recorders (a capped trace says so)
        self.notes: dict[str, Any] = {}
        self.wall_start = time.monotonic()
        self._last_report = self.wall_start
        self.truth: Truth | None = None
        self.final_summary: dict[str, Any] = {}
        self._opened: list[Recorder] = []
        #: Ctrl-C and kills noted while the loop runs, acted on between ticks
        #: (:mod:`~waiterbt.runtime.interrupts`)
        self.interrupts = Interrupts()

    @property
    def sim(self) -> SimulatedDriver | None:
        """The driver as a simulated world (ground truth, guests, requests), else None."""
        driver = self.driver
        return driver if isinstance(driver, SimulatedDriver) else None

    @property
    def transitions(self) -> list[Transition]:
        """Every node status change so far (with ``keep_transitions``; else empty)."""
        return self.transition_log.all if self.transition_log is not None else []

    # --- the run -----------------------------------------------------------------------------
    def execute(self) -> RunResult:
        """Open the driver and the records, run the loop, stop the robot, close everything."""
        exit_code = 0
        # from the loop's start until the records are closed, an interrupt is taken between
        # two ticks, never in the middle of one (a record half written)
        signals = ExitStack()
        try:
            if self.driver is None:
                self.driver = self.driver_cls.open(
                    robot=self.robot, world=self.world, seed=self.seed
                )
                # reported by the name it was chosen by (a plug-in's entry point name)
            py_trees.trees.setup(self.tree, context=self.ctx)
            for recorder in self.recorders:
                recorder.open(self)
                self._opened.append(recorder)
            signals.enter_context(deferred(self.interrupts))
            exit_code = self._frozen_loop()
        except KeyboardInterrupt:
            self._end("interrupted", "interrupted (Ctrl-C or a kill)")
            bring_to_rest(self, emergency=True)
            exit_code = EXIT_CODES["interrupted"]
        except DriverError as exc:
            self._end("fault", str(exc))
            halt(self)
            raise
        except MotionError as exc:  # the records keep it; the CLI prints one line, exit 1
            self._end("error", str(exc))
            halt(self)
            raise
        finally:
            if self.status == "running":  # an unexpected error: still stop and keep the data
                self._end("error", "an unexpected error in waiterbt (a bug: please report it)")
                halt(self)
            try:
                self._finish()
            finally:
                signals.close()
        return RunResult(self.final_summary, exit_code, self.jitter, self.transitions)

    def _frozen_loop(self) -> int:
        """The loop, with everything built before it kept out of the garbage collector's
        sweeps (``gc.freeze``): the tree, the world, the driver and the recorders live for
        the whole run, and sweeping them again and again cost about a tenth of a simulated
        tick (``docs/benchmarks.md``). They go back to the collector when the loop ends.
        Only the young generations are collected first: a full collection walked every
        object of the process (40 ms a run, a sixth of a short run's set-up in a sweep's
        worker); garbage already old waits in the frozen set until the loop ends."""
        gc.collect(1)
        gc.freeze()
        try:
            return self._loop()
        finally:
            gc.unfreeze()

    def _loop(self) -> int:
        deadline = time.monotonic()
        duration = self.duration_s
        max_ticks = (
            math.inf if duration is None or math.isinf(duration) else round(duration / self.dt)
        )
        status = py_trees.common.Status.RUNNING
        while self.ticks < max_ticks:
            if self.realtime:
                deadline = self.wait(deadline)
            status = self.tick(tree=True)
            self.interrupts.check()  # Ctrl-C or a kill: the tick done, end the run here
            running = status == py_trees.common.Status.RUNNING
            # a collision or a spill on the tick the tree ended is still the run's outcome
            incident = self._incident(running)
            if incident is not None:
                self._end(*incident)
                bring_to_rest(self, emergency=True)
                return EXIT_CODES[self.status]
            if not running:
                break
            self._progress()
        if status == py_trees.common.Status.FAILURE:
            self._end("failure", "the tree failed")
        elif status == py_trees.common.Status.SUCCESS:
            self._end("success", "the tree succeeded")
        elif self.capped:
            self._end(
                "completed",
                f"no duration given: stopped at the default cap of {DEFAULT_SIM_DURATION_S:g} s",
            )
        else:
            self._end("completed", f"the duration ({self.duration_s:g} s) ran out")
        self._stop_honestly()
        return EXIT_CODES[self.status]

    def _stop_honestly(self) -> None:
        """Bring the robot to rest after the tree or the duration ended; a collision or a
        spill during that stop is the run's outcome (it never ends ``completed`` then)."""
        then = f"while stopping at the end ({self.status} at {self.ticks * self.dt:g} s)"
        incident = bring_to_rest(self)
        if incident is None:
            return
        kind, t = incident
        self._end(*INCIDENTS[kind], at_s=t)
        assert self.ending is not None
        self.ending = replace(self.ending, reason=f"{self.ending.reason} {then}")

    def _incident(self, running: bool) -> tuple[str, str] | None:
        """A collision, a spill or (while the tree is ``running``) a hold without progress
        that ends the run, or None."""
        ctx, truth = self.ctx, self.truth
        if truth is not None and truth.events:
            for kind, incident in INCIDENTS.items():
                if any(isinstance(event, kind) for event in truth.events):
                    return incident
        if not running:  # the tree ended this tick: it was not held
            return None
        pose = ctx.pose()
        if "estop" in ctx.events:
            self.stall.estop(pose)
        tip = self.tree.tip()
        working = isinstance(tip, MotionLeaf) or bool(getattr(tip, "EXPECTS_PROGRESS", False))
        if self.stall.observe(pose, self.dt, working):
            limit = self.stall.limit_s
            why = ctx.guard.hold.reason or (
                f"moved less than {100 * self.stall.progress_m:g} cm in {limit:g} s"
                + (f" (last e-stop: {ctx.guard.last_estop})" if ctx.guard.last_estop else "")
            )
            return "held", f"no progress for {limit:g} s: {why}"
        return None

    def _end(self, status: str, reason: str, at_s: float | None = None) -> None:
        """Set the final status and record which node was running and where the robot was
        (at mission time ``at_s``: now, unless given)."""
        self.status = status
        tip = self.tree.tip()
        node = tip.name if tip is not None else self.tree.name
        truth = self.truth
        self.ending = Ending(
            reason=reason,
            node=node,
            t_s=self.ticks * self.dt if at_s is None else at_s,
            pose=self.ctx.pose(),
            true_pose=(truth.x, truth.y) if truth is not None else None,
        )

    def tick(self, tree: bool) -> py_trees.common.Status:
        """One pass: read, tick the tree (unless stopping), step the engine, command, record."""
        driver, ctx, sim = self.driver, self.ctx, self.sim
        assert driver is not None
        obs = driver.read()
        ctx.obs = obs
        t = self.ticks * self.dt
        ctx.clock.t_s = t
        ctx.events.clear()
        status = py_trees.common.Status.RUNNING
        if tree:
            self.tree.tick_once()
            status = self.tree.status
            if ctx.requests:
                if sim is not None:
                    sim.notice(ctx.requests)
                ctx.requests.clear()
        step = self.engine.step(ctx.motion, self.dt)
        ctx.motion = step.state
        vx, vy = step.state.velocity
        if vx * vx + vy * vy > 1e-8:  # moving faster than 0.1 mm/s: the heading of travel
            ctx.heading = (vx, vy)
        driver.command(vx, vy)
        self.vx.append(vx)
        self.vy.append(vy)
        truth = None
        if sim is not None:
            truth = self.truth = sim.truth()
            if truth.events:
                ctx.events.extend([str(event) for event in truth.events])
        transitions = _NO_TRANSITIONS
        if self.transition_log is not None and tree:
            transitions = self.transition_log.observe(t)
        if self.recorders:
            self._record(obs, vx, vy, truth, tree, transitions)
        driver.advance(self.dt)
        self.ticks += 1
        return status

    def _record(
        self,
        obs: Observation,
        vx: float,
        vy: float,
        truth: Truth | None,
        tree: bool,
        transitions: Sequence[Transition],
    ) -> None:
        ctx = self.ctx
        # the running node and the blackboard are read only if a recorder asks (the trace)
        record = TickRecord(
            obs.t, (vx, vy), obs, truth, ctx.events, transitions, self.tree if tree else None, ctx
        )
        for recorder in self.recorders:
            recorder.tick(self, record)

    def wait(self, deadline: float) -> float:
        """Sleep until the absolute deadline; record how late the tick starts."""
        now = time.monotonic()
        if deadline > now:
            time.sleep(deadline - now)
            now = time.monotonic()
        self.jitter.append(now - deadline)
        return deadline + self.wall_dt

    # --- the records -------------------------------------------------------------------------
    def _progress(self) -> None:
        """About once a wall second: rewrite the summary file and report progress."""
        if self.ticks % 20:
            return
        now = time.monotonic()
        if now - self._last_report < PROGRESS_PERIOD_S:
            return
        self._last_report = now
        summary = self.summary()
        for reader in self.summary_readers:
            reader.on_summary(self, summary)  # type: ignore[attr-defined]
        if self.options.progress:
            self.options.progress(summary)

    def _finish(self) -> None:
        try:
            self.final_summary = self.summary()
            for reader in self.summary_readers:  # opened or not: the outcome is kept
                reader.on_summary(self, self.final_summary)  # type: ignore[attr-defined]
        finally:
            try:
                for recorder in self._opened:
                    recorder.close(self)
            finally:
                self.ctx.clear_blackboard()
                if self.driver is not None:
                    self.driver.close()

    def summary(self) -> dict[str, Any]:
        """The summary fields of the run so far (:func:`~waiterbt.runtime.summary.summarise`)."""
        return summarise(self)


def run_mission(mission: Mission, options: RunOptions, driver: Driver | None = None) -> RunResult:
    """Run ``mission`` to its end and return the summary and the exit code.

    Args:
        mission: a loaded mission.
        options: what to run it with.
        driver: an already open driver (the run closes it); None opens ``options.driver``.

    Returns:
        The final summary, the exit code and (realtime) the ticks' lateness.

    Raises:
        UsageError: a non-positive duration.
        DriverError: the driver failed (the robot was commanded to zero first).
        MotionError: the engine could not plan a motion (the robot was commanded to zero).
    """
    if options.duration_s is not None and options.duration_s <= 0:
        raise UsageError("--duration must be positive")
    if not (options.speed > 0 and math.isfinite(options.speed)):
        raise UsageError("--speed must be a positive factor")
    if options.trace:
        Path(options.trace).parent.mkdir(parents=True, exist_ok=True)
    return Run(mission, options, driver).execute()
