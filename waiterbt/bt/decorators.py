"""Decorators py_trees does not have in the form missions need.

- :class:`MissionTimeout` -- py_trees' ``Timeout`` reads ``time.monotonic()``; a mission's
  timeout is on the *mission* clock (simulated runs are faster than real time).
- :class:`Guard` -- py_trees' ``EternalGuard`` takes a Python callable; a mission's condition
  is data (a blackboard variable, an operator and a value), and is read from the run's own
  blackboard namespace.

Both get the clock and the namespace from ``setup(context=...)`` (see
:mod:`waiterbt.bt.tree_context`).
"""

from __future__ import annotations

import operator
import typing
from typing import Any

import py_trees
from py_trees.common import Access, ComparisonExpression, Status

from waiterbt.bt.quiet import QuietDecorator
from waiterbt.bt.tree_context import MissionClock, context_from

#: The comparison operators a guard may use.
OPERATORS: dict[str, typing.Callable[[Any, Any], bool]] = {
    "==": operator.eq,
    "!=": operator.ne,
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
}


class MissionTimeout(QuietDecorator):
    """Fail the child if it is still RUNNING ``seconds`` after it started (mission clock).

    Reads: the mission clock from ``setup(context=...)``. Commands nothing itself.
    Returns the child's status while the child finishes in time; FAILURE (and stops the
    child) on the first tick at which ``seconds`` or more have passed and the child is
    still RUNNING.
    """

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, seconds: float):
        super().__init__(name=name, child=child)
        self.seconds = seconds
        self.clock: MissionClock | None = None
        self.start_s = 0.0

    def setup(self, **kwargs: Any) -> None:
        self.clock = context_from(kwargs, self.name).clock

    def initialise(self) -> None:
        if self.clock is None:
            raise RuntimeError(f"{self.name}: ticked before setup(context=...)")
        self.start_s = self.clock.now()
        self.feedback_message = ""

    def update(self) -> Status:
        assert self.clock is not None
        elapsed_s = self.clock.now() - self.start_s
        if self.decorated.status == Status.RUNNING and elapsed_s >= self.seconds:
            self.feedback_message = f"timed out after {elapsed_s:g} s"
            self.decorated.stop(Status.INVALID)
            return Status.FAILURE
        if self.decorated.status == Status.RUNNING:
            self.feedback_message = f"{self.seconds - elapsed_s:g} s left"
        return self.decorated.status


class Guard(QuietDecorator):
    """Run the child only while ``<key> <op> <value>`` holds on the run's blackboard.

    Reads: blackboard variable ``key`` (relative to the run's namespace) before every tick.
    When the condition holds, ticks the child and returns its status; when it does not (or
    the variable does not exist yet), stops a running child and returns FAILURE without
    ticking it. The same contract as py_trees' ``EternalGuard``, with the condition as a
    ``ComparisonExpression`` instead of code.
    """

    def __init__(
        self,
        name: str,
        child: py_trees.behaviour.Behaviour,
        key: str,
        op: str,
        value: Any,
    ):
        super().__init__(name=name, child=child)
        self.expression = ComparisonExpression(key, value, OPERATORS[op])
        self.op = op
        self.blackboard: py_trees.blackboard.Client | None = None

    def setup(self, **kwargs: Any) -> None:
        context = context_from(kwargs, self.name)
        self.blackboard = self.attach_blackboard_client(self.name, namespace=context.namespace)
        self.blackboard.register_key(key=self.expression.variable, access=Access.READ)

    def shutdown(self) -> None:
        if self.blackboard is not None:
            self.blackboard.unregister(clear=False)
            self.blackboard = None

    def holds(self) -> bool:
        if self.blackboard is None:
            raise RuntimeError(f"{self.name}: ticked before setup(context=...)")
        variable = self.expression.variable
        if not self.blackboard.exists(variable):
            return False
        try:
            return bool(
                self.expression.operator(
                    self.blackboard.get(variable), self.expression.value_generator()
                )
            )
        except TypeError:  # e.g. a string compared with a number: the condition does not hold
            return False

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        if not self.holds():
            self.feedback_message = (
                f"{self.expression.variable} {self.op} "
                f"{self.expression.value_generator()!r} does not hold"
            )
            self.stop(Status.FAILURE)
            yield self
        else:
            self.feedback_message = ""
            yield from super().tick()

    def update(self) -> Status:
        return self.decorated.status
