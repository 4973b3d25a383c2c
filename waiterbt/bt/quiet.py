"""py_trees' tick and stop without the debug messages nobody reads (issue 27).

py_trees 2.x formats a debug message in every ``stop()`` (``f"{self.status}->{new_status}"``:
two ``Enum.__format__`` calls) and every ``tick()``, and checks each status returned against
a fresh ``list(Status)``, whether or not debug logging is on: some 60,000 formatted statuses
and 45,000 lists in one simulated evening. The classes here do exactly what py_trees' own
do (the same calls in the same order, the same statuses) less the message, unless py_trees'
debug logging is on (``py_trees.logging.level`` below ``INFO``), when they defer to
py_trees and its messages are printed as before. Each keeps its py_trees class's name
(``type(node).__name__`` is shown by the viewer and written to BT.CPP XML). The composites'
``tick`` is py_trees 2.6's less its ``f"{self.__class__.__name__}.tick()"`` messages
(``tests/bt/test_quiet.py`` holds it to py_trees' own on random trees).
"""

from __future__ import annotations

import itertools
import typing

import py_trees
from py_trees import common
from py_trees import logging as pt_logging

_STATUSES = tuple(common.Status)
_RUNNING = common.Status.RUNNING
_INVALID = common.Status.INVALID
_SUCCESS = common.Status.SUCCESS
_FAILURE = common.Status.FAILURE
_INFO = pt_logging.Level.INFO


def _invalid(status: object, name: str) -> str:
    return f"A behaviour returned an invalid status, setting to INVALID [{status}][{name}]"


def _loud() -> bool:
    """Is py_trees' debug logging on (its messages printed)?"""
    return pt_logging.level < _INFO


class QuietBehaviour(py_trees.behaviour.Behaviour):
    """:class:`py_trees.behaviour.Behaviour` less its unread debug messages."""

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        if _loud():
            yield from super().tick()
            return
        if self.status != _RUNNING:
            self.initialise()
        new_status = self.update()
        if new_status not in _STATUSES:
            self.logger.error(_invalid(new_status, self.name))
            new_status = _INVALID
        if new_status != _RUNNING:
            self.stop(new_status)
        self.status = new_status
        yield self

    def stop(self, new_status: common.Status) -> None:
        if _loud():
            super().stop(new_status)
            return
        self.terminate(new_status)
        self.status = new_status
        self.iterator = self.tick()


class QuietDecorator(py_trees.decorators.Decorator):
    """:class:`py_trees.decorators.Decorator` less its unread debug messages; a py_trees
    decorator ``D`` becomes quiet as ``class D(py_trees.decorators.D, QuietDecorator)`` (its
    own methods first, this in place of ``Decorator``'s)."""

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        if _loud():
            yield from super().tick()
            return
        if self.status != _RUNNING:
            self.initialise()
        yield from self.decorated.tick()
        new_status = self.update()
        if new_status not in _STATUSES:
            self.logger.error(_invalid(new_status, self.name))
            new_status = _INVALID
        if new_status != _RUNNING:
            self.stop(new_status)
        self.status = new_status
        yield self

    def stop(self, new_status: common.Status) -> None:
        if _loud():
            super().stop(new_status)
            return
        self.terminate(new_status)
        if new_status == _INVALID:
            self.decorated.stop(new_status)
        if self.decorated.status == _RUNNING:
            self.decorated.stop(_INVALID)
        self.status = new_status


class Sequence(py_trees.composites.Sequence):
    """:class:`py_trees.composites.Sequence` less the messages of its ``tick`` and ``stop``."""

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        if _loud():
            yield from super().tick()
            return
        # py_trees 2.6's Sequence.tick, less its two debug messages
        index = 0
        if self.status != _RUNNING:
            self.current_child = self.children[0] if self.children else None
            for child in self.children:
                if child.status != _INVALID:
                    child.stop(_INVALID)
            self.initialise()
        elif self.memory and self.current_child is not None:
            index = self.children.index(self.current_child)
        else:
            self.current_child = self.children[0] if self.children else None
        children = self.children
        if not children:
            self.current_child = None
            self.stop(_SUCCESS)
            yield self
            return
        for child in itertools.islice(children, index, None):
            for node in child.tick():
                yield node
                if node is child and node.status != _SUCCESS:
                    if not self.memory:
                        for child in itertools.islice(children, index + 1, None):
                            if child.status != _INVALID:
                                child.stop(_INVALID)
                    if node.status != _RUNNING:
                        self.stop(node.status)
                    else:
                        self.status = node.status
                    yield self
                    return
            try:
                self.current_child = children[index + 1]
                index += 1
            except IndexError:
                pass
        self.stop(_SUCCESS)
        yield self

    def stop(self, new_status: common.Status = _INVALID) -> None:
        if _loud():
            super().stop(new_status)
        else:
            py_trees.composites.Composite.stop(self, new_status)


class Selector(py_trees.composites.Selector):
    """:class:`py_trees.composites.Selector` less the messages of its ``tick`` and ``stop``."""

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        if _loud():
            yield from super().tick()
            return
        # py_trees 2.6's Selector.tick, less its two debug messages
        if self.status != _RUNNING:
            self.current_child = self.children[0] if self.children else None
            self.initialise()
        children = self.children
        if not children:
            self.current_child = None
            self.stop(_FAILURE)
            yield self
            return
        if self.memory:
            assert self.current_child is not None
            index = children.index(self.current_child)
            for child in itertools.islice(children, None, index):
                if child.status != _INVALID:
                    child.stop(_INVALID)
        else:
            index = 0
        previous = self.current_child
        for child in itertools.islice(children, index, None):
            for node in child.tick():
                yield node
                if node is child and (node.status == _RUNNING or node.status == _SUCCESS):
                    self.current_child = child
                    if previous is None or previous != self.current_child:
                        # interrupted: invalidate everything at a lower priority
                        passed = False
                        for child in children:
                            if passed and child.status != _INVALID:
                                child.stop(_INVALID)
                            passed = True if child == self.current_child else passed
                    if node.status == _SUCCESS:
                        self.stop(node.status)
                    else:
                        self.status = node.status
                    yield self
                    return
        self.stop(_FAILURE)
        try:
            self.current_child = children[-1]
        except IndexError:
            self.current_child = None
        yield self

    def stop(self, new_status: common.Status = _INVALID) -> None:
        if _loud():
            super().stop(new_status)
        else:
            py_trees.composites.Composite.stop(self, new_status)


class Repeat(py_trees.decorators.Repeat, QuietDecorator):
    """:class:`py_trees.decorators.Repeat`, quiet."""


class Retry(py_trees.decorators.Retry, QuietDecorator):
    """:class:`py_trees.decorators.Retry`, quiet."""


class Inverter(py_trees.decorators.Inverter, QuietDecorator):
    """:class:`py_trees.decorators.Inverter`, quiet."""


class FailureIsSuccess(py_trees.decorators.FailureIsSuccess, QuietDecorator):
    """:class:`py_trees.decorators.FailureIsSuccess`, quiet."""
