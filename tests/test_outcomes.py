"""How runs end (docs/outcomes.md): collided, spilled, held, the default cap, the trace cap,
hold_timeout, and a roam that does not livelock beside a guest."""

from __future__ import annotations

import time
from dataclasses import replace

import pytest

from tests.conftest import MISSIONS
from waiterbt.cli import main
from waiterbt.robot.profile import DEFAULT
from waiterbt.runtime.outcome import EXIT_CODES, StallWatch

ROOM = MISSIONS / "worlds" / "room.yaml"
# these tests check where a run ends, so the odometry does not drift (docs/navigation.md)
EXACT = replace(DEFAULT, sim=replace(DEFAULT.sim, odometry_slip=0.0, wheel_scale=0.0))
BALLROOM = MISSIONS / "worlds" / "ballroom.yaml"


def test_the_unguarded_wall_run_collides_exits_4_and_says_where(tmp_path, capsys):
    # room.yaml: the robot starts 10 cm in front of box 1 behind it (x = 1.0, box face 0.65)
    path = tmp_path / "wall.yaml"
    exact = tmp_path / "exact.yaml"
    exact.write_text("robot: exact\nsim: {odometry_slip: 0, wheel_scale: 0}\n")
    path.write_text(
        f"mission: into the wall\nworld: {ROOM}\nrobot: {exact}\ntree:\n  move: {{by: [-3, 0]}}\n"
    )
    summary = tmp_path / "s.json"
    assert main(["run", str(path), "--summary", str(summary)]) == 4
    out = capsys.readouterr().out
    first = out.splitlines()[0]
    assert first.startswith("into the wall: collided after 2.")
    assert first.endswith(
        " s in 'Move' at (-0.100, 0.000): the robot touched a wall, an object or a guest"
    )
    import json

    s = json.loads(summary.read_text())
    assert s["status"] == "collided" and s["collisions"] == 1
    assert s["end"]["node"] == "Move"
    # it stopped at the box: the odometry and the truth agree, 10 cm back, not 3 m
    assert s["end"]["true_pose"][0] == pytest.approx(-0.1, abs=1e-3)
    assert s["distance_m"] == pytest.approx(s["true_distance_m"], abs=0.05)


def test_a_collision_while_stopping_at_the_end_is_the_outcome(tmp_path, capsys):
    # the duration runs out 1.5 s into the wall run: the smooth closing stop cannot keep off
    # the box 10 cm behind, so the run is not "completed" but "collided", exit 4
    path = tmp_path / "wall.yaml"
    exact = tmp_path / "exact.yaml"
    exact.write_text("robot: exact\nsim: {odometry_slip: 0, wheel_scale: 0}\n")
    path.write_text(
        f"mission: into the wall\nworld: {ROOM}\nrobot: {exact}\nduration: 1.5\n"
        "tree:\n  move: {by: [-3, 0]}\n"
    )
    summary = tmp_path / "s.json"
    assert main(["run", str(path), "--summary", str(summary)]) == 4
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith("into the wall: collided after 2.")
    assert first.endswith("a guest while stopping at the end (completed at 1.5 s)")
    import json

    s = json.loads(summary.read_text())
    assert s["status"] == "collided" and s["collisions"] == 1
    assert 1.5 < s["end"]["t_s"] < s["sim_time_s"]


def test_a_spill_ends_the_run_with_exit_5(run, tmp_path):
    ran = run(
        "mission: slosh\nlimits: {speed: 0.5, accel: 3.0, jerk: 100, emergency: {accel: 3.0,"
        " jerk: 100}}\ntree:\n  move: {by: [2, 0]}\n"
    )
    assert ran.summary["status"] == "spilled" and ran.exit_code == EXIT_CODES["spilled"] == 5
    assert ran.summary["spilled"] and ran.summary["end"]["node"] == "Move"
    # the robot was brought to rest after the spill, not driven on to the target
    assert ran.trace["cmd_vx"][-1] == 0.0 and ran.summary["final_pose"][0] < 1.9


HELD = f"""\
mission: held route
world: {BALLROOM}
tree:
  selector:
    - estop_guard: {{range: 0.3, mode: resume}}
    - sequence:
        - move: {{to: [0, 1.4]}}
"""


def test_a_route_held_short_of_its_target_ends_held_without_a_duration(run):
    # (0, 1.4) in the odometry frame is world (6.0, 2.1): 6 cm from the guest standing at
    # table 2, inside the guard's range -- the guard holds the robot short of it for ever
    start = time.monotonic()
    ran = run(HELD)
    assert time.monotonic() - start < 30
    s = ran.summary
    assert s["status"] == "held" and ran.exit_code == 6
    assert s["end"]["node"] == "Move"
    assert "no progress for 60 s: estop_guard 'Estop Guard' holding: sensor" in s["end"]["reason"]
    assert 60 <= s["sim_time_s"] < 120 and s["collisions"] == 0


def test_hold_timeout_fails_the_held_leg_so_a_retry_can_route_around(run):
    # the same blocked target; the guard gives up after 5 s of holding and the leg fails
    ran = run(HELD.replace("mode: resume}", "mode: resume, hold_timeout: 5 s}"), robot=EXACT)
    s = ran.summary
    assert s["status"] == "failure" and ran.exit_code == 1
    events = [e for row in ran.trace["event"] for e in row.split(";") if e]
    assert events.count("hold timeout") == 1
    # the last hold (a passing guest may cause an earlier, released one) lasted 5 s
    last = max(i for i, row in enumerate(ran.trace["event"]) if "estop" in row.split(";"))
    assert s["end"]["t_s"] == pytest.approx(ran.trace["t"][last] + 5.0, abs=0.2)
    # with a second way after it, a memory_selector (it does not go back to the first way
    # every tick, as the reactive selector would) routes round: the run succeeds
    around = HELD.replace("mode: resume}", "mode: resume, hold_timeout: 5 s}").replace(
        "    - sequence:\n        - move: {to: [0, 1.4]}\n",
        "    - memory_selector:\n        - move: {to: [0, 1.4]}\n"
        "        - move: {to: [0.8, 0.9]}\n",
    )
    routed = run(around, robot=EXACT)
    assert routed.summary["status"] == "success", routed.summary["end"]
    assert routed.summary["final_pose"] == pytest.approx([0.8, 0.9], abs=0.01)


def test_a_simulated_run_without_a_duration_stops_at_the_default_cap(run, monkeypatch):
    import waiterbt.runtime.runner as runner

    monkeypatch.setattr(runner, "DEFAULT_SIM_DURATION_S", 4.0)
    ran = run("mission: for ever\ntree:\n  repeat: {child: {wait: {seconds: 1}}}\n")
    s = ran.summary
    assert s["status"] == "completed" and s["ticks"] == 80
    assert "default cap of 4 s" in s["end"]["reason"]


def test_the_trace_is_capped_and_the_summary_says_where(run, monkeypatch):
    import waiterbt.runtime.records as records

    monkeypatch.setattr(records, "MAX_TRACE_ROWS", 30)
    ran = run("mission: long\nduration: 5\ntree:\n  wait: {seconds: 10}\n")
    assert len(ran.trace) == 30 and ran.summary["ticks"] == 100
    assert ran.summary["trace_capped_at_s"] == pytest.approx(1.5)
    assert ran.summary["trace_rows"] == 30


BESIDE = """\
world: a guest beside the robot
room: {width: 6.0, height: 6.0}
robot: {start: [3.0, 3.0]}
guests:
  - stand: {at: [3.0, 3.57]}   # 7 cm from the robot's rim, to its left
"""
ROAM = """\
mission: roam beside a guest
duration: 120
world: {world}
tree:
  repeat:
    child:
      selector:
        - estop_guard: {{range: 0.3}}
        - sequence:
            - random_direction: {{samples: 3, clear_range: 0.8}}
            - accelerate
            - cruise: {{dock_range: 0.8, dock_radius: 0.2}}
            - dock
            - serve: {{seconds: 2}}
"""


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_guest_beside_the_robot_does_not_freeze_the_roam(run, tmp_path, seed):
    """The roam draws only directions the guard allows: away from the guest, not into it."""
    (tmp_path / "beside.yaml").write_text(BESIDE)
    ran = run(ROAM.format(world=tmp_path / "beside.yaml"), seed=seed)
    s = ran.summary
    assert s["status"] == "completed" and s["collisions"] == 0
    assert s["docks"] >= 3 and s["true_distance_m"] > 2.0
    assert s["estops_in_place"] == 0 and s["longest_stall_s"] < 10


def test_hemmed_in_on_every_side_it_waits_and_ends_held(run, tmp_path):
    (tmp_path / "boxed.yaml").write_text(
        "world: boxed\nroom: {width: 0.62, height: 0.62}\nrobot: {start: [0.31, 0.31]}\n"
    )
    ran = run(ROAM.format(world=tmp_path / "boxed.yaml").replace("duration: 120", "duration: 90"))
    s = ran.summary
    assert s["status"] == "held" and s["estops"] == 0
    assert "random_direction 'Random Direction': every direction blocked" in s["end"]["reason"]


def test_the_stall_watch_counts_only_working_ticks_and_restarts_on_progress():
    watch = StallWatch(limit_s=1.0, progress_m=0.05)
    assert not watch.observe((0.0, 0.0), 0.1, working=True)
    for _ in range(5):
        assert not watch.observe((0.01, 0.0), 0.1, working=False)  # serving: no stall
    assert watch.stalled_s == 0.0
    for _ in range(9):
        assert not watch.observe((0.02, 0.0), 0.1, working=True)
    assert watch.observe((0.03, 0.0), 0.1, working=True)  # 1.0 s without 5 cm
    assert not watch.observe((0.06, 0.0), 0.1, working=True)  # progress: starts over
    assert watch.stalled_s == 0.0 and watch.longest_s == pytest.approx(1.0)
    watch.estop((1.0, 1.0))
    watch.estop((1.01, 1.0))
    watch.estop((2.0, 1.0))
    assert watch.estops_in_place == 1


def test_the_progress_line_says_what_holds_the_robot(tmp_path, monkeypatch):
    import waiterbt.runtime.runner as runner
    from waiterbt.commands.run import progress_line
    from waiterbt.mission import load_mission
    from waiterbt.runtime.runner import Run, RunOptions

    monkeypatch.setattr(runner, "PROGRESS_PERIOD_S", 0.0)
    path = tmp_path / "held.yaml"
    path.write_text(HELD.replace("tree:", "duration: 30\ntree:"))
    lines: list[str] = []
    Run(load_mission(path), RunOptions(progress=lambda s: lines.append(progress_line(s)))).execute()
    held = [line for line in lines if "; held " in line]
    assert held and "by estop_guard 'Estop Guard' holding: sensor" in held[-1]
    assert int(held[-1].split("; held ")[1].split(" s")[0]) >= 15  # the hold keeps counting
