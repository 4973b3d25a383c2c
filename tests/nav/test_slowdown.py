"""Slow down before people, e-stop for the unexpected; replan after the hold_timeout
(docs/navigation.md#slowing-down-before-people)."""

from __future__ import annotations

import math
import sys
import tempfile
from pathlib import Path

import pytest

from waiterbt.motion.limits import Limits, stopping_distance
from waiterbt.nav.slowdown import SPARE_M, speed_cap

ROOT = Path(__file__).resolve().parents[2]
LIMITS = Limits(speed=0.3, accel=0.3, jerk=0.5)

MISSION = """\
mission: slow
duration: 60
limits: {{speed: 0.3, accel: 0.3, jerk: 0.5, emergency: {{accel: 1.0, jerk: 5.0}}}}
world: {world}
tree:
  selector:
    - estop_guard: {{range: 0.3, mode: resume{guard}}}
    - navigate: {{to: [5.0, {y}]}}
"""


def _mission(tmp_path: Path, world: str, guard: str = "", y: float = 1.5) -> str:
    (tmp_path / "room.yaml").write_text(world)
    path = tmp_path / "slow.yaml"
    path.write_text(MISSION.format(world=tmp_path / "room.yaml", guard=guard, y=y))
    return str(path)


def test_the_cap_stops_in_time_at_the_missions_limits():
    lag, dt = 0.05, 0.05
    assert speed_cap(math.inf, 0.3, LIMITS, lag, dt) == math.inf
    assert speed_cap(2.0, 0.3, LIMITS, lag, dt) == math.inf  # the top speed stops in time
    assert speed_cap(0.3 + SPARE_M, 0.3, LIMITS, lag, dt) == 0.0
    caps = [speed_cap(0.3 + SPARE_M + d, 0.3, LIMITS, lag, dt) for d in (0.02, 0.1, 0.2, 0.3)]
    assert caps == sorted(caps) and 0.0 < caps[1] < LIMITS.speed
    for d, cap in zip((0.02, 0.1, 0.2, 0.3), caps):
        if 0.0 < cap < math.inf:  # its gentle stop ends outside the range plus the spare
            assert stopping_distance(cap, LIMITS.accel, LIMITS.jerk, lag + dt) <= d + 1e-9


def test_a_guest_standing_ahead_is_eased_up_to_not_e_stopped_for(run, tmp_path):
    # a guest stands on the straight way, out of the IR's reach at the start: the robot sees
    # them from about 1.4 m, slows down at the mission's limits to stop short of the guard's
    # range, waits, plans round them and arrives. Before: an e-stop at the guard's range (the
    # emergency limits, 1 m/s^2), then 3 s held, then the way round
    world = (
        "room: {width: 6, height: 3}\nrobot: {start: [0.6, 1.5]}\n"
        "guests:\n  - stand: {at: [3.0, 1.75]}\n"
    )
    ran = run(_mission(tmp_path, world), seed=0)
    s = ran.summary
    events = [e for row in ran.trace["event"] for e in row.split(";") if e]
    assert s["status"] == "success" and s["collisions"] == 0
    assert s["estops"] == 0
    assert "navigate: stopped short of something on the way to (5 1.5)" in events


def test_after_the_guards_hold_timeout_navigate_takes_a_way_round(run, tmp_path):
    # a guest steps into the way right in front of the robot (an e-stop: unexpected) and
    # stays. With hold_timeout 5 s the hold runs out after 5 s: navigate plans round the
    # guest and goes, instead of failing ("held too long", before)
    world = (
        "room: {width: 6, height: 3}\nrobot: {start: [0.6, 1.5]}\n"
        "guests:\n  - stand: {at: [2.2, 1.5], arrive: 4 s}\n"
    )
    ran = run(_mission(tmp_path, world, ", hold_timeout: 5 s"), seed=0)
    s = ran.summary
    events = [e for row in ran.trace["event"] for e in row.split(";") if e]
    assert s["estops"] == 1
    assert "navigate: held for 5 s: a way round to (5 1.5)" in events
    assert s["status"] == "success" and s["collisions"] == 0


def test_a_hold_with_no_way_round_fails_with_its_reason(run, tmp_path):
    # the same, in a corridor too narrow to pass the guest: FAILURE, saying why
    world = (
        "room: {width: 6, height: 1.0}\nrobot: {start: [0.6, 0.5]}\n"
        "guests:\n  - stand: {at: [2.2, 0.5], arrive: 4 s}\n"
    )
    ran = run(_mission(tmp_path, world, ", hold_timeout: 5 s", y=0.5), seed=0)
    s = ran.summary
    events = [e for row in ran.trace["event"] for e in row.split(";") if e]
    assert s["status"] == "failure" and s["collisions"] == 0
    assert "navigate: held for 5 s: no way round to (5 0.5)" in events


@pytest.mark.parametrize(
    ("seed", "kind", "places"),
    [(86, "two_rooms", "bar -> t4"), (75, "corridor", "counter 4 -> counter 2")],
)
def test_paths_keep_the_drift_off_the_guards_corridor_where_the_room_allows(seed, kind, places):
    # generated rooms of bench/navigate_rooms.py, drift on. Before, the path passed the divider
    # wall's end (two rooms 86) or a corridor wall (75) at the planning clearance, 13 cm: the
    # odometry's few centimetres of drift put the wall in the corridor the guard judges (an
    # e-stop "on the path at 0.299 m"; in 86 the held leg then failed 7.3 m from home). Now
    # paths keep WIDE_SPARE_M more where the room allows it
    sys.path.insert(0, str(ROOT / "bench"))
    import navigate_rooms

    import waiterbt

    with tempfile.TemporaryDirectory() as tmp:
        text, got_kind, got_places = navigate_rooms.route(seed, "none", Path(tmp))
        summary = waiterbt.run_mission(waiterbt.load_mission(text), seed=seed).as_dict()
    assert (got_kind, got_places) == (kind, places)
    assert summary["status"] == "success"
    assert summary["estops"] == 0 and summary["collisions"] == 0
    assert math.hypot(*summary["true_final_pose"]) < 0.5


def test_a_step_aside_among_guests_keeps_off_the_walls_the_ir_cannot_see():
    # generated crowded two rooms 30 (bench/navigate_rooms.py): hemmed in by diners by the
    # divider, the robot stands inside the clearance; a step aside was checked only against
    # the IR and the inflated map (any way out goes when the start is inside it), and drove
    # into the divider's end, straight ahead in the gap between two IR cones (collided after
    # 238 s). Steps aside now keep the robot's disc off the map
    sys.path.insert(0, str(ROOT / "bench"))
    import navigate_rooms

    import waiterbt

    with tempfile.TemporaryDirectory() as tmp:
        text, kind, _ = navigate_rooms.route(30, "crowded", Path(tmp))
        summary = waiterbt.run_mission(waiterbt.load_mission(text), seed=30).as_dict()
    assert kind == "two_rooms"
    assert summary["collisions"] == 0
    assert summary["status"] in ("success", "failure")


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


def test_no_progress_towards_the_goal_fails_with_its_reason_instead_of_freezing(monkeypatch):
    # generated crowded lounge 81 (bench/navigate_rooms.py) e-stopped every 10-20 s between the
    # same few spots among the guests, each hold shorter than blocked_timeout, and ran the
    # whole 600 s to end 'completed' 3.7 m from home (39 e-stops, at b4f06c7). With the
    # localisation and the landing merged, two rooms 30 was such a trip; with the ways round
    # looked for again while held (docs/navigation.md) it fails `blocked for 20 s` on its own,
    # and restaurant 8 was one; with the plan that passes people closer
    # (docs/navigation.md#close-past-people) restaurant 8 gets home, and restaurant 36 is
    # one; with the speed cap held inside a turn's blend
    # (docs/navigation.md#slowing-down-before-people) restaurant 36 gets home, and
    # restaurant 44 is one: without the watch it
    # is still going when 400 s run out; with it the leg fails with the reason once the way
    # left has not shrunk by 0.5 m for 90 s
    sys.path.insert(0, str(ROOT / "bench"))
    import navigate_rooms

    import waiterbt
    import waiterbt.nodes.navigate as navigate
    from waiterbt.nodes.navigate import PROGRESS_S

    def route_run(watch: float) -> tuple[dict, list[tuple[float, str]]]:
        monkeypatch.setattr(navigate, "PROGRESS_S", watch)
        events = _Events()
        with tempfile.TemporaryDirectory() as tmp:
            text, kind, _ = navigate_rooms.route(44, "crowded", Path(tmp))
            assert kind == "restaurant"
            summary = waiterbt.run_mission(
                waiterbt.load_mission(text), seed=44, duration=400.0, recorders=[events]
            ).as_dict()
        return summary, events.events

    unwatched, _ = route_run(float("inf"))
    assert unwatched["status"] == "completed"  # 400 s gone, the trip neither home nor failed
    summary, events = route_run(PROGRESS_S)
    assert summary["status"] == "failure"
    assert summary["collisions"] == 0
    reasons = [(t, e) for t, e in events if e == f"navigate: no progress for {PROGRESS_S:g} s"]
    assert len(reasons) == 1
    assert summary["sim_time_s"] < 400.0


def test_stuck_against_someone_pressed_to_the_robot_steps_aside_rather_than_freezing():
    # the evening in generated crowded restaurant 8: on the way to the bar a guest stood
    # pressed against the robot's back-left (sensor 5 at -inf / 5 cm); every new plan brushed
    # them and e-stopped ('e-stopped again where it started'), 'stuck for 20 s', and the
    # mission's next try started the same way: the robot moved less than 5 cm in 60 s and the
    # run ended 'held' after 351 s (with the roam's shared path, 27d7071). Now the second
    # such start in a row with an echo nearer than 0.1 m steps aside first
    import waiterbt

    mission = waiterbt.load_mission(ROOT / "missions" / "evening.yaml")
    summary = waiterbt.run_mission(
        mission, seed=8, world=ROOT / "missions" / "worlds" / "restaurants.yaml", duration=420
    ).as_dict()
    assert summary["status"] == "completed"
    assert summary["collisions"] == 0 and not summary["spilled"]


class _Still:
    """The little of a run ``Navigate._capped`` reads: the pose and the clock. (Ballroom
    evening seed 199, on a guard that waited for the base to stop coasting -- tried and taken
    out again, docs/benchmarks.md -- crept 0.1 mm a cycle beside a guest for 110 s: at rest
    the cap said go, one tick after setting off 0.)"""

    def __init__(self) -> None:
        self.at, self.t = (0.0, 0.0), 0.0
        self.clock = self

    def pose(self) -> tuple[float, float]:
        return self.at

    def now(self) -> float:
        return self.t


def _capped_navigate(run: _Still):  # noqa: ANN202 - a Navigate without its mission
    from waiterbt.nodes.navigate import Navigate

    nav = object.__new__(Navigate)
    nav.__dict__["run"] = run  # the node's run context, as setup() would give it
    nav.capped_at, nav.cap_lifted, nav.cap_relapses, nav.relapsed_since = None, False, 0, None
    return nav


def test_the_cap_counts_as_0_once_it_falls_again_twice_where_the_robot_stands():
    from waiterbt.nodes.navigate import CAPPED_AWAY_M, CAPPED_RELAPSES

    run = _Still()
    nav = _capped_navigate(run)
    seen = []
    for k in range(2 * CAPPED_RELAPSES + 2):  # 0 moving, lifted at rest, 0 again, ...
        run.t = 0.1 * k
        run.at = (0.0001 * k, 0.0)  # a tenth of a millimetre a cycle
        seen.append(nav._capped(0.0 if k % 2 == 0 else math.inf))
    assert seen[: 2 * CAPPED_RELAPSES] == [0.0, math.inf] * CAPPED_RELAPSES
    assert seen[-1] == 0.0  # the third lift at the same spot: still 0
    assert nav.relapsed_since == pytest.approx(0.1 * (2 * CAPPED_RELAPSES + 1))
    run.at = (CAPPED_AWAY_M + 0.01, 0.0)  # the robot got away: the cap is the cap again
    assert nav._capped(math.inf) == math.inf
    assert nav.relapsed_since is None


def test_a_cap_that_lifts_and_stays_lifted_is_never_counted_as_0():
    run = _Still()
    nav = _capped_navigate(run)
    assert nav._capped(0.0) == 0.0  # a walker steps in front ...
    for k in range(1, 50):  # ... and goes: the robot sets off and gets away
        run.t, run.at = 0.05 * k, (0.01 * k, 0.0)
        assert nav._capped(0.3) == 0.3
    assert nav.capped_at is None
