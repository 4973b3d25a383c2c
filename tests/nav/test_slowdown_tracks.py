"""The speed cap remembers the people it saw and follows walkers (waiterbt/robot/tracks.py,
docs/navigation.md#the-guards-blind-spots): replays of IR frames through ``path_cap``."""

from __future__ import annotations

import math

from waiterbt import testing
from waiterbt.motion.limits import Limits
from waiterbt.nav.slowdown import path_cap
from waiterbt.robot.corridor import ClearRule, SweptPath
from waiterbt.robot.perception import Observation
from waiterbt.robot.profile import DEFAULT

INF = math.inf
#: a straight path along +x from the start
PATH = SweptPath(((0.0, 0.0), (3.0, 0.0)))


def _context():
    run = testing.mission_context(limits=Limits(0.3, 0.3, 0.5))
    run.guard.provide(ClearRule(DEFAULT, 0.3))
    return run


def _frame(run, t: float, pose: tuple[float, float], ranges: tuple[float, ...], people):
    """Feed one IR frame (taken at ``pose``) and return the cap the leaf would get: the people
    ranges only, as navigate and seek_guest hand them in."""
    run.clock.now = lambda: t  # type: ignore[method-assign]
    run.obs = Observation(t, ranges, pose, (0.25, 0.0))
    mine = tuple(r if i in people else INF for i, r in enumerate(ranges))
    return path_cap(run, PATH, mine)


def _only(i: int, r: float) -> tuple[float, ...]:
    return tuple(r if k == i else INF for k in range(8))


def test_someone_who_falls_into_a_gap_between_two_cones_still_slows_the_robot():
    run = _context()
    # sensor 3 (22.5 deg) sees a guest 0.5 m off, the edge of its cone in the swept path
    assert _frame(run, 0.0, (0.0, 0.0), _only(3, 0.5), {3}) < 0.3
    # 0.2 m on, the guest lies 36 deg off sensor 3's axis: in the gap, no cone sees them.
    # Before, nothing seen was nothing on the path: no cap (inf) -- the guest was next seen
    # inside the guard's range, an e-stop. Now the remembered echo stops the robot gently
    assert _frame(run, 0.8, (0.2, 0.0), (INF,) * 8, set()) == 0.0


def test_a_cone_that_sees_through_a_remembered_echo_forgets_it():
    run = _context()
    assert _frame(run, 0.0, (0.0, 0.0), _only(3, 0.5), {3}) < 0.3
    # a second guest, seen by sensor 4 (-22.5 deg), falls into the gap too ...
    assert _frame(run, 0.16, (0.0, 0.0), _only(4, 0.5), {4}) < 0.3
    assert _frame(run, 0.8, (0.2, 0.0), (INF,) * 8, set()) == 0.0
    # ... and sensor 3 comes to look straight at where the first was and reads nothing
    # there, sensor 4 nothing either: both are gone, and no memory holds the robot
    run = _context()
    _frame(run, 0.0, (0.0, 0.0), _only(3, 0.5), {3})
    assert _frame(run, 0.16, (0.02, 0.0), (INF,) * 8, set()) == INF


def test_a_memory_lasts_only_a_moment():
    run = _context()
    _frame(run, 0.0, (0.0, 0.0), _only(3, 0.5), {3})
    assert _frame(run, 0.8, (0.2, 0.0), (INF,) * 8, set()) == 0.0
    assert _frame(run, 2.0, (0.2, 0.0), (INF,) * 8, set()) == INF


def test_a_walker_closing_on_the_path_from_the_side_slows_the_robot_before_they_are_in_it():
    run = _context()
    # sensor 2 (67.5 deg, front left) reads a walker closing along its axis at about 0.9 m/s;
    # every echo of theirs lies beside the swept path (no cap from where they are: before,
    # inf on every frame); the walk ahead crosses it within a second
    caps = [
        _frame(run, t, (0.0, 0.0), _only(2, r), {2})
        for t, r in ((0.0, 0.9), (0.16, 0.75), (0.32, 0.6))
    ]
    assert caps[:2] == [INF, INF]
    assert caps[2] == 0.0
    # a guest standing there (the same echo, frame after frame) does not
    run = _context()
    caps = [_frame(run, t, (0.0, 0.0), _only(2, 0.6), {2}) for t in (0.0, 0.16, 0.32)]
    assert caps == [INF, INF, INF]
