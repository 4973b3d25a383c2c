import math

import numpy as np
import pytest

from tests.conftest import scattered_room
from waiterbt.robot.profile import DEFAULT, IRConfig
from waiterbt.world.geometry import build_scene
from waiterbt.world.model import Box, Table, Wall, World
from waiterbt.world.raycast import IRArray, disc_gap, ray_circles, ray_segments, sweep_disc

NO_GUESTS = (np.zeros((0, 2)), np.zeros(0))
QUIET = IRConfig(noise_sigma_m=0.0, dropout_prob=0.0)


def ranges(world: World, x: float = 0.0, y: float = 0.0, ir: IRConfig = QUIET, rays: int = 5):
    array = IRArray(ir, DEFAULT.radius_m, build_scene(world), rays=rays)
    return array.true_ranges(x, y, *NO_GUESTS)


def test_ray_segments_known_distances():
    o = np.array([[0.0, 0.0], [0.0, 0.0]])
    d = np.array([[1.0, 0.0], [0.0, 1.0]])
    t = ray_segments(o, d, np.array([[2.0, -1.0]]), np.array([[2.0, 1.0]]))
    assert t[0, 0] == pytest.approx(2.0)
    assert t[1, 0] == math.inf


def test_ray_circles_known_distances():
    o = np.array([[0.0, 0.0], [0.0, 0.0]])
    d = np.array([[1.0, 0.0], [-1.0, 0.0]])
    t = ray_circles(o, d, np.array([[3.0, 0.0]]), np.array([0.5]))
    assert t[0, 0] == pytest.approx(2.5)
    assert t[1, 0] == math.inf


def test_wall_one_metre_ahead_of_the_front_sensors():
    # a wall across x = 1.0 + the sensor's x; with one ray per sensor the reading is exact
    r = DEFAULT.radius_m
    sensor_x = r * math.cos(math.radians(22.5))
    across = sensor_x + 1.0 * math.cos(math.radians(22.5))
    wall = Wall((across, -5.0), (across, 5.0))
    got = ranges(World(objects=(wall,)), rays=1)
    assert got[3] == pytest.approx(1.0, abs=1e-9)
    assert got[4] == pytest.approx(1.0, abs=1e-9)
    assert all(got[i] == math.inf for i in (0, 1, 6, 7))


def test_cone_reading_is_the_nearest_ray():
    # a wall square to x at 0.5 m: the cone's outer rays (22.5 +- 8.5 deg) see it first
    r = DEFAULT.radius_m
    sx = r * math.cos(math.radians(22.5))
    got = ranges(World(objects=(Wall((sx + 0.5, -5), (sx + 0.5, 5)),)))
    assert got[3] == pytest.approx(0.5 / math.cos(math.radians(22.5 - 8.5)), abs=1e-9)


def test_circle_seen_by_the_sensor_facing_it():
    # a table straight along sensor 2's bearing (67.5 deg), its surface 0.6 m from the sensor
    b = math.radians(67.5)
    centre = ((0.25 + 0.6 + 0.3) * math.cos(b), (0.25 + 0.6 + 0.3) * math.sin(b))
    got = ranges(World(objects=(Table(centre, 0.3),)))
    assert got[2] == pytest.approx(0.6, abs=1e-9)


def test_black_object_is_unseen_but_a_white_one_is():
    box = dict(center=(1.0, 0.0), size=(0.2, 2.0))
    assert ranges(World(objects=(Box(**box, black=True),)))[3] == math.inf
    assert ranges(World(objects=(Box(**box),)))[3] < 1.0


def test_out_of_range_is_plus_inf_and_too_close_is_minus_inf():
    ir = IRConfig(noise_sigma_m=0.0, dropout_prob=0.0)
    array = IRArray(ir, DEFAULT.radius_m, build_scene(World()), rays=1)
    readings = array.measure(
        np.array([0.02, 0.5, 1.3, np.inf, 0.5, 0.5, 0.5, 0.5]),
        np.zeros(8),
        np.array([False] * 7 + [True]),
    )
    assert readings[0] == -math.inf
    assert readings[1] == pytest.approx(0.5)
    assert readings[2] == math.inf
    assert readings[3] == math.inf
    assert math.isnan(readings[7])


def test_fast_path_agrees_with_the_plain_ray_cast():
    rng = np.random.default_rng(3)
    objects = tuple(
        Box((float(x), float(y)), (0.3, 0.5), float(a))
        for x, y, a in zip(rng.uniform(-2, 2, 6), rng.uniform(-2, 2, 6), rng.uniform(0, 90, 6))
    ) + (Table((0.9, 0.9), 0.3), Wall((-3, -1.4), (3, -1.3)))
    world = World(objects=objects)
    scene = build_scene(world)
    array = IRArray(QUIET, DEFAULT.radius_m, scene)
    guests = guests_c, guests_r = np.array([[0.0, 1.0], [-1.0, -0.2]]), np.array([0.25, 0.25])
    points = [p for p in rng.uniform(-2.5, 2.5, (200, 2)) if disc_gap(p, 0.25, scene, *guests) > 0]
    assert len(points) > 40
    for x, y in points:
        fast = array.true_ranges(x, y, guests_c, guests_r)
        o = np.array([x, y]) + array.offsets
        plain = (
            np.minimum(
                ray_segments(o, array.dirs, scene.seg_a, scene.seg_b).min(axis=1),
                ray_circles(
                    o,
                    array.dirs,
                    np.vstack([scene.disc_c, guests_c]),
                    np.concatenate([scene.disc_r, guests_r]),
                ).min(axis=1),
            )
            .reshape(8, 5)
            .min(axis=1)
        )
        # exact within the sensor's range; beyond it the fast path may drop far shapes
        within = plain <= QUIET.max_range_m + 0.01
        np.testing.assert_allclose(fast[within], plain[within], atol=1e-9)
        assert np.all(fast[~within] > QUIET.max_range_m)


def test_sweep_stops_a_disc_at_contact_and_sees_black_objects():
    scene = build_scene(World(objects=(Box((2.0, 0.0), (0.2, 1.0), black=True),)))
    travel = sweep_disc((0.0, 0.0), (3.0, 0.0), 0.25, scene, *NO_GUESTS)
    assert travel == pytest.approx(2.0 - 0.1 - 0.25)
    assert sweep_disc((0.0, 0.0), (1.0, 0.0), 0.25, scene, *NO_GUESTS) is None
    # a glancing pass by the box's corner: the corner's rounded reach counts
    travel = sweep_disc((0.0, 0.7), (3.0, 0.7), 0.25, scene, *NO_GUESTS)
    assert travel is not None and 1.6 < travel < 1.9


@pytest.mark.parametrize("path", ["python", "numba"])
@pytest.mark.parametrize("seed", range(3))
def test_many_points_at_once_are_the_one_point_casts_in_turn(monkeypatch, path, seed):
    # true_ranges_many (the localiser's five casts as one) against true_ranges on each point
    # in turn on a fresh copy: == on every float, the same cull after; a walk whose batches
    # often cross the cull's slack part way (the points after the crossing use the new cull)
    import waiterbt.kernel as kernel

    if path == "numba":
        compiled = pytest.importorskip("waiterbt.kernel.compiled", reason="numba not installed")
        monkeypatch.setattr(kernel, "KERNEL", compiled)
    else:
        monkeypatch.setattr(kernel, "KERNEL", None)
    monkeypatch.setattr(kernel, "pending", False)
    rng = np.random.default_rng(seed)
    scene = build_scene(scattered_room(rng))
    batched, one_by_one = (IRArray(QUIET, DEFAULT.radius_m, scene) for _ in range(2))
    x = y = 0.0
    late_culls = seen = 0
    for _ in range(600):
        x = float(np.clip(x + rng.normal(0, 0.08), -3, 3))
        y = float(np.clip(y + rng.normal(0, 0.08), -3, 3))
        h = float(rng.choice([0.01, 0.1, 0.3]))
        points = [(x, y), (x + h, y), (x - h, y), (x, y + h), (x, y - h)]
        points = points[: int(rng.integers(1, 6))]
        culls = []
        want = []
        for p in points:
            before = one_by_one._cull_at
            want.append(one_by_one.true_ranges(*p, *NO_GUESTS))
            culls.append(one_by_one._cull_at is not before)
        got = batched.true_ranges_many(points)
        assert got.shape == (len(points), 8)
        assert np.array_equal(got, np.array(want)), (x, y, h)
        assert np.signbit(got).tolist() == np.signbit(np.array(want)).tolist()
        assert batched._cull_at == one_by_one._cull_at
        late_culls += any(culls[1:])
        seen += int(np.isfinite(got).any())
    assert late_culls > 50  # the crossing part way through is exercised
    assert seen > 250  # many batches see something: not a comparison of infs
