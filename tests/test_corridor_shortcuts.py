"""The guard's hot path made cheaper without changing an answer (docs/benchmarks.md, "Issue
27, tenth round"): ``Corridor.along_path`` keeps a frame's echo points and passes over a
sensor whose points cannot touch the path; ``unexplained_mask`` reads the map's distance per
cell. Each is held to the plain definition on random and on borderline inputs, and to doing
less work than measuring every time."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
import shapely

from waiterbt.nav import people
from waiterbt.nav.people import unexplained_mask
from waiterbt.robot.corridor import Corridor, _near_polyline
from waiterbt.robot.profile import DEFAULT

INF = math.inf


def plain_along_path(c: Corridor, ranges, path, margin, expected, expected_m, spread):
    """The definition: every echo point (each cone's edges and centre, the wedges too when
    spread, -inf at the sensor and at the minimum range) not within ``expected_m`` of
    ``expected`` counts on the first leg whose swept disc it lies in (ahead of the centre on
    the first leg); the least path length at which the disc's front reaches one, and its
    sensor (the first in order at that length)."""
    legs, s = [], 0.0
    for (ax, ay), (bx, by) in zip(path, path[1:]):
        n = math.hypot(bx - ax, by - ay)
        if n >= 1e-9:
            legs.append((ax, ay, (bx - ax) / n, (by - ay) / n, n, s))
            s += n
    if not legs:
        return INF, None
    hw = c.radius_m + margin
    found = []
    facing = blind = 0
    for i, ((sx, sy, cone), r) in enumerate(zip(c.sensors, ranges)):
        if sx * legs[0][2] + sy * legs[0][3] > 0.0:
            facing += 1
            blind += r != r
        if r != r or r == INF:
            continue
        wide = spread is True or (spread not in (None, False) and spread[i])
        rays = c.wide[i] if wide else cone
        for rr in (0.0, c.min_range_m) if r == -INF else (max(r, 0.0),):
            for dx, dy in rays:
                px, py = sx + rr * dx, sy + rr * dy
                if expected and _near_polyline(px, py, expected, expected_m):
                    continue
                for k, (ax, ay, ux, uy, n, s0) in enumerate(legs):
                    along = (px - ax) * ux + (py - ay) * uy
                    lateral = (px - ax) * uy - (py - ay) * ux
                    if abs(lateral) >= hw or (k == 0 and along <= 0.0):
                        continue
                    half = math.sqrt(hw * hw - lateral * lateral)
                    if along + half <= 0.0 or along - half > n:
                        continue
                    found.append((s0 + max(along - half, 0.0), i))
                    break
    if facing and blind == facing:
        return math.nan, None
    if not found:
        return INF, None
    least = min(d for d, _ in found)
    return max(least, 0.0), next(i for d, i in found if d == least)


def random_call(rng: random.Random):
    ranges = [
        rng.choice([INF, math.nan, -INF, rng.uniform(0.0, 1.2), rng.uniform(0.0, 0.3)])
        for _ in range(8)
    ]
    path = [(0.0, 0.0)]
    for _ in range(rng.randint(1, 5)):
        step = rng.choice([rng.uniform(-1.0, 1.0), 0.0])
        path.append((path[-1][0] + step, path[-1][1] + rng.uniform(-1.0, 1.0)))
    expected = ()
    if rng.random() < 0.3:
        x, y, w = rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(0.1, 0.6)
        expected = ((x, y), (x + w, y), (x + w, y + w), (x, y + w))
    spread = rng.choice([None, True, False, [rng.random() < 0.5 for _ in range(8)]])
    margin = rng.choice([0.0, 0.05, 0.1])
    return ranges, path, margin, expected, rng.uniform(0.0, 0.2), spread


def same(a, b) -> bool:
    return a[1] == b[1] and (a[0] == b[0] or (math.isnan(a[0]) and math.isnan(b[0])))


def test_along_path_is_the_definition_on_random_frames_one_corridor_throughout():
    rng = random.Random(27)
    c = Corridor(DEFAULT)  # one corridor for every call: its kept points must never go stale
    for _ in range(3000):
        call = random_call(rng)
        assert same(c.along_path(*call), plain_along_path(c, *call)), call


def test_along_path_counts_an_echo_just_inside_the_swept_disc_and_not_one_just_outside():
    # sensor 3 (22.5 degrees) reads r; the straight path along +x of 1 m: an echo point at
    # lateral hw - 1e-9 is in the corridor, at hw + 1e-9 not (the bounding-disc test passes
    # over a sensor only with a margin far above such rounding)
    c = Corridor(DEFAULT)
    hw = DEFAULT.radius_m + 0.05
    sx, sy, cone = c.sensors[3]
    for _dx, dy in cone:
        for off in (-1e-9, 1e-9):
            # the reading that puts this ray's point at lateral hw + off
            r = (hw + off - sy) / dy if dy > 0 else None
            if r is None or r <= 0.0:
                continue
            ranges = [INF] * 8
            ranges[3] = r
            for path in ([(0.0, 0.0), (1.0, 0.0)], [(0.0, 0.0), (0.3, 0.0), (1.0, 0.05)]):
                got = c.along_path(ranges, path, 0.05)
                assert same(got, plain_along_path(c, ranges, path, 0.05, (), 0.0, None))


def test_along_path_works_out_a_frames_echo_points_once():
    c = Corridor(DEFAULT)
    lists = []
    points = c._points

    def kept(i, r, wide):
        lists.append(points(i, r, wide))
        return lists[-1]

    c._points = kept  # type: ignore[method-assign]
    ranges = [0.4, INF, 0.6, 0.2, 0.1, INF, -INF, 0.9]
    path = [(0.0, 0.0), (1.0, 0.2), (1.2, -0.8)]
    first = c.along_path(ranges, path)
    built = [id(p) for p in lists]
    assert built  # some sensor's points were needed
    assert c.along_path(ranges, path) == first
    # the same frame again: the points kept, no list built anew
    assert [id(p) for p in lists[len(built) :]] == built


def test_a_sensor_passed_over_has_no_point_in_the_corridor():
    # every sensor's disc (axes) holds its points: a point farther from the disc's centre
    # than its radius would let along_path pass over a sensor with a point on the path
    c = Corridor(DEFAULT)
    for i, (sx, sy, cone) in enumerate(c.sensors):
        ex, ey, narrow, wide = c.axes[i]
        for r in (0.0, 0.05, 0.3, 1.2, -INF):
            for rays, stray in ((cone, narrow), (c.wide[i], wide)):
                rc = 0.5 * c.min_range_m if r == -INF else r
                rho = c.min_range_m * (stray + 0.5) if r == -INF else r * stray
                for px, py in c._points(i, r, rays is c.wide[i]):
                    assert math.hypot(px - (sx + rc * ex), py - (sy + rc * ey)) <= rho + 1e-12


# --- the people filter: the map's distance per cell ----------------------------------------
WALLS = shapely.union_all(
    [shapely.LineString([(0, 0), (6, 0), (6, 4), (0, 4), (0, 0)]), shapely.box(2, 1.5, 3, 2.5)]
)
shapely.prepare(WALLS)
BEARINGS = np.radians(np.asarray(DEFAULT.ir.bearings_deg, dtype=float))


def plain_mask(here, ranges, explained_m):
    out = np.zeros(len(ranges), dtype=bool)
    for i, r in enumerate(ranges):
        if math.isfinite(r):
            reach = DEFAULT.radius_m + r
            x = here[0] + reach * np.cos(BEARINGS)[i]
            y = here[1] + reach * np.sin(BEARINGS)[i]
            out[i] = shapely.distance(WALLS, shapely.Point(x, y)) > explained_m
    return out


@pytest.mark.parametrize("explained_m", [0.3, 0.1, 0.05])
def test_the_mask_is_the_maps_distance_on_random_frames(explained_m):
    rng = np.random.default_rng(10)
    for _ in range(1500):
        here = (float(rng.uniform(0.3, 5.7)), float(rng.uniform(0.3, 3.7)))
        ranges = [float(rng.choice([INF, math.nan, -INF, rng.uniform(0.0, 1.2)])) for _ in range(8)]
        mask = unexplained_mask(WALLS, here, ranges, BEARINGS, DEFAULT.radius_m, explained_m)
        assert mask.dtype == bool
        assert np.array_equal(mask, plain_mask(here, ranges, explained_m)), (here, ranges)


def test_an_echo_a_hair_either_side_of_explained_is_told_apart():
    # sensor 3 (22.5 degrees) of a robot at y = 2: its echo's distance to the right wall
    # (x = 6) a nanometre above and below explained_m
    explained_m = 0.3
    b = float(BEARINGS[3])
    for off in (-1e-9, 1e-9):
        here = (6.0 - explained_m - off - (DEFAULT.radius_m + 0.5) * math.cos(b), 0.6)
        ranges = [INF] * 8
        ranges[3] = 0.5
        mask = unexplained_mask(WALLS, here, ranges, BEARINGS, DEFAULT.radius_m, explained_m)
        assert mask[3] == plain_mask(here, ranges, explained_m)[3]
        assert mask[3] == (off > 0)


def test_the_map_is_measured_once_a_cell(monkeypatch):
    calls = []
    distance = shapely.distance

    def counted(a, b, *args, **kwargs):
        calls.append(np.size(b))
        return distance(a, b, *args, **kwargs)

    monkeypatch.setattr(people.shapely, "distance", counted)
    ranges = [0.3, INF, 0.5, 0.2, INF, INF, 0.4, 0.9]
    here = (1.0, 1.0)
    # the five echoes lie 0.06 to 0.71 m from the walls: none within a cell of 0.2 m
    first = unexplained_mask(WALLS, here, ranges, BEARINGS, DEFAULT.radius_m, 0.2)
    assert first.tolist() == [True, False, True, True, False, False, True, False]
    measured = len(calls)
    again = unexplained_mask(WALLS, here, ranges, BEARINGS, DEFAULT.radius_m, 0.2)
    assert np.array_equal(first, again)
    assert measured > 0 and len(calls) == measured  # the same cells: nothing measured again
