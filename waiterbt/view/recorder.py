"""The run as the page sees it: :class:`ViewRecorder`, a recorder like ``--live``'s.

It is handed to the runner in ``RunOptions(recorders=[...])`` (``docs/recording.md``), wants
the per-node transitions, and publishes on a :class:`~waiterbt.view.hub.Hub`:

- ``scene`` once, when the run opens (:func:`~waiterbt.view.scene.scene`);
- ``frame`` about :data:`FRAME_HZ` times a wall second: the robot (true pose in simulation,
  the odometry always, both in the map frame), the commanded and measured velocity, the
  slosh, the eight IR ranges, the guests, the running leaf, the planned path when the
  running leaf follows one, and every transition and event since the last frame (none is
  dropped, however fast the run goes);
- ``summary`` when the run ends, with its final summary.

A reload (``--watch``) stops the run from the recorder: :meth:`ViewRecorder.stop` makes the
next tick raise :class:`StopRun`, a ``KeyboardInterrupt``, so the runner ends the run as it
ends an interrupted one (the robot brought to rest, every record closed) -- no part of the
runner knows about the viewer.
"""

from __future__ import annotations

import math
import threading
import time
from typing import TYPE_CHECKING, Any

from waiterbt.runtime.records import TickRecord
from waiterbt.runtime.transitions import tree_nodes
from waiterbt.view.hub import Hub
from waiterbt.view.scene import scene

if TYPE_CHECKING:
    from waiterbt.runtime.runner import Run

#: frames a wall second at most (the page redraws on each)
FRAME_HZ = 20.0


class StopRun(KeyboardInterrupt):
    """Raised in a tick to end the run being viewed (a reload): the runner ends it as an
    interrupted run, and the view starts the next one."""


def _range(value: float) -> float | str | None:
    """A range for JSON: a number (mm resolution), ``"inf"``, ``"-inf"`` or None (NaN)."""
    if math.isnan(value):
        return None
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return round(value, 3)


class ViewRecorder:
    """Publishes a run on a hub (see the module docstring).

    Args:
        hub: where the messages go.
        frame_hz: frames a wall second at most.
    """

    wants_transitions = True

    def __init__(self, hub: Hub, frame_hz: float = FRAME_HZ):
        self.hub = hub
        # three quarters of the period between frames: ticks at the frame rate, a little
        # early or late, each make a frame (a whole period would skip the ones a little early)
        self._gap_s = 0.75 / frame_hz
        self._stop = threading.Event()
        self.stopped = False
        self._last = -math.inf
        self._transitions: list[list[Any]] = []
        self._events: list[list[Any]] = []

    def stop(self) -> None:
        """End the run at its next tick (from any thread)."""
        self._stop.set()

    def open(self, run: Run) -> None:
        self._sim = run.sim
        message = scene(run)
        # the map frame is the world's in simulation; a real robot is drawn in its start frame
        world = run.world if self._sim is not None else None
        self.origin = world.start if world is not None else (0.0, 0.0)
        if self._sim is not None:
            message["guests_r"] = [round(g[2], 3) for g in self._sim.guests().places.tolist()]
        self.hub.start_run(message)
        self.uids = {id(node.behaviour): node.uid for node in tree_nodes(run.tree)}

    def tick(self, run: Run, record: TickRecord) -> None:
        if self._stop.is_set():
            self.stopped = True
            raise StopRun
        if record.transitions or record.events:
            t = round(record.t, 4)
            for tr in record.transitions:
                self._transitions.append([t, tr.uid, tr.status])
            for event in record.events:
                self._events.append([t, event])
        now = time.monotonic()
        if now - self._last >= self._gap_s:
            self._last = now
            self._frame(run, record)

    def _frame(self, run: Run, record: TickRecord) -> None:
        ox, oy = self.origin
        obs, truth = record.obs, record.truth
        x, y = obs.pose
        # the running leaf; None on the ticks that stop the robot after the run ended
        tip = run.tree.tip() if run.status == "running" else None
        frame: dict[str, Any] = {
            "type": "frame",
            "t": round(record.t, 4),
            "odom": [round(x + ox, 4), round(y + oy, 4)],
            "cmd": [round(record.cmd[0], 4), round(record.cmd[1], 4)],
            "vel": [round(obs.velocity[0], 4), round(obs.velocity[1], 4)],
            "ranges": [_range(r) for r in obs.ranges],
            "tip": self.uids.get(id(tip)) if tip is not None else None,
            "tr": self._transitions,
            "ev": self._events,
        }
        if truth is not None:
            frame["pose"] = [round(truth.x + ox, 4), round(truth.y + oy, 4)]
            frame["slosh"] = round(truth.slosh_ratio, 4)
            frame["slosh_peak"] = round(truth.slosh_peak_ratio, 4)
            if self._sim is not None:
                frame["guests"] = [
                    None if math.isnan(g[0]) else [round(g[0] + ox, 3), round(g[1] + oy, 3)]
                    for g in self._sim.guests().places.tolist()
                ]
        else:
            frame["pose"] = frame["odom"]
        path = self._path(tip)
        if path is not None:
            frame["path"] = path
        if obs.tray is not None:
            frame["tray"] = obs.tray
        self._transitions, self._events = [], []
        self.hub.publish(frame)

    def _path(self, tip: Any) -> list[list[float]] | None:
        """The path the running leaf ``tip`` follows (``navigate``, ``seek_guest``), map frame."""
        follower = getattr(tip, "follower", None)
        points = getattr(follower, "path", None)
        if not points:
            return None
        ox, oy = self.origin
        return [[round(px + ox, 3), round(py + oy, 3)] for px, py in points]

    def close(self, run: Run) -> None:
        if self.stopped:
            return  # a reload: the next run's scene follows
        self._frame_final(run)
        summary = run.final_summary or run.summary()
        self.hub.publish({"type": "summary", "summary": _finite(summary)})

    def _frame_final(self, run: Run) -> None:
        """The transitions and events since the last frame, with the run's outcome."""
        t = round(run.ticks * run.dt, 4)
        self._events.append([t, f"outcome {run.status}"])
        self.hub.publish(
            {"type": "frame", "t": t, "tr": self._transitions, "ev": self._events, "end": True}
        )
        self._transitions, self._events = [], []


def _finite(value: Any) -> Any:
    """The summary with infinities and NaN as text (JSON has neither)."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value
