"""Localisation against the map (waiterbt/nav/localise.py): each piece, and the rooms it fixes."""

from __future__ import annotations

import math
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

from waiterbt.nav.localise import APPLY_MPS, NEAR_MAX_M, MapLocaliser
from waiterbt.robot.profile import load_robot
from waiterbt.world.model import load_world
from waiterbt.world.places import NavMap

ROOT = Path(__file__).resolve().parents[2]
CORRIDOR = "room: {width: 6, height: 1.2}\nrobot: {start: [0.6, 0.6]}\n"
ROBOT = load_robot(None)


def _localiser(tmp_path: Path, world: str = CORRIDOR) -> MapLocaliser:
    (tmp_path / "room.yaml").write_text(world)
    return MapLocaliser(NavMap(load_world(tmp_path / "room.yaml")), ROBOT)


def test_the_gradient_of_a_predicted_range_points_away_from_the_wall(tmp_path):
    # at (2, 0.45) of a corridor 1.2 m wide the sensors at -67.5 and -112.5 deg face the wall
    # at y = 0: a step of the robot in +y lengthens their ranges by about 1/sin(67.5 deg)
    # (the cone's nearest ray a little less), those facing y = 1.2 shorten
    loc = _localiser(tmp_path)
    here = (2.0, 0.45)
    predicted = loc.predicted(*here)
    z, g, idx = loc.rows(here, predicted)
    assert np.allclose(z, 0.0)
    bearings = np.asarray(ROBOT.ir.bearings_deg)[idx]
    down = np.isclose(np.sin(np.radians(bearings)), -math.sin(math.radians(67.5)))
    up = np.isclose(np.sin(np.radians(bearings)), math.sin(math.radians(67.5)))
    assert down.sum() == 2 and up.sum() == 2  # the four side sensors, all smooth and in range
    assert np.all((g[down, 1] > 1.0) & (g[down, 1] < 1.1))
    assert np.all((g[up, 1] < -1.0) & (g[up, 1] > -1.1))
    assert np.allclose(g[:, 0], 0.0, atol=1e-6)  # along the corridor: nothing to see


def test_a_reading_at_an_edge_or_out_of_range_is_not_used(tmp_path):
    # by a crate's corner the prediction jumps (the cone's nearest ray switches between the
    # crate and the wall behind it): a reading there says nothing smooth about the offset;
    # beyond the IR's range there is nothing to compare
    world = "room: {width: 3, height: 3}\nrobot: {start: [0.6, 0.6]}\n" + (
        "objects:\n  - box: {name: crate, at: [2.3, 1.5], size: [0.4, 0.4]}\n"
    )
    loc = _localiser(tmp_path, world)
    sensor = ROBOT.ir.bearings_deg.index(22.5)
    edges = 0
    for y in np.arange(1.0, 1.7, 0.005):  # the crate's edges sweep through the cone
        here = (1.7, float(y))
        p = [float(loc.predicted(1.7, y + d)[sensor]) for d in (-0.01, 0.0, 0.01)]
        _, _, idx = loc.rows(here, loc.predicted(*here))
        if not all(map(math.isfinite, p)):
            continue
        if abs(p[2] - p[1]) > 0.5 or abs(p[1] - p[0]) > 0.5:  # crate, then the wall behind
            edges += 1
            assert sensor not in idx
        if not math.isfinite(p[1]) or p[1] > ROBOT.ir.max_range_m:
            assert sensor not in idx
    assert edges >= 1


def _drive(loc: MapLocaliser, scale: float, people_m: float = 0.0, frame_s: float = 0.15):
    """Drive 4 m along the corridor at 0.3 m/s (20 Hz) with odometry that reads ``scale``
    times the true distance, the IR a new frame every ``frame_s`` at the true place (noise
    1 cm), ``people_m`` nearer than the wall on the sensor at -67.5 deg. Returns the
    odometry's and the corrected belief's error (m) at the end, along y as well as x."""
    rng = np.random.default_rng(0)
    start = loc.nav_map.start
    true = np.array(start, dtype=float)
    ranges = None
    frame = -1
    for k in range(int(4.0 / 0.3 / 0.05)):
        t = k * 0.05
        true += (0.3 * 0.05 * math.cos(0.15), 0.3 * 0.05 * math.sin(0.15) * (-1) ** (k // 40))
        odom = ((true[0] - start[0]) * scale, (true[1] - start[1]) * scale)
        if math.floor(t / frame_s) != frame:  # a new frame, measured here
            frame = math.floor(t / frame_s)
            ranges = loc.predicted(*true) + rng.normal(0.0, 0.01, 8)
            if people_m:
                ranges[5] -= people_m
        loc.update(t, odom, tuple(ranges))
    belief = loc.to_map(odom, applied=False)
    return math.dist((odom[0] + start[0], odom[1] + start[1]), true), math.dist(belief, true)


def test_the_offset_follows_the_drift_from_the_walls_the_map_explains(tmp_path):
    # odometry 3 % long (a worn wheel's error is a few per cent): after 4 m it is 12 cm off;
    # the side walls put the belief back across the corridor and the end wall, once in
    # reach, along it: within 3 cm
    loc = _localiser(tmp_path, CORRIDOR.replace("width: 6", "width: 5.2"))
    odom_err, belief_err = _drive(loc, 1.03)
    assert odom_err > 0.1
    assert belief_err < 0.03
    assert loc.used > 100


def test_a_reading_much_nearer_than_the_map_is_someone_in_front_and_not_used(tmp_path):
    # a person stands in one sensor's cone, 0.2 m in front of the wall: none of its readings
    # is used, and the belief is as good as without them
    world = CORRIDOR.replace("width: 6", "width: 5.2")
    loc = _localiser(tmp_path, world)
    _, clean = _drive(loc, 1.03)
    loc2 = _localiser(tmp_path, world)
    _, with_person = _drive(loc2, 1.03, people_m=0.2)
    assert NEAR_MAX_M < 0.2  # out by either gate: 3 sigma and never that much nearer
    assert loc2.gated >= 60  # one frame in three of the person's sensor, or more
    assert with_person < 0.03 and abs(with_person - clean) < 0.01


def test_a_frame_repeated_between_measurements_is_used_once(tmp_path):
    # the Multiflex measures a frame every 0.16 s and the driver repeats it until the next:
    # a repeated frame is older than the odometry it is read with, so only its first read
    # counts
    loc = _localiser(tmp_path)
    here = (2.0, 0.45)
    frame = tuple(loc.predicted(*here))
    odom = (here[0] - 0.6, here[1] - 0.6)
    loc.cov[:2, :2] = np.eye(2) * 0.05**2  # some uncertainty, so readings count
    loc.update(0.0, odom, frame)
    for k in range(1, 4):
        loc.update(0.05 * k, odom, frame)
    assert loc.used == 0  # the first read has no earlier frame to tell it is new
    changed = tuple(r + 0.001 for r in frame)
    loc.update(0.2, odom, changed)
    used = loc.used
    assert used == len(loc.rows(here, changed)[0]) >= 4  # every sensor in range, once
    for k in range(5, 9):
        loc.update(0.05 * k, odom, changed)
    assert loc.used == used


def test_the_applied_correction_moves_smoothly(tmp_path):
    # the estimate may jump by centimetres when a wall comes into view; the correction the
    # paths are converted with moves at most APPLY_MPS, so a path is moved under the robot by
    # at most 2.5 mm a tick -- never the jump that had the guard stop the robot
    loc = _localiser(tmp_path)
    loc.state[:2] = (0.0, 0.08)
    frame = tuple(loc.predicted(0.6, 0.6 + 0.08))
    moves = []
    before = loc.applied.copy()
    for k in range(40):
        loc.update(0.05 * k, (0.0, 0.0), frame)
        moves.append(float(np.hypot(*(loc.applied - before))))
        before = loc.applied.copy()
    assert max(moves) <= APPLY_MPS * 0.05 + 1e-12
    assert loc.applied[1] == pytest.approx(0.08, abs=1e-9)  # and gets there, in 1.6 s


@pytest.mark.parametrize(
    ("seed", "kind"), [(71, "corridor"), (115, "corridor"), (152, "restaurant"), (54, "two_rooms")]
)
def test_rooms_the_drift_had_e_stopped_go_and_come_home_without_one(seed, kind):
    # generated rooms of bench/navigate_rooms.py, no guests, drift on. Before (main
    # b4f06c7): 71, 115 and 152 e-stopped once on the path (a corridor wall or a table the
    # belief put 8-17 cm farther than it was) and failed "blocked for 20 s"; 54 e-stopped
    # and got home. With the map correction: home, no e-stop
    sys.path.insert(0, str(ROOT / "bench"))
    import navigate_rooms

    import waiterbt

    with tempfile.TemporaryDirectory() as tmp:
        text, got_kind, _ = navigate_rooms.route(seed, "none", Path(tmp))
        summary = waiterbt.run_mission(waiterbt.load_mission(text), seed=seed).as_dict()
    assert got_kind == kind
    assert summary["status"] == "success"
    assert summary["estops"] == 0 and summary["collisions"] == 0
    assert math.hypot(*summary["true_final_pose"]) < 0.5


def test_the_drivers_marks_are_not_readings(tmp_path):
    # every driver (the simulator, the Multiflex, --driver ros / ros2) reports -inf for too
    # close, +inf for nothing seen and NaN for no data (waiterbt/robot/perception.py): none of
    # them is compared with the map
    loc = _localiser(tmp_path)
    here = (2.0, 0.45)
    good = loc.predicted(*here)
    _, _, all_idx = loc.rows(here, good)
    marked = good.copy()
    marked[all_idx[:3]] = (-math.inf, math.inf, math.nan)
    _, _, idx = loc.rows(here, marked)
    assert set(idx.tolist()) == set(all_idx[3:].tolist())


def test_a_drive_nobody_watched_is_not_carried_by_the_learned_scale(tmp_path):
    # evening.yaml, ballroom_random, seed 144: navigate's localiser had learned the odometry's
    # scale error as 7 % near the bar; seek_guest then drove 5.65 m (net) in 204 s without it,
    # the next navigate carried the offset on by A over that drive in one update, the
    # correction jumped 0.44 m, and the robot, believing itself 0.45 m from the bar, drove
    # into its corner (collided at 483.6 s). Now an update that long after the last one
    # carries nothing over the gap: the belief stays where the odometry and the walls put it
    loc = _localiser(tmp_path, CORRIDOR.replace("width: 6", "width: 9"))
    loc.state[2:] = (0.07, -0.04, -0.03, 0.02)  # a scale learned wrong (the truth: none)
    loc.cov[:2, :2] = np.eye(2) * 0.01**2
    rng = np.random.default_rng(1)
    for k, x in enumerate((2.0, 2.0, 2.01)):  # watched: at rest near the start
        loc.update(0.05 * k, (x - 0.6, 0.0), tuple(loc.predicted(x, 0.6) + rng.normal(0, 0.01, 8)))
    before = loc.to_map((2.01 - 0.6, 0.0))
    assert math.dist(before, (2.01, 0.6)) < 0.01
    # 200 s later, 4 m on (another node drove), true odometry (no drift)
    for k in range(3):
        frame = tuple(loc.predicted(6.0 + 0.01 * k, 0.6) + rng.normal(0, 0.01, 8))
        loc.update(200.0 + 0.05 * k, (6.0 + 0.01 * k - 0.6, 0.0), frame)
    belief = loc.to_map((6.02 - 0.6, 0.0))
    assert math.dist(belief, (6.02, 0.6)) < 0.03  # carried by A it was 0.28 m off


def _rows_in_numpy(casts, ranges, h, top):
    """MapLocaliser.rows's gating as it was written over NumPy arrays (main 57acff3)."""
    from waiterbt.nav.localise import MAX_SLOPE, SMOOTH_SLOPE

    p0, px0, px1, py0, py1 = (np.asarray(c, dtype=float) for c in casts)
    r = np.asarray(ranges, dtype=float)
    with np.errstate(invalid="ignore"):
        gx = (px0 - px1) / (2 * h)
        gy = (py0 - py1) / (2 * h)
        smooth = (np.abs((px0 - p0) - (p0 - px1)) / h <= SMOOTH_SLOPE) & (
            np.abs((py0 - p0) - (p0 - py1)) / h <= SMOOTH_SLOPE
        )
        finite = (
            np.isfinite(r)
            & np.isfinite(p0)
            & np.isfinite(gx)
            & np.isfinite(gy)
            & (p0 <= top)
            & (r <= top)
        )
    ok = finite & smooth & (np.hypot(gx, gy) <= MAX_SLOPE)
    idx = np.flatnonzero(ok)
    return r[idx] - p0[idx], np.column_stack([gx[idx], gy[idx]]), idx


def _same(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def test_the_gating_in_plain_floats_is_numpy_s_bit_for_bit():
    # the plain-float gating (waiterbt/nav/localise.py _gated) against the NumPy arrays it
    # replaced, on random casts and readings with infs, NaNs, out-of-range values, edges and
    # slopes within a few ulps of MAX_SLOPE (where NumPy's hypot decides)
    from waiterbt.nav.localise import MAX_SLOPE, STEP_M, _gated

    rng = np.random.default_rng(7)
    h, top = STEP_M, ROBOT.ir.max_range_m
    near_edge = kept = 0
    for _ in range(4000):
        p0 = rng.uniform(0.0, 1.2 * top, 8)
        angle = rng.uniform(0, 2 * np.pi, 8)
        slope = np.where(rng.random(8) < 0.5, MAX_SLOPE, rng.uniform(0, 4, 8))
        slope = slope * (1.0 + rng.integers(-4, 5, 8) * 2.0**-52)
        bend = rng.choice([0.0, 0.0, 1e-4, 5e-3], 8)
        px0 = p0 + slope * np.cos(angle) * h + bend
        px1 = p0 - slope * np.cos(angle) * h + bend
        py0 = p0 + slope * np.sin(angle) * h
        py1 = p0 - slope * np.sin(angle) * h
        casts = np.array([p0, px0, px1, py0, py1])
        special = rng.random(casts.shape) < 0.03
        casts[special] = rng.choice([np.inf, -np.inf, np.nan], special.sum())
        r = p0 + rng.normal(0.0, 0.02, 8)
        odd = rng.random(8) < 0.1
        r[odd] = rng.choice([np.inf, -np.inf, np.nan, 2.0 * top], odd.sum())
        want = _rows_in_numpy(casts, r, h, top)
        got = _gated(casts.tolist(), r.tolist(), h, top)
        assert all(_same(a, b) for a, b in zip(got, want))
        gx = (casts[1] - casts[2]) / (2 * h)
        gy = (casts[3] - casts[4]) / (2 * h)
        with np.errstate(invalid="ignore", over="ignore"):
            near_edge += int((np.abs(gx * gx + gy * gy - MAX_SLOPE**2) < 1e-11).sum())
        kept += len(want[2])
    assert near_edge > 1000 and kept > 5000  # the hypot's band and the kept rows are met


def test_rows_are_the_numpy_gating_of_five_casts_in_turn(tmp_path):
    # rows (one batched cast, the plain-float gating) against five predicted() calls on a
    # copy and the NumPy gating, along a walk through a furnished room: bit for bit
    import copy

    from waiterbt.nav.localise import STEP_M

    world = "room: {width: 4, height: 3}\nrobot: {start: [0.6, 0.6]}\n" + (
        "objects:\n  - box: {name: crate, at: [2.3, 1.5], size: [0.4, 0.4]}\n"
        "  - table: {name: t1, at: [1.2, 2.2], radius: 0.4}\n"
    )
    loc = _localiser(tmp_path, world)
    ref, truth = copy.deepcopy(loc), copy.deepcopy(loc)
    rng = np.random.default_rng(3)
    x, y, h = 0.6, 0.6, STEP_M
    used = 0
    for _ in range(500):
        x = float(np.clip(x + rng.normal(0, 0.05), 0.4, 3.6))
        y = float(np.clip(y + rng.normal(0, 0.05), 0.4, 2.6))
        readings = truth.predicted(x, y) + rng.normal(0.0, 0.01, 8)
        points = ((x, y), (x + h, y), (x - h, y), (x, y + h), (x, y - h))
        casts = [ref.predicted(*p) for p in points]
        want = _rows_in_numpy(casts, readings, h, ref.max_range_m)
        got = loc.rows((x, y), readings)
        assert all(_same(a, b) for a, b in zip(got, want)), (x, y)
        used += len(got[2])
    assert used > 1000
