"""A robot profile's defaults are written once, in its dataclasses
(``waiterbt/robot/profile.py``); the file parameters (``waiterbt nodes``, the JSON Schema,
the loader) take theirs from there."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CLASSES = {"RobotProfile", "IRConfig", "WheelConfig", "GlassConfig", "SimConfig", "RosConfig"}
CLASSES |= {"TrayConfig"}


def _default(call: ast.Call) -> ast.expr | None:
    for keyword in call.keywords:
        if keyword.arg == "default":
            return keyword.value
    return call.args[3] if len(call.args) > 3 else None


def test_every_profile_parameter_takes_its_default_from_the_profile():
    tree = ast.parse((ROOT / "waiterbt/robot/profile.py").read_text())
    calls = [
        node
        for node in ast.walk(tree)
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "Param"
        and _default(node) is not None
    ]  # fmt: skip
    assert len(calls) > 40
    written_twice = []
    for call in calls:
        value = _default(call)
        name = call.args[0].value  # type: ignore[union-attr]
        from_profile = (
            isinstance(value, ast.Attribute)
            and isinstance(value.value, ast.Name)
            and value.value.id in CLASSES
        )
        if not from_profile and not (isinstance(value, ast.Constant) and value.value is None):
            written_twice.append(f"{name} (line {call.lineno})")
    assert written_twice == []
