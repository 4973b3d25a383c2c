"""The composites and decorators a mission may use, as :class:`~waiterbt.bt.registry.NodeType`.

Memory semantics are explicit in the names, because py_trees 2.x (``memory=`` is required)
and BehaviorTree.CPP (``Sequence`` resumes, ``Fallback`` resumes, ``Reactive*`` re-tick)
disagree on defaults:

- ``sequence`` has memory: a RUNNING child is resumed on the next tick, earlier children are
  not re-ticked. ``reactive_sequence`` re-ticks every child from the first on every tick.
- ``selector`` is reactive: every tick starts again at the first (highest-priority) child, so
  a guard placed first is checked every tick. ``memory_selector`` resumes at the RUNNING child.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable
from typing import Any

import py_trees
from py_trees.common import ParallelPolicy

from waiterbt.bt import quiet
from waiterbt.bt.decorators import OPERATORS, Guard, MissionTimeout
from waiterbt.bt.registry import NodeType
from waiterbt.core.errors import Diagnostics
from waiterbt.core.params import Param, ParamMarks

_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


def _sequence(memory: bool) -> Callable[..., py_trees.behaviour.Behaviour]:
    # a partial of a module-level function, not a closure: a registry pickles (sweep workers)
    return functools.partial(_make_sequence, memory=memory)


def _make_sequence(name: str, children: list, memory: bool) -> py_trees.behaviour.Behaviour:
    return quiet.Sequence(name=name, memory=memory, children=children)


def _selector(memory: bool) -> Callable[..., py_trees.behaviour.Behaviour]:
    return functools.partial(_make_selector, memory=memory)


def _make_selector(name: str, children: list, memory: bool) -> py_trees.behaviour.Behaviour:
    return quiet.Selector(name=name, memory=memory, children=children)


def _parallel(name: str, children: list, policy: str, synchronise: bool):
    if policy == "success_on_one":
        chosen: ParallelPolicy.Base = ParallelPolicy.SuccessOnOne()
    else:
        chosen = ParallelPolicy.SuccessOnAll(synchronise=synchronise)
    return py_trees.composites.Parallel(name=name, policy=chosen, children=children)


def _check_parallel(params: dict[str, Any], marks: ParamMarks, diags: Diagnostics) -> None:
    if params["policy"] == "success_on_one" and marks.given("synchronise"):
        diags.error(
            marks.of("synchronise"),
            "'synchronise' applies only to policy success_on_all",
            "remove it, or use policy: success_on_all",
        )


def _repeat(name: str, child, count: Any):
    runs = -1 if count == "forever" else int(count)
    return quiet.Repeat(name=name, child=child, num_success=runs)


def _retry(name: str, child, count: int):
    return quiet.Retry(name=name, child=child, num_failures=count)


def _invert(name: str, child):
    return quiet.Inverter(name=name, child=child)


def _force_success(name: str, child):
    return quiet.FailureIsSuccess(name=name, child=child)


def _check_guard(params: dict[str, Any], marks: ParamMarks, diags: Diagnostics) -> None:
    if not _KEY.match(params["key"]):
        diags.error(
            marks.of("key"),
            f"'key' must be a blackboard variable name like 'estops', not '{params['key']}'",
            "keys are relative to the run's namespace: no leading '/'",
        )
    value = params["value"]
    if params["op"] not in ("==", "!=") and isinstance(value, (bool, str)):
        diags.error(
            marks.of("value"),
            f"operator '{params['op']}' needs a number, not {value!r}",
            "use == or != for text and true/false",
        )


_SEQUENCE_DOC = (
    "Tick the children in order; SUCCESS when all succeed, FAILURE at the first failure,"
    " RUNNING while a child runs."
)

CONTROL: tuple[NodeType, ...] = (
    NodeType(
        "sequence",
        "composite",
        (),
        "children in order, with memory: resumes at the RUNNING child",
        _SEQUENCE_DOC + " With memory (py_trees memory=True): on the next tick the RUNNING"
        " child is resumed and earlier children are not ticked again.",
        _sequence(True),
    ),
    NodeType(
        "reactive_sequence",
        "composite",
        (),
        "children in order, re-ticked from the first on every tick",
        _SEQUENCE_DOC + " Without memory (py_trees memory=False): every tick starts again"
        " at the first child, so conditions placed first are re-checked every tick.",
        _sequence(False),
    ),
    NodeType(
        "selector",
        "composite",
        (),
        "first child that does not fail, reactive: re-checks from the first child every tick",
        "Tick the children in priority order until one returns SUCCESS or RUNNING; FAILURE"
        " when all fail. Reactive (py_trees memory=False): every tick starts again at the"
        " first child, and a higher-priority child that starts RUNNING stops the one that"
        " was running. Note BehaviorTree.CPP's Fallback resumes instead (memory_selector).",
        _selector(False),
    ),
    NodeType(
        "memory_selector",
        "composite",
        (),
        "first child that does not fail, with memory: resumes at the RUNNING child",
        "Tick the children in priority order until one returns SUCCESS or RUNNING; FAILURE"
        " when all fail. With memory (py_trees memory=True): while a child is RUNNING the"
        " children before it are not ticked again.",
        _selector(True),
    ),
    NodeType(
        "parallel",
        "composite",
        (
            Param(
                "policy",
                "choice",
                default="success_on_all",
                choices=("success_on_all", "success_on_one"),
                doc="SUCCESS when all children succeed, or as soon as one does",
            ),
            Param(
                "synchronise",
                "bool",
                default=True,
                doc="success_on_all only: a child that succeeded is not ticked again",
            ),
        ),
        "tick every child every tick; FAILURE as soon as one fails",
        "Tick all children on every tick (in order, one thread). FAILURE as soon as any"
        " child fails; SUCCESS per the policy; RUNNING otherwise (py_trees Parallel).",
        _parallel,
        _check_parallel,
    ),
    NodeType(
        "repeat",
        "decorator",
        (
            Param(
                "count",
                "count",
                default="forever",
                min=1,
                doc="how many successes of the child end the repeat",
            ),
        ),
        "run the child again after each SUCCESS, count times or forever",
        "RUNNING until the child has succeeded 'count' times (then SUCCESS); FAILURE as"
        " soon as the child fails (py_trees Repeat).",
        _repeat,
    ),
    NodeType(
        "retry",
        "decorator",
        (Param("count", "int", min=1, doc="attempts before giving up"),),
        "run the child again after each FAILURE, up to count attempts",
        "SUCCESS as soon as the child succeeds; RUNNING after a failure while attempts"
        " remain; FAILURE at the count-th failure (py_trees Retry).",
        _retry,
    ),
    NodeType(
        "timeout",
        "decorator",
        (
            Param(
                "seconds",
                "float",
                "s",
                min=0.0,
                exclusive_min=True,
                doc="mission-clock time the child may stay RUNNING",
            ),
        ),
        "fail the child if it still runs after the given mission time",
        MissionTimeout.__doc__ or "",
        MissionTimeout,
    ),
    NodeType(
        "invert",
        "decorator",
        (),
        "swap the child's SUCCESS and FAILURE",
        "SUCCESS when the child fails, FAILURE when it succeeds, RUNNING while it runs"
        " (py_trees Inverter).",
        _invert,
    ),
    NodeType(
        "force_success",
        "decorator",
        (),
        "turn the child's FAILURE into SUCCESS (an optional step)",
        "SUCCESS when the child succeeds or fails, RUNNING while it runs: a step that may"
        " not happen, such as a serve with nobody in front (py_trees FailureIsSuccess,"
        " BT.CPP ForceSuccess).",
        _force_success,
    ),
    NodeType(
        "guard",
        "decorator",
        (
            Param("key", "str", doc="blackboard variable, relative to the run's namespace"),
            Param(
                "op",
                "choice",
                default="==",
                choices=tuple(OPERATORS),
                doc="comparison of the variable with the value",
            ),
            Param("value", "scalar", doc="a number, text or true/false"),
        ),
        "run the child only while a blackboard variable compares true with a value",
        Guard.__doc__ or "",
        Guard,
        _check_guard,
    ),
)
