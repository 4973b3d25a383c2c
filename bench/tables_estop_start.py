"""Emergency stops at every moment of a leg's start and stop, at a mission's limits, with its
robot's glass and motor lag (docs/benchmarks.md, "Table service";
docs/motion.md#glass-aware-emergency-stops):

    python bench/tables_estop_start.py MISSION.yaml [...] [--limits SPEED,ACCEL,JERK ...]

From rest the engine is told to drive at the mission's top speed (``velocity``); at each
control tick of the first 6 s (the start, the cruise and the liquid still ringing from the
start) it is told to stop (``emergency``), and the simulator's base and the tray's glass are
run until 3 s after the command is at rest. The same for a smooth stop from the top speed cut
short by an emergency stop at each tick of its first 4 s. Printed per mission: the worst peak
rise over the freeboard of all those e-stops (a delivered glass must stay within
``deliver``'s ``slosh_margin``, 0.5), the peak of the start and the stop without one, and how
long a 2 m rest-to-rest leg takes at the limits (``waiterbt.nodes.tables.travel_time_s``).
``--limits`` tries other limits with the first mission's emergency limits, robot and tick.
"""

from __future__ import annotations

import argparse
from typing import NamedTuple

from waiterbt.mission.loader import load_mission
from waiterbt.motion.engine import MotionEngine, MotionState
from waiterbt.motion.limits import Limits
from waiterbt.motion.slosh import Glass
from waiterbt.nodes.tables import travel_time_s
from waiterbt.robot.profile import RobotProfile, load_robot
from waiterbt.sim.base import OmniBase

START_S = 6.0  # e-stop moments after the start
STOP_S = 4.0  # e-stop moments into a smooth stop
AFTER_S = 3.0  # run on after the command is at rest


class Case(NamedTuple):
    limits: Limits
    emergency: Limits
    robot: RobotProfile
    dt: float


def case_of(path: str) -> Case:
    mission = load_mission(path)
    robot = load_robot(mission.robot_path)
    return Case(mission.limits, mission.emergency, robot, 1.0 / mission.tick_hz)


def peak(case: Case, estop_at: int | None, from_cruise: bool) -> float:
    """Peak rise / freeboard: a start from rest (``from_cruise``: a smooth stop from the top
    speed, the liquid still), e-stopped at tick ``estop_at`` (None: never), run to rest."""
    glass = Glass.from_config(case.robot.glass)
    lag = case.robot.wheels.motor_lag_s
    base = OmniBase(case.robot.wheels, lag, glass)
    engine = MotionEngine(case.limits, case.emergency, glass=glass, lag_s=lag)
    top, dt = case.limits.speed, case.dt
    state = MotionState()
    engine.velocity(top, 0.0)
    if from_cruise:
        base.command(top, 0.0)
        base.x[1, 0] = top
        if engine.observer is not None:  # the engine's model of the glass knows it too
            engine.observer.x[:, 0] = (top, 0.0, 0.0)
        state = engine.step(MotionState(velocity=(top, 0.0)), dt).state
        engine.stop("smooth")
    high, still, tick = 0.0, 0, 0
    while still < round(AFTER_S / dt) and tick < round(60.0 / dt):
        if tick == estop_at:
            engine.stop("emergency")
        state = engine.step(state, dt).state
        base.command(*state.velocity)
        high = max(high, base.advance(dt))
        tick += 1
        done = state.velocity == (0.0, 0.0) or (estop_at is None and tick * dt > 2 * START_S)
        still = still + 1 if done else 0
    return high / glass.freeboard_m


def worst(case: Case) -> tuple[float, float, float]:
    """(worst e-stop peak, the start's and stop's own peak, a 2 m leg's s) for ``case``."""
    starts = (peak(case, k, False) for k in range(round(START_S / case.dt)))
    stops = (peak(case, k, True) for k in range(round(STOP_S / case.dt)))
    own = max(peak(case, None, False), peak(case, None, True))
    lim = case.limits
    return max(*starts, *stops), own, travel_time_s(2.0, lim.speed, lim.accel, lim.jerk)


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    parser.add_argument("missions", nargs="+", metavar="MISSION.yaml")
    parser.add_argument("--limits", nargs="*", default=[], help="SPEED,ACCEL,JERK to try")
    args = parser.parse_args()
    cases = [(m, case_of(m)) for m in args.missions]
    first = cases[0][1]
    for text in args.limits:
        v, a, j = (float(x) for x in text.split(","))
        case = Case(Limits(v, a, j), first.emergency, first.robot, first.dt)
        cases.append((f"limits {text}", case))
    print("| mission (speed, accel, jerk) | worst e-stop peak / freeboard | start, stop | 2 m |")
    print("|---|---|---|---|")
    for name, case in cases:
        e, own, leg = worst(case)
        lim = case.limits
        print(
            f"| {name} ({lim.speed:g} m/s, {lim.accel:g} m/s², {lim.jerk:g} m/s³)"
            f" | {e:.3f} | {own:.3f} | {leg:.2f} s |"
        )


if __name__ == "__main__":
    main()
