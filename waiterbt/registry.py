"""The node registry: every node type a mission may use, with its parameters and docs.

A node type (:class:`NodeType`) is a snake_case name, a tuple of
:class:`~waiterbt.schema.Param`, a one-line summary, a longer doc and a factory. There are
three kinds:

- ``leaf``: ``factory(name=..., **params)`` -- a py_trees ``Behaviour`` subclass from
  ``waiterbt/nodes/`` (see :class:`waiterbt.nodes.base.Leaf`);
- ``composite``: ``factory(name=..., children=[...], **params)``;
- ``decorator``: ``factory(name=..., child=..., **params)``.

Parameter values reach the factory checked and in SI units. A node type may also declare a
``check(params, marks, diags)`` hook for cross-field rules (``move`` takes exactly one of
``by`` and ``to``); ``marks`` tells where each value was written.

Leaves are listed in the ``LEAVES`` table of ``waiterbt/nodes/__init__.py``; composites and
decorators in :data:`waiterbt.control.CONTROL`. :func:`default_registry` joins them.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import py_trees

from waiterbt.errors import Diagnostics, Mark
from waiterbt.schema import Param, did_you_mean

KINDS = ("composite", "decorator", "leaf")


@dataclass(frozen=True)
class ParamMarks:
    """Where a node and each of its parameter values were written."""

    node: Mark
    values: Mapping[str, Mark] = field(default_factory=dict)

    def of(self, key: str) -> Mark:
        """The mark of parameter ``key``'s value, or the node's mark if it was not written."""
        return self.values.get(key, self.node)

    def given(self, key: str) -> bool:
        """True if ``key`` was written in the mission (not a default)."""
        return key in self.values


Check = Callable[[dict[str, Any], ParamMarks, Diagnostics], None]


@dataclass(frozen=True)
class NodeType:
    """One node type as a mission names it."""

    name: str
    kind: str
    params: tuple[Param, ...]
    summary: str
    doc: str
    factory: Callable[..., py_trees.behaviour.Behaviour]
    check: Check | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"node type {self.name!r}: kind must be one of {KINDS}")
        if not self.name.isidentifier() or self.name.lower() != self.name:
            raise ValueError(f"node type {self.name!r}: name must be snake_case")

    @property
    def label(self) -> str:
        """The default display name: ``random_direction`` -> ``Random Direction``."""
        return self.name.replace("_", " ").title()


def leaf_type(cls: type) -> NodeType:
    """The :class:`NodeType` of a leaf class (its ``TYPE``, ``PARAMS``, ``SUMMARY``, doc)."""
    check = getattr(cls, "check", None)
    return NodeType(
        name=cls.TYPE,
        kind="leaf",
        params=tuple(cls.PARAMS),
        summary=cls.SUMMARY,
        doc=_clean_doc(cls.__doc__),
        factory=cls,
        check=check,
    )


def _clean_doc(doc: str | None) -> str:
    return inspect.cleandoc(doc) if doc else ""


@dataclass(frozen=True)
class Registry:
    """An immutable name -> :class:`NodeType` table."""

    types: Mapping[str, NodeType]

    @classmethod
    def of(cls, node_types: Iterable[NodeType]) -> Registry:
        table: dict[str, NodeType] = {}
        for t in node_types:
            if t.name in table:
                raise ValueError(f"node type {t.name!r} is registered twice")
            table[t.name] = t
        return cls(MappingProxyType(table))

    def get(self, name: str) -> NodeType | None:
        return self.types.get(name)

    def __contains__(self, name: object) -> bool:
        return name in self.types

    def names(self) -> list[str]:
        return list(self.types)

    def of_kind(self, kind: str) -> list[NodeType]:
        return [t for t in self.types.values() if t.kind == kind]

    def hint(self, name: str, extra: Iterable[str] = ()) -> str | None:
        """A "did you mean" hint for an unknown type name."""
        return did_you_mean(name, [*self.types, *extra])

    def with_leaves(self, *classes: type) -> Registry:
        """A copy with more leaf classes (tests, plug-ins)."""
        return Registry.of([*self.types.values(), *(leaf_type(c) for c in classes)])


def default_registry() -> Registry:
    """Every built-in composite and decorator plus every leaf of ``waiterbt.nodes.LEAVES``."""
    from waiterbt.control import CONTROL
    from waiterbt.nodes import LEAVES

    return Registry.of([*CONTROL, *(leaf_type(c) for c in LEAVES)])
