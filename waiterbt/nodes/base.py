"""The base class of every leaf node: declaration (type, parameters, summary) and life cycle.

A leaf is a py_trees ``Behaviour`` subclass with three class attributes --

- ``TYPE``: the snake_case name missions use (``"cruise"``);
- ``PARAMS``: a tuple of :class:`~waiterbt.core.params.Param` (checked, converted to SI units);
- ``SUMMARY``: one line for ``waiterbt nodes``; the class docstring is the long doc and says
  what the node reads, what it commands and when it returns SUCCESS, FAILURE or RUNNING --

and optionally a ``check(params, marks, diags)`` static method for cross-field rules.
It is constructed as ``cls(name=..., **params)`` and gets everything else from
``setup(context=...)``: the mission clock, the run's blackboard namespace and (from the
runner) the motion engine and the latest observation. :attr:`Leaf.context` is what every
context has (:class:`~waiterbt.bt.tree_context.TreeContext`: clock and namespace);
:attr:`Leaf.run` is the runner's :class:`~waiterbt.nodes.run_context.MissionContext`, typed,
for the leaves that read the observation or command the engine. To add a node type, write a
module here and list its class in ``LEAVES`` in ``waiterbt/nodes/__init__.py``.

Blackboard rule: attach clients only in ``setup`` and only with
``namespace=context.namespace`` (:meth:`Leaf.setup` does it: ``self.blackboard``), register
relative keys, never global ones.
"""

from __future__ import annotations

from typing import Any, ClassVar, Generic, TypeVar, overload

import py_trees
from py_trees.common import Access, Status

from waiterbt.bt.hold import HoldState, MotionGrant
from waiterbt.bt.quiet import QuietBehaviour
from waiterbt.bt.tree_context import TreeContext, context_from
from waiterbt.core.params import Param
from waiterbt.nodes.run_context import MissionContext

_C = TypeVar("_C")
_CLEAR = HoldState.CLEAR


class _UntilSetup(Generic[_C]):
    """A leaf's ``context`` or ``run`` until ``setup`` stores it: reading it says what is missing.

    A non-data descriptor, so once ``setup`` puts the value in the instance, reading it is a
    plain attribute lookup (these are read several times per tick).
    """

    def __init__(self, what: str):
        self.what = what

    @overload
    def __get__(self, leaf: None, owner: type) -> _UntilSetup[_C]: ...

    @overload
    def __get__(self, leaf: Leaf, owner: type) -> _C: ...

    def __get__(self, leaf: Leaf | None, owner: type) -> _UntilSetup[_C] | _C:
        if leaf is None:
            return self
        raise RuntimeError(f"{leaf.name}: {self.what}")


class Leaf(QuietBehaviour):
    """Base of the leaf nodes (not itself a node type).

    Subclasses set ``TYPE``, ``PARAMS`` and ``SUMMARY`` and take ``name`` plus one keyword per
    declared parameter; a condition (a leaf that only checks: SUCCESS or FAILURE in the tick
    it starts, never RUNNING, commanding nothing) sets ``CONDITION = True`` as well, so that
    BT.CPP and Groot2 see it as a ``<Condition>``. Everything else comes with
    ``setup(context=...)``.

    Args:
        name: the node's name in the tree (a mission's ``name:``, or its type's label).
    """

    TYPE: ClassVar[str] = ""
    PARAMS: ClassVar[tuple[Param, ...]] = ()
    SUMMARY: ClassVar[str] = ""
    CONDITION: ClassVar[bool] = False

    #: The run's context: its mission clock and blackboard namespace (set by ``setup``).
    context: _UntilSetup[TreeContext] = _UntilSetup("used before setup(context=...)")
    #: The runner's context, typed: engine, observation, robot, counters, events (set by
    #: ``setup`` when the context given is a :class:`~waiterbt.nodes.run_context.MissionContext`).
    run: _UntilSetup[MissionContext] = _UntilSetup(
        "needs the runner's MissionContext (setup(context=...) with a MissionContext)"
    )

    def __init__(self, name: str):
        super().__init__(name=name)
        self._blackboard: py_trees.blackboard.Client | None = None

    def setup(self, **kwargs: Any) -> None:
        """Keep the run's context and attach a blackboard client in the run's namespace.

        Args:
            **kwargs: ``context``, the run's context (a
                :class:`~waiterbt.nodes.run_context.MissionContext` from the runner, or any
                :class:`~waiterbt.bt.tree_context.TreeContext` for leaves that only need the
                clock and the blackboard).

        Raises:
            TypeError: no context was given.
        """
        context = context_from(kwargs, self.name)
        state = vars(self)
        state["context"] = context
        if isinstance(context, MissionContext):
            state["run"] = context
        else:
            state.pop("run", None)
        self._blackboard = self.attach_blackboard_client(
            name=self.name, namespace=context.namespace
        )

    @property
    def blackboard(self) -> py_trees.blackboard.Client:
        """This node's blackboard client, in the run's namespace (relative keys only).

        Raises:
            RuntimeError: before setup or after shutdown.
        """
        if self._blackboard is None:
            raise RuntimeError(f"{self.name}: no blackboard before setup(context=...)")
        return self._blackboard

    def shutdown(self) -> None:
        if self._blackboard is not None:
            self._blackboard.unregister(clear=False)
            self._blackboard = None


class MotionLeaf(Leaf):
    """A leaf that sets an intent on the run's motion engine (accelerate, cruise, move ...).

    ``command()`` sets the intent; it is called when the node starts and again when an
    ``estop_guard`` in ``resume`` mode releases a hold (the way is clear again), so a route
    leg resumes towards the same target. While a hold is on, the node returns RUNNING and
    leaves the engine to the guard -- or FAILURE once the guard's ``hold_timeout`` has run
    out (the hold is aborted). ``progress()`` says how the motion is going.

    The node honours the guard through the run's hold channel (``waiterbt/bt/hold.py``): it
    takes a :class:`~waiterbt.bt.hold.MotionGrant` each time it starts and checks it on
    every tick before ``progress()``.
    """

    def __init__(self, name: str):
        super().__init__(name)
        self._grant: MotionGrant | None = None

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        self._grant = None

    def initialise(self) -> None:
        self._grant = grant = self.run.guard.hold.grant()
        if not grant.held:
            self.command()

    def update(self) -> Status:
        grant = self._grant
        if grant is None:  # ticked without a start (a test calling update() by hand)
            self._grant = grant = self.run.guard.hold.grant()
        state = grant.check()
        if state is _CLEAR:
            return self.progress()
        if state is HoldState.HOLDING:
            return Status.RUNNING
        if state is HoldState.ABORTED:  # given up: the check released the hold
            self.feedback_message = "held too long"
            return Status.FAILURE
        self.command()  # RELEASED: the way is clear again
        return self.progress()

    def command(self) -> None:
        """Set this node's intent on ``self.run.engine``."""

    def progress(self) -> Status:
        """RUNNING, SUCCESS or FAILURE, once the intent is set."""
        return Status.RUNNING

    def settled(self) -> Status:
        """SUCCESS once the engine has reached its target and the robot is at rest, else
        RUNNING: how every rest-to-rest motion (``move``, ``dock``, ``decelerate``) ends."""
        if self.run.engine.reached and not self.run.moving():
            return Status.SUCCESS
        return Status.RUNNING


class DirectedLeaf(MotionLeaf):
    """A motion leaf that moves along the run's chosen direction (``accelerate``, ``cruise``).

    Not itself a node type. It reads ``direction`` (1..8) from the run's blackboard, where
    ``random_direction`` writes it.
    """

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        self.blackboard.register_key("direction", access=Access.READ)

    def chosen_direction(self) -> int | None:
        """The direction ``random_direction`` chose (1..8), or None if none was chosen."""
        return direction_of(self.blackboard)

    def along(self, n: int, speed: float) -> tuple[float, float]:
        """The velocity (m/s) of ``speed`` along direction ``n``'s unit vector."""
        ux, uy = self.run.unit_vector(n)
        return (ux * speed, uy * speed)


def direction_of(blackboard: py_trees.blackboard.Client) -> int | None:
    """The run's chosen direction (1..8) from the blackboard, or None if none was chosen."""
    if blackboard.exists("direction"):
        return blackboard.get("direction")
    return None
