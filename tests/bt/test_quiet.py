"""A mission's tree ticks without formatting py_trees' unread debug messages
(``waiterbt/bt/quiet.py``), and prints them as before when py_trees' debug logging is on
(issue 27). That the statuses are the same is the identical-summaries test's."""

from __future__ import annotations

import enum
from pathlib import Path

import py_trees
import pytest

from waiterbt.bt import quiet
from waiterbt.mission import build_tree, load_mission
from waiterbt.runtime.runner import Run, RunOptions

ROOT = Path(__file__).resolve().parents[2]


def _run(seconds: float) -> Run:
    mission = load_mission(ROOT / "missions" / "evening.yaml")
    return Run(mission, RunOptions(seed=0, duration_s=seconds))


def test_an_evening_formats_no_status_unless_debug_logging_is_on(monkeypatch, capsys):
    formatted = []
    original = enum.Enum.__format__

    def counting(self, spec):
        formatted.append(self)
        return original(self, spec)

    monkeypatch.setattr(enum.Enum, "__format__", counting)
    _run(20.0).execute()
    assert not [s for s in formatted if isinstance(s, py_trees.common.Status)]
    # with py_trees' debug logging on, its messages are printed as before
    monkeypatch.setattr(py_trees.logging, "level", py_trees.logging.Level.DEBUG)
    _run(1.0).execute()
    out = capsys.readouterr()
    text = out.out + out.err
    assert "Selector.stop()[" in text or "Sequence.stop()[" in text
    assert ".stop(Status." in text  # a leaf's or a decorator's stop, as py_trees words it


def test_the_tree_keeps_py_trees_names_and_kinds():
    tree = build_tree(load_mission(ROOT / "missions" / "evening.yaml"))
    kinds = {type(n).__name__: n for n in tree.iterate()}
    assert isinstance(kinds["Repeat"], py_trees.decorators.Repeat)
    assert isinstance(kinds["Selector"], py_trees.composites.Selector)
    assert isinstance(kinds["Sequence"], py_trees.composites.Sequence)
    assert isinstance(kinds["FailureIsSuccess"], py_trees.decorators.FailureIsSuccess)
    assert all(
        isinstance(n, (quiet.QuietBehaviour, quiet.QuietDecorator, quiet.Sequence, quiet.Selector))
        for n in tree.iterate()
    )


@pytest.mark.parametrize("level", [py_trees.logging.Level.INFO, py_trees.logging.Level.DEBUG])
def test_an_invalid_status_is_still_caught(monkeypatch, level):
    monkeypatch.setattr(py_trees.logging, "level", level)

    class Bad(quiet.QuietBehaviour):
        def update(self):
            return "nonsense"

    leaf = Bad("bad")
    leaf.tick_once()
    assert leaf.status == py_trees.common.Status.INVALID


def test_an_evening_calls_no_debug_logger_unless_debug_logging_is_on(monkeypatch):
    # the composites' ticks too (their f-string and logger call on every tick, issue 27)
    calls = []
    original = py_trees.logging.Logger.debug

    def counting(self, msg):
        calls.append(msg)
        return original(self, msg)

    monkeypatch.setattr(py_trees.logging.Logger, "debug", counting)
    _run(20.0).execute()
    assert calls == []
    monkeypatch.setattr(py_trees.logging, "level", py_trees.logging.Level.DEBUG)
    _run(1.0).execute()
    assert "Selector.tick()" in calls and "Sequence.tick()" in calls


class _Script(py_trees.behaviour.Behaviour):
    """A leaf that returns the statuses of a script, one a tick."""

    def __init__(self, name, script):
        super().__init__(name)
        self.script, self.n = script, 0

    def update(self):
        status = self.script[self.n % len(self.script)]
        self.n += 1
        return status


class _QuietScript(_Script, quiet.QuietBehaviour):
    pass


def _random_tree(rng, quiet_kinds: bool, depth: int = 0, count=None):
    count = count if count is not None else [0]
    count[0] += 1
    name = f"n{count[0]}"
    S = py_trees.common.Status
    if depth >= 3 or rng.random() < 0.3:
        script = [rng.choice([S.SUCCESS, S.FAILURE, S.RUNNING]) for _ in range(rng.randint(1, 5))]
        return (_QuietScript if quiet_kinds else _Script)(name, script)
    children = [_random_tree(rng, quiet_kinds, depth + 1, count) for _ in range(rng.randint(0, 4))]
    memory = rng.random() < 0.5
    if rng.random() < 0.5:
        kind = quiet.Sequence if quiet_kinds else py_trees.composites.Sequence
    else:
        kind = quiet.Selector if quiet_kinds else py_trees.composites.Selector
    return kind(name=name, memory=memory, children=children)


def test_the_quiet_composites_tick_as_py_trees_own_on_random_trees():
    import random

    for seed in range(300):
        trees = []
        for quiet_kinds in (False, True):
            trees.append(_random_tree(random.Random(seed), quiet_kinds))
        logs = []
        for tree in trees:
            log = []
            for _ in range(30):
                log.append([node.name for node in tree.tick()])
                log.append([(n.name, n.status) for n in tree.iterate()])
                log.append(getattr(tree, "current_child", None) and tree.current_child.name)
            logs.append(log)
        assert logs[0] == logs[1], seed
