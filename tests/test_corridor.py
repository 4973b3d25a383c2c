"""The swept-corridor clearance the e-stop guard uses, on hand-made readings; the keep-out
boxes' closed form against fine sampling and against GEOS (shapely) distances."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point
from shapely.geometry import box as rectangle

from waiterbt.robot.corridor import Corridor, box_clearance
from waiterbt.robot.profile import DEFAULT

INF = math.inf


def corridor() -> Corridor:
    return Corridor(DEFAULT)


def test_nothing_seen_is_free_and_standing_still_is_free():
    c = corridor()
    assert c.clearance([INF] * 8, 0.1, 0.0) == INF
    assert c.clearance([0.1] * 8, 0.0, 0.0) == INF


def test_a_wall_ahead_gives_about_the_gap():
    # a wall 0.3 m in front of the robot's front (x = 0.55): sensor 3's nearest cone edge
    # (14 degrees) from its rim position reads about 0.33 m
    sensor = (0.25 * math.cos(math.radians(22.5)), 0.25 * math.sin(math.radians(22.5)))
    r = (0.55 - sensor[0]) / math.cos(math.radians(14.0))
    ranges = [INF, INF, INF, r, r, INF, INF, INF]
    assert c_gap(ranges) == pytest.approx(0.3, abs=0.04)


def c_gap(ranges) -> float:
    return corridor().clearance(ranges, 0.1, 0.0, margin_m=0.05)


def test_an_obstacle_at_the_edge_of_the_path_seen_only_from_the_side_counts():
    # sensor 2 (67.5 deg, front-left) sees something very close: a guest at the front-left
    # edge of the path, which the two sensors nearest the heading (3 and 4) do not see
    for close in (0.05, -INF):
        assert c_gap([INF, INF, close, INF, INF, INF, INF, INF]) < 0.3
    # farther out, the side sensor's echo lies beside the path
    assert c_gap([INF, INF, 0.2, INF, INF, INF, INF, INF]) == INF


def test_things_beside_or_behind_the_path_do_not_count():
    # hallway side walls: the side sensors read 0.53 m, outside the corridor
    ranges = [0.1, 0.53, 0.53, INF, INF, 0.53, 0.53, 0.1]
    assert c_gap(ranges) == INF


def test_too_close_counts_as_touching_and_no_data_is_not_free():
    assert c_gap([INF, INF, INF, -INF, INF, INF, INF, INF]) == pytest.approx(0.0, abs=0.06)
    facing_blind = [INF, INF, math.nan, math.nan, math.nan, math.nan, INF, INF]
    assert math.isnan(c_gap(facing_blind))
    one_blind = [INF, INF, INF, math.nan, INF, INF, INF, INF]
    assert c_gap(one_blind) == INF


def test_keep_out_boxes():
    box = (1.0, -0.5, 1.5, 0.5)
    # driving at it: the front (0.25) reaches the box face (1.0) after 0.75 m, less margin
    assert box_clearance(box, (0.0, 0.0), 0.1, 0.0, 0.25, 0.05) == pytest.approx(0.7, abs=1e-12)
    # beside it or away from it: free
    assert box_clearance(box, (0.0, 1.0), 0.1, 0.0, 0.25, 0.05) == INF
    assert box_clearance(box, (0.0, 0.0), -0.1, 0.0, 0.25, 0.05) == INF
    assert box_clearance(box, (0.0, 0.0), 0.0, 0.0, 0.25, 0.05) == INF
    # inside the box, or touching it already: no way forward
    assert box_clearance(box, (1.3, 0.0), 0.1, 0.0, 0.25, 0.05) == 0.0
    # overlapping it only behind the centre (or up to it), driving out: free, as an echo
    # behind is
    assert box_clearance(box, (1.6, 0.0), 0.1, 0.0, 0.25, 0.05) == INF
    assert box_clearance(box, (1.5, 0.0), 0.1, 0.0, 0.25, 0.05) == INF
    # at 45 degrees towards the corner (1.0, 0.5) from (0, 1.5): the disc touches the corner
    d = math.sqrt(2.0) - 0.3
    assert box_clearance(box, (0.0, 1.5), 0.1, -0.1, 0.25, 0.05) == pytest.approx(d, abs=1e-12)


def _sampled(box, pose, ux, uy, half_width, spacing_m=1e-3):
    """The clearance to points every ``spacing_m`` along the box's edges (the definition the
    closed form must agree with)."""
    x0, y0, x1, y1 = box
    corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
    parts = []
    for (ax, ay), (bx, by) in zip(corners, corners[1:]):
        s = np.linspace(0.0, 1.0, max(int(math.hypot(bx - ax, by - ay) / spacing_m), 1) + 1)
        parts.append(np.column_stack([ax + s * (bx - ax), ay + s * (by - ay)]))
    p = np.concatenate(parts) - np.array(pose)
    along = p[:, 0] * ux + p[:, 1] * uy
    lateral = np.abs(p[:, 0] * uy - p[:, 1] * ux)
    ahead = (along > 0.0) & (lateral < half_width)
    if not ahead.any():
        return INF
    return max(float((along[ahead] - np.sqrt(half_width**2 - lateral[ahead] ** 2)).min()), 0.0)


coordinate = st.floats(-2.0, 2.0)


@settings(max_examples=300, derandomize=True, deadline=None, database=None)
@given(
    corners=st.tuples(coordinate, coordinate, coordinate, coordinate),
    pose=st.tuples(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0)),
    heading=st.floats(0.0, 2 * math.pi),
)
def test_keep_out_clearance_is_the_swept_discs_contact_with_the_edges(corners, pose, heading):
    x0, x1 = sorted(corners[:2])
    y0, y1 = sorted(corners[2:])
    box = (x0, y0, x1 + 0.01, y1 + 0.01)
    ux, uy = math.cos(heading), math.sin(heading)
    exact = box_clearance(box, pose, ux, uy, 0.25, 0.05)
    sampled = _sampled(box, pose, ux, uy, 0.3)
    if exact == INF or sampled == INF:
        # a corridor that only grazes the outline can miss every sample
        assert exact != INF or sampled == INF
        return
    # the samples are 1 mm apart: the closed form is at most a sample's worth nearer
    assert sampled - 1e-3 <= exact <= sampled + 1e-9


def _first_contact(box, pose, ux, uy, half_width):
    """Where a disc of ``half_width`` moved from ``pose`` along (ux, uy) first touches the box,
    by GEOS (shapely) distances: the path's distance to the box falls with its length, so the
    length at which it reaches ``half_width`` is found by bisection. Valid when the disc at
    ``pose`` is clear of the box (nothing behind its centre can be touched then)."""
    solid = rectangle(*box)

    def path(t: float) -> LineString:
        return LineString([pose, (pose[0] + t * ux, pose[1] + t * uy)])

    far = math.dist(pose, (box[0], box[1])) + math.dist((box[0], box[1]), (box[2], box[3]))
    if path(far).distance(solid) >= half_width:
        return INF
    near = 0.0
    for _ in range(80):
        mid = 0.5 * (near + far)
        near, far = (near, mid) if path(mid).distance(solid) < half_width else (mid, far)
    return far


@settings(max_examples=300, derandomize=True, deadline=None, database=None)
@given(
    corners=st.tuples(coordinate, coordinate, coordinate, coordinate),
    pose=st.tuples(st.floats(-3.0, 3.0), st.floats(-3.0, 3.0)),
    aim=st.tuples(st.floats(0.0, 1.0), st.floats(0.0, 1.0)),
    off=st.floats(-1.2, 1.2),
)
def test_keep_out_clearance_is_where_shapely_says_the_disc_first_touches_the_box(
    corners, pose, aim, off
):
    # aimed at a point of the box (off radians aside, so some miss it): most cases have a
    # finite clearance, which a uniform heading seldom gives
    x0, x1 = sorted(corners[:2])
    y0, y1 = sorted(corners[2:])
    box = (x0, y0, x1 + 0.01, y1 + 0.01)
    assume(rectangle(*box).distance(Point(pose)) > 0.3 + 1e-6)  # the disc starts clear
    target = (box[0] + aim[0] * (box[2] - box[0]), box[1] + aim[1] * (box[3] - box[1]))
    heading = math.atan2(target[1] - pose[1], target[0] - pose[0]) + off
    ux, uy = math.cos(heading), math.sin(heading)
    exact = box_clearance(box, pose, ux, uy, 0.25, 0.05)
    reference = _first_contact(box, pose, ux, uy, 0.3)
    if reference == INF:
        assert exact == INF
    else:
        assert exact == pytest.approx(reference, abs=1e-9)


def test_keep_out_clearance_does_not_grow_with_the_box():
    # a box 5e7 m long (the samples every 2 cm it once took would be 24 GB) costs nothing
    huge = (1.0, -2.5e7, 1.5, 2.5e7)
    assert box_clearance(huge, (0.0, 0.0), 0.1, 0.0, 0.25, 0.05) == pytest.approx(0.7)
    assert box_clearance(huge, (0.0, 0.0), 0.0, 0.1, 0.25, 0.05) == INF
