"""The people memory: where people were seen lately, kept across a step back, a turn or the
gap between two IR cones (docs/navigation.md#people-remembered)."""

from __future__ import annotations

import math

import numpy as np

from waiterbt.nav.people import MEMORY_S, PeopleMemory

#: the default IR: eight sensors 45 degrees apart, 17 degree cones, 1.2 m range
BEARINGS = np.radians([157.5, 112.5, 67.5, 22.5, -22.5, -67.5, -112.5, -157.5])
RADIUS = 0.2
INF = math.inf


def _frame(sensor: int, reading: float) -> tuple[list[float], np.ndarray]:
    ranges = [INF] * 8
    ranges[sensor] = reading
    mask = np.zeros(8, dtype=bool)
    mask[sensor] = True
    return ranges, mask


def _seen_ahead(memory: PeopleMemory) -> tuple[float, float]:
    # a guest 0.4 m from the rim along sensor 3 (22.5 degrees), seen from the origin
    ranges, mask = _frame(3, 0.4)
    memory.see(0.0, (0.0, 0.0), ranges, BEARINGS, RADIUS, mask)
    ((point, ray),) = memory.echoes()
    assert math.isclose(math.hypot(*ray), 1.0)
    return point


def test_a_guest_out_of_the_irs_sight_is_remembered_until_the_memory_runs_out():
    memory = PeopleMemory(17.0, 1.2)
    x, y = _seen_ahead(memory)
    assert math.isclose(math.hypot(x, y), 0.6)  # the robot's radius plus the reading
    # stepped back 1.5 m away from them: beyond the IR's range, nothing seen -- kept
    nothing = np.zeros(8, dtype=bool)
    back = (-1.5 * math.cos(BEARINGS[3]), -1.5 * math.sin(BEARINGS[3]))
    memory.see(MEMORY_S - 1.0, back, [INF] * 8, BEARINGS, RADIUS, nothing)
    assert [p for p, _ in memory.echoes()] == [(x, y)]
    # ... and forgotten once MEMORY_S has passed since they were last seen
    memory.see(MEMORY_S + 0.1, back, [INF] * 8, BEARINGS, RADIUS, nothing)
    assert memory.echoes() == []


def test_a_guest_in_the_gap_between_two_cones_is_remembered():
    memory = PeopleMemory(17.0, 1.2)
    _seen_ahead(memory)
    # the robot turns (its sensors, in the map frame, turn by 22.5 degrees): the guest is
    # 22.5 degrees, between the cones of sensors 2 and 3, now at 45 and 0 degrees (each
    # 8.5 degrees either side of its bearing): no cone covers them, nothing is seen
    turned = BEARINGS - math.radians(22.5)
    memory.see(1.0, (0.0, 0.0), [INF] * 8, turned, RADIUS, np.zeros(8, dtype=bool))
    assert len(memory.echoes()) == 1


def test_a_guest_the_ir_sees_through_is_forgotten_at_once():
    memory = PeopleMemory(17.0, 1.2)
    _seen_ahead(memory)
    # the same cone reads nothing within its 1.2 m: the guest has moved on
    memory.see(1.0, (0.0, 0.0), [INF] * 8, BEARINGS, RADIUS, np.zeros(8, dtype=bool))
    assert memory.echoes() == []
    # ... and a reading beyond where they stood (a wall behind them) says the same
    _seen_ahead(memory)
    ranges = [INF] * 8
    ranges[3] = 0.9
    memory.see(1.0, (0.0, 0.0), ranges, BEARINGS, RADIUS, np.zeros(8, dtype=bool))
    assert memory.echoes() == []


def test_a_nearer_reading_or_a_lost_one_does_not_forget_a_guest():
    memory = PeopleMemory(17.0, 1.2)
    _seen_ahead(memory)
    for reading in (0.3, math.nan, -INF):  # someone nearer, no data, closer than the minimum
        ranges = [INF] * 8
        ranges[3] = reading
        memory.see(1.0, (0.0, 0.0), ranges, BEARINGS, RADIUS, np.zeros(8, dtype=bool))
        assert len(memory.echoes()) == 1, reading


def test_a_guest_seen_again_is_refreshed_not_doubled():
    memory = PeopleMemory(17.0, 1.2)
    _seen_ahead(memory)
    for t in range(1, 30):  # seen again every second, a centimetre apart: one echo, kept
        ranges, mask = _frame(3, 0.4 + 0.01 * (t % 2))
        memory.see(float(t), (0.0, 0.0), ranges, BEARINGS, RADIUS, mask)
    assert len(memory.echoes()) == 1


def test_only_the_latest_frame_and_the_people_near_the_robot_are_planned_round():
    from waiterbt.nav.people import MEMORY_NEAR_M

    memory = PeopleMemory(17.0, 1.2)
    x, y = _seen_ahead(memory)  # 0.4 m from the rim: near
    assert memory.echoes((0.0, 0.0), RADIUS) == memory.echoes()
    # moved 0.5 m away from them, the cone turned off them (in the gap): still remembered,
    # and still planned round while within MEMORY_NEAR_M of the rim
    nothing = np.zeros(8, dtype=bool)
    turned = BEARINGS - math.radians(22.5)
    u = (math.cos(BEARINGS[3]), math.sin(BEARINGS[3]))
    for step in (0.1, 1.0):
        here = (-step * u[0], -step * u[1])
        memory.see(1.0, here, [INF] * 8, turned, RADIUS, nothing)
        assert len(memory.echoes()) == 1
        rim = math.dist(here, (x, y)) - RADIUS
        planned = memory.echoes(here, RADIUS)
        assert len(planned) == (1 if rim < MEMORY_NEAR_M else 0), step
    # ... while a guest in the latest frame is planned round however far off
    ranges, mask = _frame(3, 1.1)
    memory.see(2.0, (0.0, 0.0), ranges, BEARINGS, RADIUS, mask)
    assert len(memory.echoes((0.0, 0.0), RADIUS)) == 1


def test_navigate_plans_round_a_guest_just_seen_who_is_now_in_the_gap_between_two_cones(
    tmp_path,
):
    # a guest is seen 0.4 m off the rim along sensor 3 (22.5 degrees); a moment later the
    # robot stands 0.23 m aside and the guest is straight ahead of it, in the 28 degree gap
    # between the cones of sensors 3 and 4: no sensor sees them. Before, a plan made then
    # (a replan after an e-stop, a hold running out) knew only the frame of now and went
    # straight through them to a goal beyond -- the e-stop by a guest "first seen inside the
    # guard's range" of the crowded rooms. Now the plan keeps off where they were seen
    from waiterbt.motion.engine import MotionEngine
    from waiterbt.motion.limits import Limits
    from waiterbt.nav.people import PERSON_RADIUS_M
    from waiterbt.nodes.navigate import Navigate
    from waiterbt.nodes.run_context import MissionContext
    from waiterbt.robot.corridor import Corridor
    from waiterbt.robot.perception import Observation
    from waiterbt.robot.profile import DEFAULT
    from waiterbt.world.model import load_world
    from waiterbt.world.places import NavMap

    start = (0.9, 2.23)
    world = tmp_path / "room.yaml"
    world.write_text(
        f"room: {{width: 6, height: 4.46}}\nrobot: {{start: [{start[0]}, {start[1]}]}}\n"
    )
    engine = MotionEngine(Limits(0.3, 0.3, 0.5))
    run = MissionContext(
        robot=DEFAULT, engine=engine, dt_s=0.05, seed=0, nav_map=NavMap(load_world(world))
    )
    nav = Navigate("nav", (5.0, 2.23), "nearest", 0.1, 0.15, 0.05, 0.5, 20.0)
    nav.setup(context=run)
    nav.corridor = Corridor(DEFAULT)  # as navigate's first command builds it
    try:
        seen_from = (1.0, 2.0)  # map frame: the guest's echo 0.6 m along 22.5 degrees
        ranges, _ = _frame(3, 0.4)
        run.obs = Observation(
            0.0, tuple(ranges), (seen_from[0] - start[0], seen_from[1] - start[1])
        )
        next(nav._planners())  # planned there (the frame taken in)
        echo = (
            seen_from[0] + 0.6 * math.cos(BEARINGS[3]),
            seen_from[1] + 0.6 * math.sin(BEARINGS[3]),
        )
        assert math.isclose(echo[1], start[1], abs_tol=0.01)  # straight ahead of the start
        run.clock.advance(1.0)
        run.obs = Observation(1.0, (INF,) * 8, (0.0, 0.0))
        path, _ = nav._plan(start, run.obs.ranges)
        assert path is not None
        # the least distance from the path to the echo: kept off by the person's disc and
        # the robot's radius, not straight through it
        from shapely.geometry import LineString, Point

        least = LineString(path).distance(Point(echo))
        assert least >= PERSON_RADIUS_M + DEFAULT.radius_m, least
    finally:
        nav.shutdown()
        run.clear_blackboard()
