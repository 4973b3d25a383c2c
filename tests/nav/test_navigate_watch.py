"""navigate's progress watch across starts (docs/navigation.md#the-progress-watch): carried
over only when an e-stop cut a run short, never into a fresh start after a run that ended."""

from __future__ import annotations

import math
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
AGAIN = """\
mission: again
duration: 140
limits: {{speed: 0.3, accel: 0.3, jerk: 0.5, emergency: {{accel: 1.0, jerk: 5.0}}}}
world: {world}
tree:
  repeat:
    child:
      selector:
        - estop_guard: {{range: 0.3}}
        - sequence:
            - navigate: {{name: out, to: [4.0, 1.5]}}
            - wait: {{seconds: 95}}
            - move: {{by: [1.6, 0.0]}}
"""


def test_a_navigate_that_finished_does_not_hand_its_progress_watch_to_its_next_start(run, tmp_path):
    # the leg `out` arrives at 4.0 m (SUCCESS), the robot waits 95 s, and a move towards the
    # east wall is e-stopped: the restart-mode guard starts the branch over and `out` starts
    # again, 1.2 m from its goal. Before, the e-stop count having grown since its last start
    # was enough to carry the watch over (a start "cut short by an e-stop"), although that
    # run had ended SUCCESS: the least length left was the arrival's, 95 s old, and the
    # fresh leg failed `no progress for 90 s` at its first measure, at rest (seen 76 times
    # in 40 table-service evenings). Now only a run interrupted while running keeps it
    room = tmp_path / "room.yaml"
    room.write_text("room: {width: 6, height: 3}\nrobot: {start: [0.6, 1.5]}\n")
    path = tmp_path / "again.yaml"
    path.write_text(AGAIN.format(world=room))
    ran = run(str(path), seed=0)
    s = ran.summary
    assert s["collisions"] == 0 and s["estops"] >= 1
    events = [(t, e) for t, e in zip(ran.trace["t"], ran.trace["event"]) if e]
    assert not [e for _, e in events if "no progress" in e]
    estop_at = min(float(t) for t, e in events if "estop" in e.split(";"))
    # after the e-stop, `out` plans afresh and goes back to its goal
    legs = [e for t, e in events if float(t) > estop_at and "legs to (4 1.5)" in e]
    assert legs
    # ... arrives (SUCCESS: the sequence waits again), back at 4.0 m (true x from the start)
    trace = ran.trace
    waits = [k for k, t in enumerate(trace["t"]) if t > estop_at and trace["node"][k] == "Wait"]
    assert waits
    assert abs(trace["true_x"][waits[0]] + 0.6 - 4.0) < 0.15


class _Events:
    """A recorder keeping every trace event of a run."""

    def __init__(self) -> None:
        self.events: list[tuple[float, str]] = []

    def open(self, run) -> None:  # noqa: ANN001 - the RunView protocol
        pass

    def tick(self, run, record) -> None:  # noqa: ANN001
        self.events += [(record.t, e) for e in record.events]

    def close(self, run) -> None:  # noqa: ANN001
        pass


def test_among_walkers_navigate_keeps_to_the_way_round_it_chose():
    # generated crowded lounge 29 of bench/navigate_rooms.py (the route t1 -> bar -> home):
    # walkers e-stop the robot every 6-12 s on the way to the bar, and each release planned
    # the shortest way round the people seen then -- by x 3, then by x 7.75, then back
    # (docs/navigation.md#keeping-to-a-way-round) -- until the leg failed `no progress for
    # 90 s` at 225.6 s, 21 e-stops (3206066). Keeping to the way chosen while it stays open
    # and at most 2 m longer, the route ends home
    sys.path.insert(0, str(ROOT / "bench"))
    import navigate_rooms

    import waiterbt

    events = _Events()
    with tempfile.TemporaryDirectory() as tmp:
        text, kind, _ = navigate_rooms.route(29, "crowded", Path(tmp))
        assert kind == "lounge"
        summary = waiterbt.run_mission(
            waiterbt.load_mission(text), seed=29, recorders=[events]
        ).as_dict()
    assert summary["status"] == "success" and summary["collisions"] == 0
    assert math.hypot(*summary["true_final_pose"]) <= navigate_rooms.HOME_M
    assert not [e for _, e in events.events if "no progress" in e]
    assert [e for _, e in events.events if e.startswith("navigate: keeping to the way round")]
