"""navigate: collision-free paths, continuous slosh-limited following, blocked timeouts and
the mission checks of places."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from waiterbt.core.errors import InvalidFile
from waiterbt.mission import load_mission
from waiterbt.motion.limits import Limits
from waiterbt.motion.slosh import Glass
from waiterbt.nav.follow import corner_speed, turn_profile
from waiterbt.nav.planner import PathPlanner, path_length
from waiterbt.world.model import Box, Table, load_world
from waiterbt.world.places import NavMap
from waiterbt.world.randomise import clearance

ROOT = Path(__file__).resolve().parents[2]
EMPTY_BALLROOM = ROOT / "missions" / "worlds" / "ballroom_empty.yaml"
LIMITS = Limits(speed=0.3, accel=0.3, jerk=0.5)

MISSION = """\
mission: nav
duration: {duration}
limits: {{speed: 0.3, accel: 0.3, jerk: 0.5, emergency: {{accel: 1.0, jerk: 5.0}}}}
world: {world}
tree:
  selector:
    - estop_guard: {{range: 0.3, mode: resume}}
    - {leaf}
"""


def mission(tmp_path: Path, leaf: str, world: Path = EMPTY_BALLROOM, duration: float = 120) -> str:
    text = MISSION.format(leaf=leaf, world=world, duration=duration)
    path = tmp_path / "nav.yaml"
    path.write_text(text)
    return str(path)


def _clear_of_objects(world, path, keep_m: float) -> float:
    """The least distance from points every 1 cm along ``path`` to any object or wall."""
    least = math.inf
    w, h = world.room
    for a, b in zip(path, path[1:]):
        n = max(int(math.dist(a, b) / 0.01), 1)
        for k in range(n + 1):
            p = (a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n)
            least = min(least, p[0], p[1], w - p[0], h - p[1])
            for o in world.objects:
                if isinstance(o, (Box, Table)):
                    least = min(least, clearance(o, p))
    return least


@pytest.mark.parametrize("place", ["bar", "table 5", "table 7"])
def test_planned_paths_keep_the_robot_and_its_clearance_off_everything(place):
    world = load_world(EMPTY_BALLROOM)
    planner = PathPlanner(world, 0.25 + 0.15)
    nav_map = NavMap(world)
    target = nav_map.place(place)
    goal = (target.center[0], target.center[1] - 1.3) if place != "bar" else (6.0, 8.5)
    path = planner.plan(world.start, goal)
    assert path is not None and path[0] == world.start and path[-1] == goal
    assert _clear_of_objects(world, path, 0.4) >= 0.4 - 1e-6
    # no shorter than the straight line, and not absurdly longer
    assert math.dist(world.start, goal) <= path_length(path) <= 1.5 * math.dist(world.start, goal)


def test_a_walled_in_point_has_no_path():
    world = load_world(EMPTY_BALLROOM)
    planner = PathPlanner(world, 0.4)
    assert planner.plan(world.start, (6.0, 9.7)) is None  # inside the bar
    assert planner.plan(world.start, (11.8, 0.2)) is None  # behind the speaker


def test_corner_speed_is_the_fastest_turn_inside_the_slosh_margin():
    glass = Glass()
    hard = Limits(speed=0.5, accel=2.0, jerk=20.0)  # hard enough for a turn to slosh
    turn = corner_speed(math.radians(90), hard, glass, 0.3, 1.0, 10.0, 0.05)
    assert 0.0 < turn.speed < hard.speed
    assert turn.slosh_ratio <= 0.3
    faster = turn_profile(turn.speed + 0.01, math.radians(90), hard, glass, 0.05)
    assert faster.slosh_ratio > 0.3
    gentle = corner_speed(math.radians(30), LIMITS, glass, 0.5, 0.05, 10.0, 0.05)
    assert gentle.cut_m <= 0.05 and gentle.slosh_ratio <= 0.5


def test_navigate_to_the_bar_is_one_continuous_collision_free_motion(run, tmp_path):
    ran = run(mission(tmp_path, "navigate: {to: bar}"), seed=3)
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0 and s["estops"] == 0
    assert s["slosh_peak_ratio"] <= 0.5
    speeds = [math.hypot(vx, vy) for vx, vy in zip(ran.trace["cmd_vx"], ran.trace["cmd_vy"])]
    moving = [i for i, v in enumerate(speeds) if v > 1e-6]
    # never at rest on the way: only on the goal (and a last correction of a few cm there)
    x, y = ran.trace["x"], ran.trace["y"]
    rests = [i for i in range(moving[0], moving[-1] + 1) if speeds[i] <= 1e-6]
    assert all(math.hypot(x[i] - x[-1], y[i] - y[-1]) < 0.1 for i in rests)
    bar = load_world(EMPTY_BALLROOM).objects[0]
    start = load_world(EMPTY_BALLROOM).start
    end = (s["true_final_pose"][0] + start[0], s["true_final_pose"][1] + start[1])
    gap = clearance(bar, end) - 0.25
    assert gap == pytest.approx(0.45, abs=0.15)  # ends `gap` off the bar, drift and all


def test_a_path_blocked_for_good_fails_after_the_timeout(run, tmp_path):
    world = tmp_path / "corridor.yaml"
    world.write_text(
        "room: {width: 10, height: 1.2}\nrobot: {start: [1, 0.6]}\n"
        "guests:\n  - stand: {at: [5, 0.6]}\n"
    )
    leaf = "navigate: {to: [9, 0.6], blocked_timeout: 5 s}"
    ran = run(mission(tmp_path, leaf, world, duration=200))
    s = ran.summary
    assert s["status"] == "failure" and s["collisions"] == 0 and s["estops"] == 1
    events = ran.trace["event"]
    t = ran.trace["t"]
    held = next(i for i, e in enumerate(events) if "estop" in e)
    failed = next(i for i, e in enumerate(events) if "blocked for 5 s" in e)
    assert t[failed] - t[held] == pytest.approx(5.0, abs=0.11)
    assert s["sim_time_s"] < 40.0


def test_unknown_and_unreachable_places_are_errors_at_the_value(tmp_path):
    path = mission(tmp_path, "navigate: {to: tabel 3}")
    with pytest.raises(InvalidFile) as info:
        load_mission(path)
    text = str(info.value)
    assert text.startswith(f"{path}:8:22: error: unknown place 'tabel 3'")
    assert "did you mean 'table 3'?" in text
    path = mission(tmp_path, "navigate: {to: [11.8, 0.2]}")
    with pytest.raises(InvalidFile) as info:
        load_mission(path)
    assert str(info.value).startswith(f"{path}:8:22: error: '[11.8, 0.2]'")
    path = mission(tmp_path, "navigate: {to: bar, gap: 0.2}")
    with pytest.raises(InvalidFile) as info:
        load_mission(path)
    assert "inside the e-stop range 0.3 m" in str(info.value)


def with_wrong_map(tmp_path: Path, leaf: str, nearer_m: float = 0.25) -> str:
    """The mission of ``leaf`` whose robot's map has the bar ``nearer_m`` nearer than it
    stands."""
    moved = f"at: [6.0, {9.7 - nearer_m:g}], size"
    text = EMPTY_BALLROOM.read_text().replace("at: [6.0, 9.7], size", moved)
    wrong = tmp_path / "wrong_map.yaml"
    wrong.write_text(text)
    path = Path(mission(tmp_path, leaf))
    path.write_text(path.read_text().replace("tree:", f"map: {wrong}\ntree:"))
    return str(path)


def test_navigate_closes_the_last_gap_to_a_place_with_the_ir(run, tmp_path):
    # the robot's map has the bar 25 cm nearer than it stands: on arrival by the map the IR
    # sees it 25 cm too far and navigate closes the gap, so the robot really ends `gap` off it
    ran = run(with_wrong_map(tmp_path, "navigate: {to: bar}"), seed=3)
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0
    closing = [e for e in ran.trace["event"] if "the IR puts bar" in e]
    assert len(closing) == 1
    cm = int(closing[0].split("bar ")[1].split(" cm")[0])
    assert 10 <= cm <= 35  # the map's 25 cm, less or plus the odometry's drift on the way
    start = load_world(EMPTY_BALLROOM).start
    true_y = s["true_final_pose"][1] + start[1]
    gap = (9.7 - 0.3) - true_y - 0.25  # the real bar's front edge to the robot's rim
    assert gap == pytest.approx(0.45, abs=0.05)


def test_a_difference_too_big_for_drift_is_not_closed(run, tmp_path):
    # the map has the bar 50 cm nearer than it stands: more than the odometry drifts, so it
    # is taken for someone between the robot and the bar, and not closed
    ran = run(with_wrong_map(tmp_path, "navigate: {to: bar}", nearer_m=0.5), seed=3)
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0
    events = [e for e in ran.trace["event"] if e]
    assert not any("the IR puts" in e for e in events)
    said = [e for e in events if "navigate: something" in e]
    assert len(said) == 1
    cm = int(said[0].split("something ")[1].split(" cm")[0])
    assert 35 <= cm <= 65  # the map's 50 cm, less or plus the drift (as for 25 cm above)
    start = load_world(EMPTY_BALLROOM).start
    true_y = s["true_final_pose"][1] + start[1]
    gap = (9.7 - 0.3) - true_y - 0.25
    assert gap == pytest.approx(0.95, abs=0.1)  # where the wrong map put it, drift and all


def test_the_nearest_spots_tried_are_spread_along_the_place():
    from waiterbt.nav.goals import SPREAD_M, goal_candidates
    from waiterbt.robot.profile import load_robot

    nav_map = NavMap(load_world(EMPTY_BALLROOM))
    robot = load_robot(None)
    planner = PathPlanner(nav_map.world, robot.radius_m + 0.15)
    here = (6.0, 8.0)
    goals = goal_candidates(nav_map, planner, "bar", "nearest", here, 0.45, robot)
    assert goals[0] == pytest.approx((6.0, 8.7), abs=0.03)  # straight ahead first
    assert len(goals) >= 6
    assert all(math.dist(a, b) >= SPREAD_M for i, a in enumerate(goals) for b in goals[:i])
    # nearest first among them; six tries reach 1 m along the bar either way
    assert [math.dist(g, here) for g in goals] == sorted(math.dist(g, here) for g in goals)
    assert max(abs(g[0] - 6.0) for g in goals[:6]) >= 1.0


@pytest.mark.parametrize("short_m", [0.0, 0.1])
def test_at_the_bar_between_two_guests_navigate_arrives_by_the_ir(run, tmp_path, short_m):
    # the robot starts `gap` off the bar (or 10 cm farther) with a guest 5 cm from it on
    # either side and the wall behind: no spot at the bar is free of the people seen, and no
    # path starts clear, but the IR says the robot is at the bar -- so it is there (after
    # closing the 10 cm straight at the bar), not blocked. (With guests 10 cm off, the plan
    # that passes people 0.1 m off, docs/navigation.md#close-past-people, finds a spot 1 cm
    # away and goes there in 1 s: at the bar too, but not the case this test is about)
    y = 0.9 - short_m
    world = tmp_path / "bar.yaml"
    world.write_text(
        f"room: {{width: 4, height: 1.9}}\nrobot: {{start: [2, {y:g}]}}\n"
        "objects:\n  - box: {name: bar, at: [2, 1.75], size: [4, 0.3]}\n"
        f"guests:\n  - stand: {{at: [1.45, {y:g}], radius: 0.25}}\n"
        f"  - stand: {{at: [2.55, {y:g}], radius: 0.25}}\n"
    )
    ran = run(mission(tmp_path, "navigate: {to: bar, blocked_timeout: 10 s}", world, 60))
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0
    events = [e for e in ran.trace["event"] if e]
    assert any("navigate: at bar by the IR" in e for e in events)
    assert not any("no free path for" in e for e in events)
    assert s["sim_time_s"] < 5.0
    gap = 1.6 - (y + s["true_final_pose"][1]) - 0.25  # the bar's front edge to the rim
    assert gap == pytest.approx(0.45, abs=0.03)


def test_a_point_is_not_measured_with_the_ir(run, tmp_path):
    # the same wrong map, to a point in front of the bar: a point has no surface to measure,
    # so the robot stops where its belief says and the map's 25 cm error stays. The belief is
    # the odometry corrected against the map (docs/navigation.md#localisation-against-the-map):
    # the tables on the way correct its 8 cm of drift, and the wrong bar, 25 cm off, is gated
    # out, so the robot truly stands at the point (the odometry alone: 8 cm short)
    ran = run(with_wrong_map(tmp_path, "navigate: {to: [6.0, 8.5]}"), seed=3)
    assert ran.summary["status"] == "success"
    assert not any("the IR puts" in e for e in ran.trace["event"])
    true_y = ran.summary["true_final_pose"][1] + load_world(EMPTY_BALLROOM).start[1]
    assert true_y == pytest.approx(8.5, abs=0.02)


def test_a_blocked_start_waits_and_plans_again_then_goes(run, tmp_path):
    # a guest stands in the only way out for 6 s, then leaves the party: navigate waits at rest,
    # plans again every second, and goes once the way is clear -- it does not fail
    world = tmp_path / "corridor.yaml"
    world.write_text(
        "room: {width: 10, height: 1.2}\nrobot: {start: [1, 0.6]}\n"
        "guests:\n  - stand: {at: [1.75, 0.6], leave: 6 s}\n"
    )
    ran = run(mission(tmp_path, "navigate: {to: [8, 0.6], blocked_timeout: 20 s}", world))
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0
    events = [e for e in ran.trace["event"] if e]
    assert any("no free path to (8 0.6) now" in e for e in events)
    assert not any("no free path for" in e for e in events)


def test_people_in_the_short_way_are_waited_for_before_a_long_way_round(run, tmp_path):
    # a guest stands in the 1.2 m gap between two boxes, on the straight way to the goal, and
    # leaves after 2 s; the way round the boxes is 3.4 m longer. navigate waits for the guest
    # rather than setting off round the room, then takes the short way
    world = tmp_path / "gap.yaml"
    world.write_text(
        "room: {width: 7, height: 6}\nrobot: {start: [2, 3]}\n"
        "objects:\n  - box: {at: [3, 4.8], size: [0.4, 2.4]}\n"
        "  - box: {at: [3, 1.65], size: [0.4, 1.5]}\n"
        "guests:\n  - stand: {at: [3, 3.3], radius: 0.25, leave: 2 s}\n"
    )
    ran = run(mission(tmp_path, "navigate: {to: [5, 3]}", world, duration=60))
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0
    events = [e for e in ran.trace["event"] if e]
    assert any("navigate: people in the way to (5 3); waiting" in e for e in events)
    assert s["distance_m"] < 3.5  # the straight 3 m, not the 6.4 m round the boxes


STUCK = """\
mission: stuck
duration: 60
limits: {{speed: 0.3, accel: 0.3, jerk: 0.5, emergency: {{accel: 1.0, jerk: 5.0}}}}
world: {world}
tree:
  repeat:
    child:
      selector:
        - estop_guard: {{range: 0.3, keep_out: [[[-0.25, 0.6], [0.25, 0.7]]]}}
        - navigate: {{to: [6.0, 1.8]}}
"""


def test_a_navigate_e_stopped_at_every_start_waits_longer_each_time_then_fails(run, tmp_path):
    # a keep-out box (a glass screen the IR cannot see, missing from the map) lies across
    # the only path navigate plans: every start ends in an e-stop 0.3 m short of it, and the
    # restart mode starts navigate over where it stood. It waits at rest 1, 2, 4, 8 s before
    # moving again and fails once stuck for blocked_timeout (20 s), rather than e-stopping
    # every few ticks until the runner calls the run held
    path = tmp_path / "stuck.yaml"
    path.write_text(STUCK.format(world=EMPTY_BALLROOM))
    ran = run(str(path))
    s = ran.summary
    assert s["status"] == "failure" and s["collisions"] == 0
    events = [e for e in ran.trace["event"] if e]
    waits = [e for e in events if "e-stopped again where it started; waiting" in e]
    assert [w.split("waiting ")[1].split(";")[0] for w in waits[:4]] == ["1 s", "2 s", "4 s", "8 s"]
    assert any("navigate: stuck for 20 s" in e for e in events)
    assert 4 <= s["estops"] <= 8
    assert s["sim_time_s"] < 30


def test_the_closing_step_at_a_place_is_a_controlled_stop_not_an_e_stop(run, tmp_path):
    # a window seat 0.26 m (rim) from the wall behind the goal spot, and a map that has the
    # seat 6 cm farther than it stands: on arrival the IR puts it -7 cm off and navigate backs
    # off 7 cm towards the wall. The guard is told the short move and the place it closes on
    # (the hold protocol), so it judges the 7 cm swept, not its 0.3 m straight ahead: no
    # e-stop (before: an e-stop at once, then `blocked for 20 s` and FAILURE)
    room = "room: {width: 4, height: 1.45}\nrobot: {start: [1, 0.51]}\nobjects:\n"
    world = tmp_path / "window.yaml"
    world.write_text(room + "  - box: {name: window seat, at: [3, 1.3], size: [1, 0.3]}\n")
    wrong = tmp_path / "window_map.yaml"
    wrong.write_text(room + "  - box: {name: window seat, at: [3, 1.33], size: [1, 0.24]}\n")
    path = Path(mission(tmp_path, "navigate: {to: window seat, side: south}", world, 60))
    path.write_text(path.read_text().replace("tree:", f"map: {wrong}\ntree:"))
    ran = run(str(path), seed=0)
    s = ran.summary
    events = [e for e in ran.trace["event"] if e]
    assert any("the IR puts window seat -" in e and "closing" in e for e in events)
    assert s["status"] == "success" and s["estops"] == 0 and s["collisions"] == 0
    gap = 1.15 - (0.51 + s["true_final_pose"][1]) - 0.25  # the seat's front edge to the rim
    assert gap == pytest.approx(0.45, abs=0.03)


DOORWAY = """\
room: {width: 6, height: 4}
robot: {start: [1, 3.2]}
objects:
  - wall: {name: divider 1, from: [3, 0], to: [3, 1.5]}
  - wall: {name: divider 2, from: [3, 2.5], to: [3, 4]}
  - table: {name: t1, at: [4.0, 1.0], radius: 0.4}
"""


def test_a_corner_past_a_doorway_close_by_a_table_does_not_e_stop(run, tmp_path):
    # through a 1.0 m doorway and round a table just past it: the planned path passes the
    # table at about the clearance (0.15 m, rim to rim). The guard judges the path the
    # robot will sweep (shared by navigate through the hold protocol), not a straight ray
    # along its heading; before, the guard stopped the robot in open space by the corner
    # (1 e-stop, `blocked for 20 s`, FAILURE after 38 s)
    world = tmp_path / "doorway.yaml"
    world.write_text(DOORWAY)
    from waiterbt.robot.profile import load_robot

    robot = load_robot(None)
    nav_map = NavMap(load_world(world))
    path = PathPlanner(nav_map.world, robot.radius_m + 0.15).plan((1.0, 3.2), (5.0, 0.5))
    assert path is not None and len(path) >= 3
    table = next(o for o in nav_map.world.objects if getattr(o, "name", "") == "t1")
    rim = min(
        clearance(table, (a[0] + (b[0] - a[0]) * k / 100, a[1] + (b[1] - a[1]) * k / 100))
        for a, b in zip(path, path[1:])
        for k in range(101)
    )
    assert 0.25 + 0.15 - 0.03 - 1e-6 <= rim <= 0.25 + 0.2  # centre to the table's rim
    ran = run(mission(tmp_path, "navigate: {to: [5.0, 0.5]}", world, 120), seed=0)
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0
    assert s["estops"] == 0


def test_held_by_a_guest_in_the_way_navigate_offers_the_guard_a_way_round(run, tmp_path):
    # a guest steps into the straight way 3 s after the start: the resume-mode guard stops
    # the robot and holds it. After 3 s held, navigate plans round the echo the map does not
    # explain and shares that path; the guard, judging the shared path, releases, and the
    # robot goes round. Before, the hold lasted until `blocked for 20 s` and FAILURE (23.9 s)
    world = tmp_path / "held.yaml"
    world.write_text(
        "room: {width: 6, height: 3}\nrobot: {start: [0.6, 1.5]}\n"
        "guests:\n  - stand: {at: [2.2, 1.5], arrive: 3 s}\n"
    )
    ran = run(mission(tmp_path, "navigate: {to: [5.0, 1.5]}", world, 60), seed=0)
    s = ran.summary
    events = [e for row in ran.trace["event"] for e in row.split(";") if e]
    assert "navigate: held: a way round to (5 1.5)" in events
    assert s["status"] == "success" and s["collisions"] == 0
    assert s["estops"] == 1 and s["sim_time_s"] < 40.0
    assert not any("blocked for" in e for e in events)


def test_a_way_round_that_turns_at_a_guest_beside_the_robot_does_not_start_clear():
    """Generated lounge 9 (bench/navigate_rooms.py, crowded): held by a guest at 67.5 deg
    (sensor 2 at 0.2 m), navigate offered a way round that began with a 1 cm stub west and
    then went north, past the guest; judged along the stub's direction it started clear,
    while the guard, judging the path, never released it: `blocked for 20 s`. The start is
    now judged as the guard judges the path, over its first 0.5 m."""
    from waiterbt.nav.people import CLEAR_START_M, first_leg_clear
    from waiterbt.robot.corridor import Corridor
    from waiterbt.robot.profile import DEFAULT

    corridor = Corridor(DEFAULT)
    ranges = [math.inf, math.inf, 0.2, 0.16, 1.05, math.inf, 0.99, math.inf]
    way_round = [(-1.78, 2.01), (-1.79, 2.01), (-2.06, 4.15)]
    assert not first_leg_clear(corridor, ranges, way_round, CLEAR_START_M)
    # the straight way west is clear, and judged so
    assert first_leg_clear(corridor, ranges, [(-1.78, 2.01), (-2.78, 2.01)], CLEAR_START_M)


def _through_the_narrow_room(run, tmp_path):
    """A 1.45 m room with a guest by its wall across the straight way: the run's summary,
    home without collision or e-stop."""
    world = tmp_path / "narrow.yaml"
    world.write_text(
        "room: {width: 6, height: 1.45}\nrobot: {start: [0.7, 0.75]}\n"
        "guests:\n  - stand: {at: [3, 0.35], radius: 0.25}\n"
    )
    ran = run(mission(tmp_path, "navigate: {to: [5.3, 0.75]}", world, duration=60), seed=0)
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0 and s["estops"] == 0
    return s


def test_a_guest_by_the_wall_of_a_narrow_room_is_passed_closer(run, tmp_path):
    # a guest stands by the wall of a 1.45 m room, across the straight way: the gap beside
    # them (0.85 m) takes the robot's 0.5 m only at less than the full clearance. Planned round
    # as a 0.3 m disc at the echo, kept 0.15 m off, no path passes: before, navigate stepped
    # back and forth ("no free path now") until the run ended `completed` at 60 s, 1.2 m from
    # the start. Now a second plan models the guest by their body, 0.1 m off, and passes
    s = _through_the_narrow_room(run, tmp_path)
    x, y = s["true_final_pose"]
    assert math.hypot(x - 4.6, y) < 0.05  # at the goal (the start frame)


def test_held_by_a_guest_off_the_way_in_a_narrow_room_the_way_round_passes_closer(run, tmp_path):
    # a guest steps in 0.3 m off the straight way of a 1.8 m room, 3 s after the start: the
    # resume-mode guard stops the robot. The gap beside the guest (0.8 m) is too narrow for
    # the 0.3 m disc at the echo kept 0.15 m off: before, no way round was ever offered and
    # navigate failed `blocked for 20 s` (23.1 s). Now the way round passes them 0.1 m off
    world = tmp_path / "held_narrow.yaml"
    world.write_text(
        "room: {width: 6, height: 1.8}\nrobot: {start: [0.7, 0.9]}\n"
        "guests:\n  - stand: {at: [2.0, 1.2], radius: 0.25, arrive: 3 s}\n"
    )
    ran = run(mission(tmp_path, "navigate: {to: [5.3, 0.9]}", world, duration=60), seed=0)
    s = ran.summary
    events = [e for row in ran.trace["event"] for e in row.split(";") if e]
    assert "navigate: held: a way round to (5.3 0.9)" in events
    assert not any("blocked for" in e for e in events)
    assert s["status"] == "success" and s["collisions"] == 0 and s["estops"] == 1


def test_a_guest_in_a_gap_is_passed_closer_rather_than_round_the_room(run, tmp_path):
    # a guest (0.2 m) stands in the 1.32 m gap between two boxes, across the straight way,
    # seen at the start. Round the 0.3 m disc at the echo, kept 0.15 m off, the gap is closed
    # and the way round the boxes is 3.9 m longer; past the guest's body, 0.1 m off, it is
    # open. Before, the first plan's detour was taken: "people in the way; waiting" 3 s, then
    # 6.77 m round the lower box in 29 s. Now a detour is taken only when the plan closer past
    # the people has no shorter way (docs/navigation.md#close-past-people): the straight 2.8 m
    world = tmp_path / "gap_guest.yaml"
    world.write_text(
        "room: {width: 7, height: 6}\nrobot: {start: [2.2, 3.19]}\n"
        "objects:\n  - box: {at: [3, 4.885], size: [0.4, 2.23]}\n"
        "  - box: {at: [3, 1.6775], size: [0.4, 1.555]}\n"
        "guests:\n  - stand: {at: [3, 3.52], radius: 0.2}\n"
    )
    ran = run(mission(tmp_path, "navigate: {to: [5, 3.19]}", world, duration=60), seed=0)
    s = ran.summary
    events = [e for row in ran.trace["event"] for e in row.split(";") if e]
    assert not any("people in the way" in e for e in events)
    assert s["status"] == "success" and s["collisions"] == 0 and s["estops"] == 0
    assert s["distance_m"] < 3.2  # the straight 2.8 m, not 6.8 m round a box
    # ... and past the guest no nearer than the 0.1 m the plan keeps off their body
    x = [v + 2.2 for v in ran.trace["true_x"]]
    y = [v + 3.19 for v in ran.trace["true_y"]]
    least = min(math.hypot(a - 3, b - 3.52) for a, b in zip(x, y)) - 0.25 - 0.2
    assert least >= 0.1


def test_held_next_to_a_guest_with_no_way_round_steps_aside_then_goes_round(run, tmp_path):
    # a guest (0.28 m) steps in 0.35 m off the straight way of a 1.6 m room, 3 s after the
    # start, and the guard holds the robot beside them: every way round from where it stands
    # starts through the guest, none starts clear, and nobody is pressed against the robot.
    # Before, the hold lasted until `blocked for 20 s` (FAILURE at 23.1 s). Now, held 6 s with
    # no way round, navigate offers a step aside; the guard releases it, the robot steps
    # back and plans from there, round the guest
    world = tmp_path / "held_aside.yaml"
    world.write_text(
        "room: {width: 6, height: 1.6}\nrobot: {start: [0.7, 0.8]}\n"
        "guests:\n  - stand: {at: [2.0, 1.15], radius: 0.28, arrive: 3 s}\n"
    )
    ran = run(mission(tmp_path, "navigate: {to: [5.3, 0.8]}", world, duration=60), seed=0)
    s = ran.summary
    events = [e for row in ran.trace["event"] for e in row.split(";") if e]
    assert "navigate: held: a step aside offered" in events
    assert not any("blocked for" in e for e in events)
    assert s["status"] == "success" and s["collisions"] == 0 and s["estops"] == 1


def test_a_short_way_round_people_is_not_compared_with_the_maps_own_path(
    run, tmp_path, monkeypatch
):
    # the detour check compares a way round the people seen with the map's own path to the
    # same goal; the map's path is never shorter than the straight line, so a way round no
    # more than DETOUR_M longer than that line cannot be a detour, and the map's planner is
    # not asked (one plan fewer per replan). Before, every plan round a guest planned the
    # map's path once more in _plan and once more in _wait_out_detour. The run is the narrow
    # room above: the same course, home, no e-stop
    from waiterbt.nav.planner import PathPlanner
    from waiterbt.nodes.navigate import DETOUR_M, Navigate

    calls: list[object] = []  # the planners asked for a path inside the detour check
    asked = []  # the map's own planner asked while a way round the guest was planned
    extras = []  # each way round the guest: its length over the straight line (m)
    plan, plan_people, wait = PathPlanner.plan, Navigate._plan, Navigate._wait_out_detour

    def counted_plan(self, a, b):
        calls.append(self)
        return plan(self, a, b)

    def counted(nav, fn, *args):
        calls.clear()
        out = fn(nav, *args)
        return out, [c for c in calls if c is nav.planner]  # the map's own, not the wider

    def checked_plan(self, *args):
        (path, planner), mine = counted(self, plan_people, *args)
        if path is not None and planner.extra:  # planned round the guest
            asked.extend(mine)
            extras.append(
                sum(math.dist(a, b) for a, b in zip(path, path[1:])) - math.dist(path[0], path[-1])
            )
        return path, planner

    def checked_wait(self, planner, here, path):
        out, mine = counted(self, wait, planner, here, path)
        if planner.extra:
            asked.extend(mine)
        return out

    monkeypatch.setattr(PathPlanner, "plan", counted_plan)
    monkeypatch.setattr(Navigate, "_plan", checked_plan)
    monkeypatch.setattr(Navigate, "_wait_out_detour", checked_wait)
    _through_the_narrow_room(run, tmp_path)
    assert extras and all(extra <= DETOUR_M for extra in extras)  # short ways round the guest
    assert not asked  # ... none of them compared with the map's own path
