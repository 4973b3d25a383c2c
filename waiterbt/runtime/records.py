"""What a run leaves behind, tick by tick: the recorders.

A recorder is any object with ``open(run)``, ``tick(run, record)`` and ``close(run)``
(:class:`Recorder`; ``run`` is the read-only :class:`~waiterbt.runtime.view.RunView`). The
runner opens every recorder once the driver is open and the tree set up, hands each one a
:class:`TickRecord` after every tick (the tree's ticks and the stop ticks after it), and
closes them however the run ends (``run.status`` is then the outcome) -- so a recorder that
streams (the CSV trace, an MCAP file, a live viewer) keeps everything up to the last tick of
a killed run. A recorder that sets ``wants_transitions = True`` gets the per-node status
changes of each tick in ``record.transitions`` (:mod:`waiterbt.runtime.transitions`).

:class:`CsvTrace` is the ``--trace`` recorder: one CSV row per tick, at most
:data:`MAX_TRACE_ROWS` of them (about 150 MB): past that it stops writing and the summary
says where (``trace_capped_at_s``), so a long run never fills the disk.

:class:`SummaryJson` is the ``--summary`` recorder. It uses the one optional part of the
protocol, ``on_summary(run, summary)``: a recorder that has it is told of each summary the
run makes -- about once a wall second during the run, and the final one before any recorder
is closed, even when the run ended before the recorders were opened (a driver that would
not open), so the file always holds the outcome.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, Protocol

import py_trees

from waiterbt.drivers.simulated import Truth
from waiterbt.nodes.run_context import MissionContext
from waiterbt.robot.perception import Observation
from waiterbt.runtime.trace import SummaryWriter, TraceWriter, fmt
from waiterbt.runtime.transitions import Transition
from waiterbt.runtime.view import RunView

#: the most rows a trace holds (14 h at 20 Hz); the run goes on, the trace stops there
MAX_TRACE_ROWS = 1_000_000


class TickRecord:
    """One tick as recorders see it (valid during the ``tick`` call it is handed to).

    ``t`` is the mission time (s), ``cmd`` the commanded body velocity (m/s), ``obs`` the
    tick's observation, ``truth`` the simulator's ground truth (None on hardware),
    ``events`` the tick's events (``estop``, ``dock``, ``collision`` ...), ``transitions``
    the status changes of this tick (empty unless the recorder wants them). ``node`` (the
    running leaf's name, ``"stop"`` for the ticks that bring the robot to rest after the
    tree ended) and ``direction`` (the blackboard's ``direction``) are read from the run
    when asked for: most recorders never ask, and the tick pays for them only when one
    does (``docs/benchmarks.md``, "Recording cost per tick").
    """

    __slots__ = ("t", "cmd", "obs", "truth", "events", "transitions", "_tree", "_ctx")

    def __init__(
        self,
        t: float,
        cmd: tuple[float, float],
        obs: Observation,
        truth: Truth | None,
        events: Sequence[str],
        transitions: Sequence[Transition],
        tree: py_trees.behaviour.Behaviour | None,
        ctx: MissionContext,
    ):
        self.t = t
        self.cmd = cmd
        self.obs = obs
        self.truth = truth
        self.events = events
        self.transitions = transitions
        self._tree = tree  # None on the stop ticks
        self._ctx = ctx

    @property
    def node(self) -> str:
        """The running leaf's name; ``"stop"`` on the ticks after the tree ended."""
        tip = self._tree.tip() if self._tree is not None else None
        return tip.name if tip is not None else "stop"

    @property
    def direction(self) -> Any:
        """The blackboard's ``direction`` (``""`` when unset)."""
        return self._ctx.read("direction", "")


class Recorder(Protocol):
    """Something that records a run as it goes (``docs/api.md``, "Writing a recorder"; the
    built-ins and the ``waiterbt.recorders`` plug-ins: :mod:`waiterbt.record.registry`)."""

    def open(self, run: RunView) -> None:
        """Called once, after the driver is open and the tree set up, before the first tick."""

    def tick(self, run: RunView, record: TickRecord) -> None:
        """Called after every tick."""

    def close(self, run: RunView) -> None:
        """Called once when the run ends, however it ends (after the final summary)."""


class CsvTrace:
    """The ``--trace`` recorder: one CSV row per tick (``docs/recording.md``)."""

    wants_transitions = False

    def __init__(self, path: str | Path, max_rows: int | None = None):
        self.path = Path(path)
        self.writer: TraceWriter | None = None
        self.max_rows = MAX_TRACE_ROWS if max_rows is None else max_rows
        self.rows = 0

    def open(self, run: RunView) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.writer = TraceWriter(self.path, sim=run.sim is not None)

    def tick(self, run: RunView, record: TickRecord) -> None:
        if self.rows >= self.max_rows:
            if "trace_capped_at_s" not in run.notes:
                run.notes["trace_capped_at_s"] = record.t
                run.notes["trace_rows"] = self.rows
            return
        self.rows += 1
        obs, truth = record.obs, record.truth
        row = [
            fmt(obs.t),
            record.node,
            fmt(record.cmd[0]),
            fmt(record.cmd[1]),
            fmt(obs.pose[0]),
            fmt(obs.pose[1]),
            str(record.direction),
            *(fmt(r) for r in obs.ranges),
            ";".join(record.events),
        ]
        if truth is not None:
            row += [fmt(truth.x), fmt(truth.y), fmt(truth.slosh_ratio)]
        if self.writer is not None:
            self.writer.row(row)

    def close(self, run: RunView) -> None:
        if self.writer is not None:
            self.writer.close()


class SummaryJson:
    """The ``--summary`` recorder: keeps a JSON file holding the run's latest summary, the
    final one at the end (each write replaces the file atomically; ``docs/outcomes.md``)."""

    wants_transitions = False

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.writer = SummaryWriter(self.path)

    def open(self, run: RunView) -> None:
        pass

    def tick(self, run: RunView, record: TickRecord) -> None:
        pass

    def on_summary(self, run: RunView, summary: dict[str, Any]) -> None:
        self.writer.write(summary)

    def close(self, run: RunView) -> None:
        pass
