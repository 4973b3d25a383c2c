"""navigate's progress watch across starts (docs/navigation.md#the-progress-watch): carried
over only when an e-stop cut a run short, never into a fresh start after a run that ended."""

from __future__ import annotations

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
