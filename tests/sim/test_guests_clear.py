"""The simulator's collision bound measures the guests' clearance in plain floats
(``waiterbt/drivers/sim.py``, ``guests_clear``; docs/benchmarks.md, "Issue 27, twelfth round,
a second cut"): held bit for bit to the NumPy expression it replaced."""

from __future__ import annotations

import math

import numpy as np

from waiterbt.drivers.sim import guests_clear


def numpy_clear(p: tuple[float, float], pos: np.ndarray, radius: np.ndarray) -> float:
    """The definition: what ``SimDriver._near`` computed before, NumPy on the arrays."""
    rel = pos - p
    return float((np.sqrt(np.einsum("gj,gj->g", rel, rel)) - radius).min())


def same_bits(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or a.hex() == b.hex()


def test_the_clearance_is_numpys_bit_for_bit_on_random_crowds():
    rng = np.random.default_rng(27)
    for _ in range(4000):
        g = int(rng.integers(1, 30))
        scale = 10.0 ** rng.uniform(-4.0, 3.0)
        pos = rng.uniform(-scale, scale, (g, 2)) * rng.choice([1.0, 1e-3, 1e3], (g, 2))
        radius = rng.uniform(0.0, 0.5, g)
        if rng.random() < 0.2:  # a guest exactly on the point, or exactly rim to rim
            k = int(rng.integers(g))
            pos[k] = (0.25, -1.5)
        p = (0.25, -1.5) if rng.random() < 0.5 else tuple(rng.uniform(-scale, scale, 2).tolist())
        got = guests_clear(p, pos.tolist(), radius.tolist())
        assert same_bits(got, numpy_clear(p, pos, radius)), (p, pos, radius)


def test_a_nan_or_an_infinite_guest_gives_numpys_answer():
    rng = np.random.default_rng(5)
    specials = [math.nan, math.inf, -math.inf, 1e308, -1e308, 0.0, -0.0]
    for _ in range(2000):
        g = int(rng.integers(1, 8))
        pos = rng.uniform(-5.0, 5.0, (g, 2))
        radius = rng.uniform(0.0, 0.5, g)
        for _ in range(int(rng.integers(1, 3))):
            pos.flat[int(rng.integers(pos.size))] = specials[int(rng.integers(len(specials)))]
        if rng.random() < 0.3:
            radius[int(rng.integers(g))] = specials[int(rng.integers(len(specials)))]
        p = (float(rng.uniform(-5.0, 5.0)), float(rng.uniform(-5.0, 5.0)))
        got = guests_clear(p, pos.tolist(), radius.tolist())
        assert same_bits(got, numpy_clear(p, pos, radius)), (p, pos, radius)


def test_a_nan_after_the_least_gap_still_makes_the_answer_nan():
    # NumPy's min propagates a NaN wherever it stands; a plain running minimum would keep
    # the least gap found before it
    pos = [[1.0, 0.0], [math.nan, 0.0], [3.0, 0.0]]
    assert math.isnan(guests_clear((0.0, 0.0), pos, [0.2, 0.2, 0.2]))
    assert math.isnan(numpy_clear((0.0, 0.0), np.array(pos), np.full(3, 0.2)))
