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
