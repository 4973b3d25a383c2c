"""Run a mission and watch it live in a browser: the tree ticking, the room, the glass.

Serves a page on http://127.0.0.1:PORT/ (printed when it listens) while the mission runs on
the simulator, paced on the wall clock (--speed, default 1: as fast as life). The page shows
the tree with every node's status, the room from above with the guests, the robot and its IR
beams, the glass's slosh, the speed, and a timeline that can be scrubbed; the summary when the
run ends. The page stays up after the run until Ctrl-C. With --watch, saving the mission (or
a file it uses) checks it again: problems show on the page while the run goes on, a valid
change restarts the run from the same seed (on a real robot the change is only checked).
docs/view.md says more. Exit codes as for 'waiterbt run' (the last run's).
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import threading
from typing import Any

from waiterbt.commands.run import add_run_options, resolve_files
from waiterbt.core.errors import InvalidFile, WaiterbtError
from waiterbt.drivers.simulated import SimulatedDriver
from waiterbt.plugins import driver_class

#: the page's default port
DEFAULT_PORT = 8780
#: wall seconds after a restart before the spare simulator for the next one is built
SPARE_AFTER_S = 2.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "mission",
        metavar="MISSION.yaml",
        help="the mission file, or a recording (RUN.mcap, from 'waiterbt run --record')",
    )
    add_run_options(parser)
    parser.add_argument(
        "--speed",
        type=float,
        default=1.0,
        metavar="FACTOR",
        help="simulation: FACTOR times as fast as life (default 1)",
    )
    parser.add_argument(
        "--port",
        type=int,
        default=DEFAULT_PORT,
        metavar="PORT",
        help=f"serve the page on http://127.0.0.1:PORT/ (default {DEFAULT_PORT}; 0: a free port)",
    )
    parser.add_argument(
        "--watch",
        action="store_true",
        help="check the files again when saved; a valid change restarts the run (simulation)",
    )
    parser.add_argument(
        "--exit-when-done",
        action="store_true",
        help="stop serving when the run ends (scripts; the page otherwise stays up)",
    )


def run(args: argparse.Namespace) -> int:
    from waiterbt.core.errors import UsageError
    from waiterbt.mission import load_mission
    from waiterbt.mission.files import not_a_mission, peek_kind
    from waiterbt.view.hub import Hub

    if not 0 <= args.port <= 65535:
        raise UsageError(f"--port: {args.port} is not a port number")
    if not (args.speed > 0 and math.isfinite(args.speed)):
        raise UsageError("--speed must be a positive factor")
    if args.mission.endswith(".mcap"):
        return _replay(args)
    kind = peek_kind(args.mission)
    if kind not in (None, "mission"):
        raise UsageError(not_a_mission(args.mission, kind))
    mission = load_mission(args.mission)
    resolve_files(args)  # the watcher and the spare simulators read the files themselves
    hub = Hub()
    server = _serve(hub, args.port)
    viewer = _Viewer(args, hub, mission)
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        return viewer.loop()
    finally:
        signal.signal(signal.SIGTERM, previous)
        viewer.stop_watching()
        server.stop()


def _replay(args: argparse.Namespace) -> int:
    """``waiterbt view RUN.mcap``: the recording on the page, until Ctrl-C."""
    from waiterbt.view.hub import Hub
    from waiterbt.view.replay import replay

    messages = replay(args.mission)
    hub = Hub()
    hub.start_run(messages[0])
    for message in messages[1:]:
        hub.publish(message)
    server = _serve(hub, args.port)
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        while not args.exit_when_done:
            threading.Event().wait(0.5)
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
        server.stop()
    return 0


def _serve(hub: Any, port: int) -> Any:
    """Start serving ``hub`` on 127.0.0.1:``port`` and say where."""
    from waiterbt.core.errors import UsageError
    from waiterbt.view.server import ViewServer

    try:
        server = ViewServer(hub, port)
    except OSError as exc:
        why = exc.strerror or exc
        raise UsageError(f"--port {port}: cannot listen on 127.0.0.1 ({why})") from None
    server.start()
    print(f"view: {server.url} (Ctrl-C to stop)", file=sys.stderr, flush=True)
    return server


class _Viewer:
    """Runs the mission again and again: once, then after each valid change (``--watch``)."""

    def __init__(self, args: argparse.Namespace, hub: Any, mission: Any):
        self.args = args
        self.hub = hub
        self.mission = mission
        self.simulated = issubclass(driver_class(args.driver), SimulatedDriver)
        self._lock = threading.Lock()
        self._next: Any = None  # the mission to run next (a valid change)
        self._changed = threading.Event()
        self.recorder: Any = None
        self.watcher: Any = None
        self._spare: Any = None  # (key, an open simulator) for the next change
        self._timer: threading.Timer | None = None
        if args.watch:
            from waiterbt.view.watch import Watcher, mission_files

            self.watcher = Watcher(
                lambda: mission_files(self.mission, (args.world, args.robot)), self.on_change
            )
            self.watcher.start()
            if self.simulated:
                self._spare_later(mission)

    def on_change(self) -> None:
        """A watched file changed: check it; show the problems, or restart with it."""
        from waiterbt.view.watch import check

        mission, problems = check(self.args.mission, self.args.world, self.args.robot)
        self.hub.set_problems(problems)
        if mission is None:
            return
        if not self.simulated:
            note = f"{self.args.mission}:1:1: warning: the change is valid but not applied"
            self.hub.set_problems([note + " on a real robot: restart 'waiterbt view' to run it"])
            return
        # the new run's simulator is ready before the old run stops (a spare one, built
        # after the last start, when its robot, world and seed are the same): the new tree
        # is on the page a few tenths of a second sooner, and a world the robot does not
        # fit in is one more problem on the page, not the end of the view
        try:
            driver = self._take_spare(mission) or self._open_driver(mission)
        except WaiterbtError as exc:
            problems = (
                [str(d) for d in exc.diagnostics]
                if isinstance(exc, InvalidFile)
                else [f"{self.args.mission}:1:1: error: {exc}"]
            )
            self.hub.set_problems(problems)
            return
        with self._lock:
            if self._next is not None:
                self._next[1].close()  # a change not run yet: this one replaces it
            self._next = (mission, driver)
            if self.recorder is not None:
                self.recorder.stop()
            self._changed.set()
        # the next spare once the new run is under way (building it meanwhile would slow
        # the restart down: one interpreter runs one thread at a time)
        self._spare_later(mission)

    def _key(self, mission: Any) -> tuple:
        """What a simulator depends on: the robot and world files as they are now, the seed."""
        from waiterbt.view.watch import stamp

        robot = self.args.robot or mission.robot_path
        world = self.args.world or mission.world_path
        seed = mission.seed if self.args.seed is None else self.args.seed
        return (robot, robot and stamp(robot), world, world and stamp(world), seed)

    def _spare_later(self, mission: Any) -> None:
        if self._timer is not None:
            self._timer.cancel()
        self._timer = threading.Timer(SPARE_AFTER_S, self._make_spare, (mission,))
        self._timer.daemon = True
        self._timer.start()

    def _make_spare(self, mission: Any) -> None:
        """Build a simulator for the next valid change of ``mission`` (errors: none built)."""
        try:
            key, driver = self._key(mission), self._open_driver(mission)
        except WaiterbtError:
            return
        with self._lock:
            old, self._spare = self._spare, (key, driver)
        if old is not None:
            old[1].close()

    def _take_spare(self, mission: Any) -> Any:
        """The spare simulator if it fits ``mission`` (None otherwise, the spare closed)."""
        with self._lock:
            spare, self._spare = self._spare, None
        if spare is None:
            return None
        if spare[0] == self._key(mission):
            return spare[1]
        spare[1].close()
        return None

    def _open_driver(self, mission: Any) -> Any:
        """The simulator for ``mission`` as the runner would open it (same world, seed)."""
        from waiterbt.robot.profile import load_robot
        from waiterbt.world.randomise import world_of_seed

        seed = mission.seed if self.args.seed is None else self.args.seed
        robot = load_robot(self.args.robot or mission.robot_path)
        path = self.args.world or mission.world_path
        world = world_of_seed(path, seed) if path else None
        return driver_class(self.args.driver).open(robot=robot, world=world, seed=seed)

    def loop(self) -> int:
        from waiterbt.runtime.runner import RunOptions, run_mission
        from waiterbt.view.recorder import ViewRecorder

        exit_code = 0
        while True:
            driver = None
            with self._lock:
                if self._next is not None:
                    (self.mission, driver), self._next = self._next, None
                self.recorder = ViewRecorder(self.hub)
                self._changed.clear()
            options = RunOptions(
                seed=self.args.seed,
                duration_s=self.args.duration,
                world=self.args.world,
                driver=self.args.driver,
                robot=self.args.robot,
                realtime=True,
                speed=self.args.speed if self.simulated else 1.0,
                recorders=[self.recorder],
            )
            result = run_mission(self.mission, options, driver)
            if self.recorder.stopped:
                continue  # a valid change: run it
            exit_code = result.exit_code
            if exit_code == 130 or self.args.exit_when_done:
                return exit_code
            try:  # the page stays up: wait for a change (--watch) or Ctrl-C
                while not self._changed.wait(0.2):
                    pass
            except KeyboardInterrupt:
                return exit_code

    def stop_watching(self) -> None:
        if self.watcher is not None:
            self.watcher.stop()
        if self._timer is not None:
            self._timer.cancel()
        with self._lock:
            pending = [d for d in (self._next, self._spare) if d is not None]
            self._next = self._spare = None
        for _, driver in pending:
            driver.close()


def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt
