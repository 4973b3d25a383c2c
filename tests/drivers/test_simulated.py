"""Drivers by capability (waiterbt/drivers/simulated.py): what a run does follows the
interface a driver implements -- SimulatedTime, SimulatedDriver -- never its name."""

from __future__ import annotations

import math

import pytest

import waiterbt
from waiterbt import testing
from waiterbt.drivers.base import Driver
from waiterbt.drivers.simulated import SimulatedDriver, SimulatedTime, Truth, time_is_simulated
from waiterbt.runtime.runner import Run, RunOptions
from waiterbt.world.events import Collision, Offer, Serve

FOR_EVER = "mission: for ever\ntree:\n  repeat: {child: {wait: {seconds: 1}}}\n"


def test_a_never_ending_mission_on_the_fixed_driver_stops_at_the_one_hour_cap():
    s = waiterbt.run_mission(FOR_EVER, driver=testing.FixedDriver())
    assert (s.status, s.exit_code) == ("completed", 0)  # docs/outcomes.md: the cap completes
    assert s.sim_time_s == 3600.0 and s.ticks == 72000
    assert "default cap of 3600 s" in s.data["end"]["reason"]


def test_the_test_drivers_declare_simulated_time_and_no_ground_truth():
    for cls in (testing.FixedDriver, testing.ScriptedDriver):
        assert time_is_simulated(cls) and time_is_simulated(cls())
        assert not issubclass(cls, SimulatedDriver)
    s = testing.run_to_completion("mission: w\ntree: {wait: {seconds: 1}}\n")
    assert s.true_final_pose is None and s.true_distance_m is None
    assert set(s.extra) == {"longest_stall_s", "estops_in_place", "end"}  # no serving figures


def test_a_driver_named_sim_that_drives_something_real_gets_no_cap_and_no_truth():
    class NamedSim(testing.StillRobot):
        name = "sim"  # the simulator's name, but not its capability

    s = waiterbt.run_mission(
        "mission: w\ntree: {wait: {seconds: 10}}\n", driver=NamedSim(), duration=0.2
    )
    assert s.driver == "sim" and s.tick_jitter_s is not None  # ticked on the wall clock
    assert s.true_final_pose is None and s.slosh_peak_ratio is None
    run = _run(FOR_EVER, NamedSim())
    assert not run.capped and run.duration_s is None


class World1D(SimulatedDriver):
    """A simulated world of its own: the robot rolls along x; a wall at ``wall_x``; it
    answers serves with an offer to one guest and counts restocks."""

    name = "line"

    def __init__(self, wall_x: float = math.inf):
        self.t = self.x = self.vx = 0.0
        self.wall_x = wall_x
        self.events: list = []
        self.requests: list = []
        self.touched = False

    @classmethod
    def open(cls, robot, world, seed):
        return cls()

    def read(self):
        return waiterbt.Observation(self.t, testing.CLEAR, (self.x, 0.0), (self.vx, 0.0))

    def command(self, vx, vy):
        self.vx = vx

    def notice(self, requests):
        self.requests += list(requests)
        self.events += [Offer(1) for r in requests if isinstance(r, Serve)]

    def advance(self, dt_s):
        self.events = []
        self.x = min(self.x + self.vx * dt_s, self.wall_x)
        if self.x >= self.wall_x and not self.touched:
            self.touched = True
            self.events.append(Collision())
        self.t += dt_s

    def truth(self):
        return Truth(
            self.x + 1.0, 2.0, 0.25, 0.5, False, int(self.touched), self.x, list(self.events),
            {"requests": len(self.requests)},
        )  # fmt: skip

    def close(self):
        self.vx = 0.0


def test_a_simulated_driver_of_its_own_gets_the_truth_the_cap_and_the_requests():
    mission = "mission: s\ntree: {sequence: [{serve: {seconds: 0.5}}, {wait: {seconds: 1}}]}\n"
    driver = World1D()
    s = waiterbt.run_mission(mission, driver=driver, duration=5)
    assert [type(r) for r in driver.requests] == [Serve]  # typed, not strings to parse
    assert s.extra["requests"] == 1 and s.true_final_pose == (1.0, 2.0)
    assert (s.slosh_peak_ratio, s.true_distance_m, s.tick_jitter_s) == (0.5, 0.0, None)
    assert s.status == "success" and s.ticks > 30
    assert _run(FOR_EVER, World1D()).capped and issubclass(World1D, SimulatedTime)


def _run(mission, driver):
    return Run(waiterbt.load_mission(mission), RunOptions(), driver)


def test_a_collision_in_a_simulated_driver_of_its_own_ends_the_run_collided(tmp_path):
    trace = tmp_path / "t.csv"
    s = waiterbt.run_mission(
        "mission: c\ntree: {move: {to: [1.0, 0.0]}}\n", driver=World1D(wall_x=0.2), trace=trace
    )
    assert (s.status, s.collisions) == ("collided", 1)
    lines = trace.read_text().splitlines()
    assert lines[0].endswith(",true_x,true_y,slosh_ratio")
    assert sum(line.split(",")[15] == "collision" for line in lines[1:]) == 1


@pytest.mark.parametrize("member", ["truth", "guests", "guests_present", "notice", "simulated"])
def test_the_driver_base_keeps_only_what_every_robot_has(member):
    assert not hasattr(Driver, member)


class BumpOnStep(World1D):
    """World1D whose robot, standing still, is bumped during step ``step`` (1 = the first
    ``advance``): the truth of the next tick says so."""

    def __init__(self, step: int):
        super().__init__()
        self.step, self.steps = step, 0

    def advance(self, dt_s):
        super().advance(dt_s)
        self.steps += 1
        if self.steps == self.step:
            self.touched = True
            self.events.append(Collision())


def test_a_collision_told_on_the_tick_the_tree_ends_is_the_outcome_not_a_success():
    wait = "mission: w\ntree: {wait: {seconds: 1}}\n"  # 21 ticks at 20 Hz: the last at 1 s
    assert waiterbt.run_mission(wait, driver=World1D()).ticks == 21
    # step 20 ends at 1 s: its collision is in the truth of the tick the wait succeeds on
    s = waiterbt.run_mission(wait, driver=BumpOnStep(20))
    assert (s.status, s.exit_code, s.collisions) == ("collided", 4, 1)
    assert waiterbt.run_mission(wait, driver=BumpOnStep(19)).status == "collided"


def test_the_runner_ticks_a_driver_of_something_real_on_the_wall_clock_as_fast_as_life():
    # RunOptions as a script might write them: neither realtime nor life's speed
    options = RunOptions(duration_s=0.2, speed=10.0)
    run = Run(waiterbt.load_mission(FOR_EVER), options, testing.StillRobot())
    result = run.execute()
    assert run.realtime and run.wall_dt == run.dt  # paced, at one mission second a second
    assert len(result.jitter_s) == result.summary["ticks"] == 4
    fast = Run(waiterbt.load_mission(FOR_EVER), options, testing.FixedDriver())
    assert not fast.realtime and fast.wall_dt == fast.dt / 10  # simulated time: as asked
