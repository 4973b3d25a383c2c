"""estop_guard: restart, hard stop, resume on a route (the abort mode runs in the hallway)."""

from __future__ import annotations

import math

WALL_AHEAD = """\
world: box ahead
robot: {start: [0, 0]}
objects:
  - box: {at: [1.35, 0], size: [0.2, 2]}
"""


def _mission(tmp_path, stop: str) -> str:
    (tmp_path / "ahead.yaml").write_text(WALL_AHEAD)
    # accelerate never looks for a dock: only the guard can stop it before the box
    return f"""\
mission: guard test
duration: 30
world: {tmp_path / "ahead.yaml"}
tree:
  selector:
    - estop_guard: {{range: 0.3, stop: {stop}}}
    - sequence:
        - accelerate: {{direction: 3}}
        - wait: {{seconds: 60}}
"""


def _gap(ran) -> float:
    """Ground-truth gap between the robot's front and the box face at x = 1.25."""
    return 1.25 - (ran.summary["true_final_pose"][0] + 0.25)


def test_emergency_stop_short_of_the_box(run, tmp_path):
    ran = run(_mission(tmp_path, "emergency"))
    s = ran.summary
    assert s["estops"] == 1 and s["collisions"] == 0
    # triggered below 0.3 m; at 0.1 m/s the emergency stop takes 1.4 cm
    assert 0.2 < _gap(ran) < 0.3
    i = ran.trace["event"].index("estop")
    assert ran.trace["cmd_vx"][i + 1] > 0  # jerk-limited: not zero in one step
    assert s["peak_accel"] <= 1.0 + 1e-6


def test_hard_stop_is_one_step(run, tmp_path):
    ran = run(_mission(tmp_path, "hard"))
    i = ran.trace["event"].index("estop")
    assert ran.trace["cmd_vx"][i - 1] > 0.09 and ran.trace["cmd_vx"][i] == 0.0
    assert ran.summary["collisions"] == 0


CROSSING = """\
world: crossing
robot: {start: [0, 0]}
guests:
  # walks across the route 1 m ahead, then away: the robot must wait for it
  - waypoints: {path: [[1.3, 2.5], [1.3, -6.0]], speed: 0.4}
"""


def test_resume_holds_then_lands_on_the_leg_target(run, tmp_path):
    (tmp_path / "crossing.yaml").write_text(CROSSING)
    ran = run(f"""\
mission: route with a crossing guest
duration: 120
world: {tmp_path / "crossing.yaml"}
tree:
  selector:
    - estop_guard: {{range: 0.3, mode: resume, clear_for: 1.0}}
    - sequence:
        - move: {{by: [3.0, 0]}}
""")
    s = ran.summary
    assert s["status"] == "success"
    assert s["estops"] >= 1 and s["collisions"] == 0
    events = [e for row in ran.trace["event"] for e in row.split(";") if e]
    assert events.count("resume") == s["estops"]
    # after the hold the same leg resumes towards the same target: the engine lands on it
    # exactly; the wheels (0.1 s motor lag) are still settling the last fraction of a mm
    assert math.dist(ran.engine_position, (3.0, 0.0)) < 1e-6
    assert math.dist(s["true_final_pose"], (3.0, 0.0)) < 1e-3
    stopped = [i for i, row in enumerate(ran.trace["event"]) if "estop" in row][0]
    resumed = [i for i, row in enumerate(ran.trace["event"]) if "resume" in row][0]
    assert (resumed - stopped) * 0.05 >= 1.0  # held at least clear_for


BLACK_AHEAD = """\
world: black box ahead
robot: {start: [0, 0]}
objects:
  - box: {at: [1.35, 0], size: [0.2, 2], black: true}
"""


def test_keep_out_stops_short_of_what_the_ir_cannot_see(run, tmp_path):
    (tmp_path / "black.yaml").write_text(BLACK_AHEAD)
    mission = """\
mission: black box
duration: 30
world: {world}
tree:
  selector:
    - estop_guard: {{range: 0.3{keep_out}}}
    - sequence:
        - accelerate: {{direction: 3}}
        - wait: {{seconds: 60}}
"""
    blind = run(mission.format(world=tmp_path / "black.yaml", keep_out=""))
    assert blind.summary["collisions"] == 1 and blind.summary["estops"] == 0
    zone = ", keep_out: [[[1.25, -1], [1.45, 1]]]"
    kept = run(mission.format(world=tmp_path / "black.yaml", keep_out=zone))
    assert kept.summary["collisions"] == 0 and kept.summary["estops"] == 1
    # it triggers when the disc inflated by the 5 cm margin is 0.3 m from the zone, and the
    # emergency stop from 0.1 m/s takes 1.4 cm more
    assert 0.3 < 1.25 - (kept.summary["true_final_pose"][0] + 0.25) < 0.35


def test_keep_out_must_be_boxes(tmp_path, capsys):
    from waiterbt.cli import main

    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "mission: bad zone\n"
        "tree:\n"
        "  selector:\n"
        "    - estop_guard: {keep_out: [[1, 2]]}\n"
        "    - wait: {seconds: 1}\n"
    )
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:4:32: error: 'keep_out[0]' must be a box" in err


def test_a_person_straight_ahead_in_a_turns_blend_stops_the_robot():
    """tables.yaml at 40 orders an hour, seed 5 (at 99a24d6, 455.85 s): the robot drove west
    along the bar at 0.29 m/s, the path turning south-west 7 cm ahead, the follower's velocity
    still 22 degrees off the next leg (a turn's blend); a guest stood straight ahead of the
    motion, sensor 0 reading 0.19 m -- beside the polyline, so the guard judged only the
    stopping distance straight ahead, e-stopped at 0.09 m and the robot touched the guest.
    Now a person (an echo the leaf's map does not explain) straight along the motion within
    the range stops it; a table the path turns round (the map explains it) does not."""
    from waiterbt.motion.limits import stopping_distance
    from waiterbt.robot.corridor import ClearRule, SweptPath
    from waiterbt.robot.profile import DEFAULT

    rule = ClearRule(DEFAULT, 0.3)
    ranges = [0.193, 0.296, 0.318, 0.822, math.inf, 0.579, math.inf, math.inf]
    ahead = [(0.0, 0.0), (-0.074, -0.008), (-0.305, -0.163), (-0.46, -0.395), (-0.514, -0.668)]
    a = math.radians(-168.0)
    vx, vy = 0.293 * math.cos(a), 0.293 * math.sin(a)
    lag = DEFAULT.wheels.motor_lag_s
    stop_m = stopping_distance(0.293, 1.0, 5.0, lag) + 0.03  # at the emergency limits
    blend_m = stopping_distance(0.293, 0.3, 0.5, lag)  # at the mission's (tables.yaml)

    def person(i):
        return lambda r, pose: [k == i for k in range(8)]

    seen = SweptPath(tuple(ahead), people=person(0))
    why = rule.blocked(ranges, (0.0, 0.0), vx, vy, seen, stop_m, blend_m)
    # judged into the wedge beside cone 0 (where the person may stand), the path itself is
    # blocked within the range and said first; before, only the straight way ahead was
    # ("someone ahead" at 0.147 m)
    assert why is not None and why.clearance_m < 0.3 and str(why).startswith("sensor 0 ")
    # the same echo explained by the map (a table the path turns round): not judged so
    table = SweptPath(tuple(ahead), people=lambda r, pose: [False] * 8)
    assert rule.blocked(ranges, (0.0, 0.0), vx, vy, table, stop_m, blend_m) is None
    # at rest (no stopping distance, no blend) the straight way beyond the vertex is not
    # judged: a start is not cut short by someone the path turns away from. (The path
    # itself is: into the wedge beside cone 0 the person may stand 1 mm inside the turned
    # leg's corridor, so this start is held on the path, not by the straight way)
    rest = rule.blocked(ranges, (0.0, 0.0), vx, vy, seen)
    assert rest is not None and str(rest).startswith("sensor 0 on the path")
    assert rule.blocked(ranges, (0.0, 0.0), vx, vy, table) is None
    # nor a person beyond the path's end, where the robot stops
    short = SweptPath(((0.0, 0.0), (-0.05, -0.005)), people=person(0))
    assert rule.blocked(ranges, (0.0, 0.0), vx, vy, short, stop_m, blend_m) is None


def test_a_standing_guest_seen_at_a_cone_s_edge_across_the_path_stops_the_robot():
    """The evening in the randomised ballroom, seed 122 (speed3 merged, before this guard):
    seek_guest's roam started 0.12 m beside a standing guest (radius 0.21 m) whose body
    crossed the planned path, seen only at the edge of cone 6: the echo lay 4 cm beside the
    corridor, so the path was judged clear until sensor 6 read too close to measure, 0.05 m
    from the guest at 0.25 m/s, and the robot touched them. This is that tick, 0.077 m from
    the guest (true gap, the simulator's ground truth): a person's echo is judged into the
    blind wedge beside its cone, where the rest of the guest stands and no cone sees."""
    from waiterbt.motion.limits import stopping_distance
    from waiterbt.robot.corridor import ClearRule, SweptPath
    from waiterbt.robot.profile import DEFAULT

    rule = ClearRule(DEFAULT, 0.3)
    ranges = [math.inf, math.inf, math.inf, math.nan, math.inf, 1.0873, 0.1167, 0.7640]
    pose = (3.358945, 8.015256)
    points = ((3.324282, 8.061487), (4.293527, 6.774732), (4.514547, 6.443953))
    vx, vy = 0.126348, -0.167738
    speed = math.hypot(vx, vy)
    lag = DEFAULT.wheels.motor_lag_s
    stop_m = stopping_distance(speed, 1.0, 5.0, lag) + 0.03
    blend_m = stopping_distance(speed, 0.3, 0.5, lag)
    people = [False] * 6 + [True, True]  # sensors 6 and 7: echoes the map does not explain
    seen = SweptPath(points, people=lambda r, p: people)
    why = rule.blocked(ranges, pose, vx, vy, seen, stop_m, blend_m, 0.259)
    assert why is not None and "sensor 6" in str(why) and why.clearance_m < 0.259
    # the same echo explained by the map (a table's edge): judged by its cone only, as before
    table = SweptPath(points, people=lambda r, p: [False] * 8)
    assert rule.blocked(ranges, pose, vx, vy, table, stop_m, blend_m, 0.259) is None


def test_a_too_close_reading_beside_the_way_blocks_a_start_along_it():
    """A guest pressed against the robot's side reads too close to measure (-inf). Before, a
    -inf put the echo at the sensor itself, on the rim: for a sensor just behind square to
    the way (91 degrees off) the sensor was on the back half and left out, so the way
    counted as clear and a motion started (after an e-stop, too) along the guest's body. The
    echo is somewhere between the sensor and the IR's minimum range: the cone's forward edge
    at that range is ahead of the centre and in the corridor. (Up to 90 degrees off, the
    point on the rim blocked the way already.)"""
    from waiterbt.robot.corridor import ClearRule, Corridor
    from waiterbt.robot.profile import DEFAULT

    bearings = DEFAULT.ir.bearings_deg
    side = 2  # the sensor at 67.5 degrees: the way is along -23.5 degrees, 91 degrees off
    a = math.radians(bearings[side] - 91.0)
    vx, vy = math.cos(a), math.sin(a)
    ranges = [math.inf] * 8
    ranges[side] = -math.inf
    corridor = Corridor(DEFAULT)
    assert corridor.clearance(ranges, vx, vy) == 0.0
    why = ClearRule(DEFAULT, 0.3).blocked(ranges, (0.0, 0.0), vx, vy)
    assert why is not None and str(why) == f"sensor {side} at 0.000 m"
    # the same sensor with nothing in reach, or the way straight away from it: clear
    assert corridor.clearance([math.inf] * 8, vx, vy) == math.inf
    away = math.radians(bearings[side] + 180.0)
    assert corridor.clearance(ranges, math.cos(away), math.sin(away)) == math.inf
