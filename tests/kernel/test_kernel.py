"""The compiled kernel (numba, the ``fast`` extra) against the fallback, byte for byte.

Each test runs the same inputs through ``waiterbt.kernel.compiled`` and through the
NumPy/plain-float fallback (``waiterbt.kernel.KERNEL`` set to None for it) and compares the
outputs' bytes: random inputs, and every call recorded from a real run. Skipped, saying so,
where numba is not installed: the fallback alone is then what runs
(docs/benchmarks.md "Issue 27, fourth round").
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

import waiterbt
import waiterbt.kernel as kernel
from tests.conftest import scattered_room
from waiterbt.motion.slosh import Glass, simulate_slosh
from waiterbt.robot.profile import DEFAULT, IRConfig
from waiterbt.sim.base import OmniBase
from waiterbt.world.geometry import build_scene
from waiterbt.world.raycast import IRArray

pytest.importorskip("numba", reason="numba (the 'fast' extra) is not installed: no kernel")
from waiterbt.kernel import compiled  # noqa: E402


def both(monkeypatch, call, *args, slow_args=None):
    """``call(*args)`` with the kernel, then with the fallback (on ``slow_args`` if given)."""
    monkeypatch.setattr(kernel, "KERNEL", compiled)
    monkeypatch.setattr(kernel, "pending", False)
    fast = call(*args)
    monkeypatch.setattr(kernel, "KERNEL", None)
    slow = call(*(args if slow_args is None else slow_args))
    return fast, slow


def same_bytes(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


def test_the_kernel_fuses_no_multiply_add():
    # a * b + c rounded twice differs from one fused multiply-add on most random inputs:
    # the base's step (four products and five sums a entry) on 100,000 entries, bytewise
    rng = np.random.default_rng(1)
    m = rng.standard_normal((100_000, 4))
    x = rng.standard_normal((4, 2))
    u = rng.standard_normal((100_000, 2))
    out, peak2, last2 = compiled.base_step(m, x, u)
    want = (((m[:, 0:1] * x[0] + m[:, 1:2] * x[1]) + m[:, 2:3] * x[2]) + m[:, 3:4] * x[3]) + u
    assert same_bytes(out, want)
    rise2 = want[4:, 0] * want[4:, 0] + want[4:, 1] * want[4:, 1]
    assert peak2 == rise2.max() and last2 == rise2[-1]


@pytest.mark.parametrize("seed", range(4))
def test_ir_frames_are_bytewise_the_fallback_s_on_random_rooms(monkeypatch, seed):
    rng = np.random.default_rng(seed)
    scene = build_scene(scattered_room(rng))
    ir = IRConfig(noise_sigma_m=0.0, dropout_prob=0.0)
    radius = DEFAULT.radius_m
    fast_array, slow_array = IRArray(ir, radius, scene), IRArray(ir, radius, scene)
    guests_r = rng.uniform(0.15, 0.3, 12)
    frames = 0
    x = y = 0.0
    for _ in range(2500):
        # a walk (the cull refreshes as it goes) among guests, some within reach, some not
        x, y = x + float(rng.normal(0, 0.08)), y + float(rng.normal(0, 0.08))
        x, y = float(np.clip(x, -3, 3)), float(np.clip(y, -3, 3))
        guests = np.array([x, y]) + rng.uniform(-2.5, 2.5, (12, 2))
        fast, slow = both(
            monkeypatch,
            IRArray.true_ranges,
            fast_array,
            x,
            y,
            guests,
            guests_r,
            slow_args=(slow_array, x, y, guests, guests_r),
        )
        assert same_bytes(fast, slow), (x, y)
        frames += int(np.isfinite(slow).any())
    assert frames > 1000  # most frames see something: the comparison is not of infs


def _recorded(monkeypatch, mission: str, seconds: float):
    """Every IR frame and base step of a run, each with a copy of its object before it."""
    frames, steps = [], []
    true_ranges, advance = IRArray.true_ranges, OmniBase.advance

    def record_frame(self, x, y, guest_c, guest_r):
        frames.append((copy.deepcopy(self), x, y, guest_c.copy(), guest_r.copy()))
        return true_ranges(self, x, y, guest_c, guest_r)

    def record_step(self, dt_s):
        steps.append((copy.deepcopy(self), dt_s))
        return advance(self, dt_s)

    monkeypatch.setattr(IRArray, "true_ranges", record_frame)
    monkeypatch.setattr(OmniBase, "advance", record_step)
    monkeypatch.setattr(kernel, "KERNEL", None)
    waiterbt.run_mission(waiterbt.load_mission(mission), seed=0, duration=seconds)
    monkeypatch.setattr(IRArray, "true_ranges", true_ranges)
    monkeypatch.setattr(OmniBase, "advance", advance)
    return frames, steps


def test_a_recorded_cocktail_s_frames_and_steps_are_bytewise_the_fallback_s(monkeypatch):
    frames, steps = _recorded(monkeypatch, "missions/cocktail.yaml", 40.0)
    assert len(frames) > 200 and len(steps) > 300
    for ir, x, y, guest_c, guest_r in frames:
        fast, slow = both(monkeypatch, _frame, ir, x, y, guest_c, guest_r)
        assert same_bytes(fast, slow)
    moving = 0
    for base, dt_s in steps:
        fast, slow = both(monkeypatch, _copy_advanced, base, dt_s)
        assert fast == slow
        moving += fast[0] != base.x.tobytes()
    assert moving > 100


def _frame(ir: IRArray, x, y, guest_c, guest_r):
    return copy.deepcopy(ir).true_ranges(x, y, guest_c, guest_r)


def _copy_advanced(base: OmniBase, dt_s: float):
    return _advanced(copy.deepcopy(base), dt_s)


def _advanced(base: OmniBase, dt_s: float):
    peak = base.advance(dt_s)
    return (base.x.tobytes(), peak.hex(), base.rise_m.hex(), base.position)


def test_random_base_steps_are_bytewise_the_fallback_s(monkeypatch):
    rng = np.random.default_rng(7)
    fast_base, slow_base = (OmniBase(DEFAULT.wheels, 0.05, Glass()) for _ in range(2))
    for _ in range(2000):
        vx, vy = rng.uniform(-1.2, 1.2, 2).tolist()
        dt_s = float(rng.choice([0.02, 0.05, 0.1]))
        fast_base.command(vx, vy)
        slow_base.command(vx, vy)
        fast, slow = both(monkeypatch, _advanced, fast_base, dt_s, slow_args=(slow_base, dt_s))
        assert fast == slow


@pytest.mark.parametrize("seed", range(3))
def test_slosh_traces_are_bytewise_the_fallback_s(monkeypatch, seed):
    rng = np.random.default_rng(seed)
    for _ in range(20):
        n = int(rng.integers(2, 400))
        # steps of a few sizes, repeated (the follower's traces share their maps)
        t = np.concatenate([[0.0], np.cumsum(rng.choice([0.01, 0.02, 0.0137], n - 1))])
        ax, ay = rng.normal(0, 2, n), rng.normal(0, 2, n)
        fast, slow = both(monkeypatch, simulate_slosh, t, ax, ay, Glass())
        assert same_bytes(fast, slow)
        assert slow.max() > 0
