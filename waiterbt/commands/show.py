"""Draw a mission's behaviour tree: ascii (py_trees' own), unicode (box-drawing lines, each
node with its type and its parameters), dot (Graphviz source) or btcpp (BehaviorTree.CPP v4
XML, docs/interop.md)."""

from __future__ import annotations

import argparse
import sys

import py_trees

from waiterbt.mission import build_tree, load_mission
from waiterbt.mission.model import NodeSpec

FORMATS = ("ascii", "unicode", "dot", "btcpp")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="mission file")
    parser.add_argument(
        "--format",
        choices=FORMATS,
        default="ascii",
        help="ascii (default), unicode, dot, or btcpp (BehaviorTree.CPP v4 XML)",
    )
    parser.add_argument(
        "--params",
        action="store_true",
        help="ascii: each node's parameters after its name, as unicode always shows them",
    )


def render(root: py_trees.behaviour.Behaviour, fmt: str, name: str | None = None) -> str:
    """The tree as text: py_trees' ascii or unicode tree, or Graphviz dot source (its graph
    named ``name``, the mission's, rather than py_trees' own default)."""
    if fmt == "dot":
        graph = py_trees.display.dot_tree(root)
        graph.set_name(name or root.name)
        return str(graph.to_string())
    if fmt == "unicode":
        return py_trees.display.unicode_tree(root)
    return py_trees.display.ascii_tree(root)


def unicode_tree(spec: NodeSpec) -> str:
    """The tree with box-drawing lines; each node as ``Name [type]  param value unit, ...``.

    The parameters written in the mission come first, then the defaults the node runs with
    (after a ``·``), so the drawing says everything the node will do.
    """
    lines = [_label(spec)]

    def walk(node: NodeSpec, prefix: str) -> None:
        for i, child in enumerate(node.children):
            last = i == len(node.children) - 1
            lines.append(prefix + ("└── " if last else "├── ") + _label(child))
            walk(child, prefix + ("    " if last else "│   "))

    walk(spec, "")
    return "\n".join(lines)


def ascii_with_params(root: py_trees.behaviour.Behaviour, spec: NodeSpec) -> str:
    """py_trees' ascii tree with each node's parameters after its name (as :func:`unicode_tree`
    gives them); the built tree has one behaviour per node of the mission, in order."""
    lines = py_trees.display.ascii_tree(root).rstrip("\n").splitlines()
    nodes = list(spec.walk())
    assert len(lines) == len(nodes), "one line per node"
    return "\n".join(
        line + (f"  {params}" if (params := _params(node)) else "")
        for line, node in zip(lines, nodes)
    )


def _label(spec: NodeSpec) -> str:
    text = f"{spec.name} [{spec.type}]"
    params = _params(spec)
    return f"{text}  {params}" if params else text


def _params(spec: NodeSpec) -> str:
    """The parameters written in the mission, then (after a ``·``) the defaults."""
    given = [k for k in spec.params if spec.marks.given(k)]
    default = [
        k for k in spec.params if not spec.marks.given(k) and spec.params[k] not in (None, ())
    ]
    parts = [", ".join(f"{k} {spec.param_text(k)}" for k in group) for group in (given, default)]
    return " · ".join(p for p in parts if p)


def run(args: argparse.Namespace) -> int:
    mission = load_mission(args.file)
    for diag in mission.warnings:
        print(diag, file=sys.stderr)
    if args.format == "btcpp":
        from waiterbt.interop.btcpp_export import export_xml

        print(export_xml(mission).rstrip("\n"))
        return 0
    if args.format == "unicode":
        print(unicode_tree(mission.tree))
    elif args.format == "ascii" and args.params:
        print(ascii_with_params(build_tree(mission), mission.tree))
    else:
        print(render(build_tree(mission), args.format, mission.name).rstrip("\n"))
    return 0
