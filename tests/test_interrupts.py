"""Ctrl-C and kills taken between two ticks (``waiterbt/runtime/interrupts.py``): the tick
under way finishes, a second interrupt cuts the stop short, a third acts at once, and a
signal the caller ignores stays ignored."""

from __future__ import annotations

import math
import os
import signal
from pathlib import Path

import pytest

from waiterbt.mission import load_mission
from waiterbt.runtime.runner import RunOptions, run_mission

MISSION = Path(__file__).resolve().parents[1] / "missions" / "hallway.yaml"


class Signaller:
    """A recorder that sends SIGINT to this process ``times`` times in the tick at ``at_s``
    and again at each mission time in ``again_s``, noting how each tick's work went on."""

    def __init__(self, at_s: float, times: int = 1, again_s: tuple[float, ...] = ()):
        self.at_s, self.times, self.again_s = at_s, times, list(again_s)
        self.rows: list[tuple[float, str, float]] = []  # (t, node, commanded speed)
        self.finished_after_kill = False
        self.sent_at = -1  # the index of the tick the first signal was sent in

    def open(self, run) -> None:  # noqa: ANN001 - the Recorder protocol
        pass

    def tick(self, run, record) -> None:  # noqa: ANN001
        speed = math.hypot(*record.cmd)
        self.rows.append((record.t, record.node, speed))
        if record.t >= self.at_s and self.times:
            self.sent_at = len(self.rows) - 1
            for _ in range(self.times):
                os.kill(os.getpid(), signal.SIGINT)
            self.times = 0
            self.finished_after_kill = True  # the recorder's own work after the signal
        elif self.again_s and record.node == "stop" and record.t >= self.again_s[0]:
            self.again_s.pop(0)
            os.kill(os.getpid(), signal.SIGINT)

    def close(self, run) -> None:  # noqa: ANN001
        pass


def _run(recorder: Signaller) -> dict:
    options = RunOptions(duration_s=30, recorders=[recorder])
    return run_mission(load_mission(MISSION), options).summary


def _moving_at(rows: list[tuple[float, str, float]], t: float) -> float:
    return next(speed for when, _node, speed in rows if when >= t)


def test_a_ctrl_c_lets_the_tick_finish_then_stops_the_robot_through_the_engine():
    rec = Signaller(at_s=6.0)
    summary = _run(rec)
    assert summary["status"] == "interrupted"
    assert rec.finished_after_kill  # the signal did not cut the recorder's tick short
    assert _moving_at(rec.rows, 6.0) > 0.05  # the robot was moving when it came
    stops = [speed for _t, node, speed in rec.rows if node == "stop"]
    # the tick after the signal is the first of the stop, which runs to rest
    assert [node for _t, node, _s in rec.rows].index("stop") == rec.sent_at + 1
    assert len(stops) >= 3 and stops[-1] == 0.0


def test_a_second_ctrl_c_during_the_stop_cuts_it_short():
    whole = Signaller(at_s=6.0)
    _run(whole)
    whole_stop = [row for row in whole.rows if row[1] == "stop"]
    cut = Signaller(at_s=6.0, again_s=(whole_stop[0][0],))
    summary = _run(cut)
    assert summary["status"] == "interrupted"
    cut_stop = [row for row in cut.rows if row[1] == "stop"]
    # the second signal came during the stop's first tick: that tick ended the stop, so the
    # robot was told zero while the engine still had it moving
    assert len(cut_stop) == 1 < len(whole_stop)
    assert cut_stop[0][2] > 0.0


def test_a_third_ctrl_c_acts_at_once():
    rec = Signaller(at_s=6.0, times=3)
    summary = _run(rec)
    assert summary["status"] == "interrupted"
    assert not rec.finished_after_kill  # raised where it landed, inside the recorder's tick


def test_an_ignored_ctrl_c_stays_ignored():
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        rec = Signaller(at_s=6.0)
        summary = _run(rec)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert summary["status"] != "interrupted" and rec.finished_after_kill
    assert rec.rows[-1][0] >= 29.9 or summary["status"] == "success"


@pytest.mark.parametrize("handler", [signal.SIG_DFL, signal.SIG_IGN])
def test_a_plain_sigterm_is_left_to_the_process(handler):
    from waiterbt.runtime.interrupts import Interrupts, deferred

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        with deferred(Interrupts()):
            assert signal.getsignal(signal.SIGTERM) == handler
            assert signal.getsignal(signal.SIGINT) != signal.default_int_handler
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGTERM, previous)
