"""random_direction: warm-up, averaging, acceptance, fall-back, reproducible draws."""

from __future__ import annotations

from tests.conftest import MISSIONS

HALLWAY = MISSIONS / "worlds" / "hallway.yaml"


def _directions(ran) -> list[tuple[int, str]]:
    return [
        (i, e)
        for i, row in enumerate(ran.trace["event"])
        for e in row.split(";")
        if e.startswith("direction")
    ]


def _mission(**params) -> str:
    args = ", ".join(f"{k}: {v}" for k, v in params.items())
    return f"""\
mission: pick
world: {HALLWAY}
tree:
  random_direction: {{{args}}}
"""


def test_hallway_only_forward_is_accepted(run):
    for seed in range(4):
        ran = run(_mission(), seed=seed)
        assert [e for _, e in _directions(ran)] == ["direction 3"]


def test_warm_up_then_samples_per_draw(run):
    ran = run(_mission(warmup=50, samples=3))
    ((tick, _),) = _directions(ran)
    # 50 warm-up ticks, then a whole number of 3-reading draws
    assert tick >= 52 and (tick - 52) % 3 == 0


def test_the_reports_fallback_goes_forward_at_once(run):
    ran = run(_mission(warmup=0, samples=3, fallback="forward"), seed=1)
    ((tick, event),) = _directions(ran)
    assert event == "direction 3" and tick == 2


BOXED_IN = """\
world: boxed in
room: {width: 1.1, height: 1.1}
robot: {start: [0.55, 0.55]}
"""


def test_max_draws_fails_when_every_direction_is_blocked(run, tmp_path):
    (tmp_path / "boxed.yaml").write_text(BOXED_IN)
    tree = "tree:\n  random_direction: {warmup: 0, samples: 1, max_draws: 4}\n"
    ran = run(f"mission: boxed in\nworld: {tmp_path / 'boxed.yaml'}\n" + tree)
    assert ran.exit_code == 1 and ran.summary["status"] == "failure"
    assert ran.summary["ticks"] == 4  # one reading per draw, four draws
    # with max_draws 0 (the default) it keeps waiting for a way to open
    tree = "duration: 5\ntree:\n  random_direction: {warmup: 0}\n"
    waits = run(f"mission: boxed in\nworld: {tmp_path / 'boxed.yaml'}\n" + tree)
    assert waits.exit_code == 0 and waits.summary["status"] == "completed"
    assert _directions(waits) == []


def test_draws_are_reproducible_from_the_seed(run):
    a = [e for _, e in _directions(run(_mission(warmup=0, fallback="forward"), seed=5))]
    b = [e for _, e in _directions(run(_mission(warmup=0, fallback="forward"), seed=5))]
    assert a == b
