import pytest

from waiterbt.bt.registry import NodeType, Registry, leaf_type
from waiterbt.mission.build import build_node
from waiterbt.nodes import LEAVES
from waiterbt.plugins import default_registry

REQUIRED_LEAVES = {
    "random_direction", "accelerate", "cruise", "dock", "decelerate",
    "serve", "move", "estop_guard", "wait", "navigate", "tray_empty", "restock", "seek_guest",
    "guest_ahead", "next_orders", "load", "deliver",
}  # fmt: skip


def test_every_needed_node_type_is_registered():
    registry = default_registry()
    assert {t.name for t in registry.of_kind("leaf")} == REQUIRED_LEAVES
    assert {t.name for t in registry.of_kind("composite")} == {
        "sequence", "reactive_sequence", "selector", "memory_selector", "parallel"
    }  # fmt: skip
    assert {t.name for t in registry.of_kind("decorator")} == {
        "repeat", "retry", "timeout", "invert", "force_success", "guard"
    }  # fmt: skip


@pytest.mark.parametrize("cls", LEAVES, ids=lambda c: c.TYPE)
def test_leaf_declarations_are_complete(cls):
    t = leaf_type(cls)
    assert t.summary and "\n" not in t.summary
    for word in ("Reads", "Commands", "SUCCESS", "RUNNING"):
        assert word in t.doc, f"{t.name}: docstring must say {word}"
    for p in t.params:
        assert p.doc, f"{t.name}.{p.name} has no doc"


def test_registry_rejects_duplicates_and_bad_names():
    t = default_registry().get("dock")
    with pytest.raises(ValueError, match="twice"):
        Registry.of([t, t])
    with pytest.raises(ValueError, match="snake_case"):
        NodeType("Dock", "leaf", (), "", "", t.factory)


def test_hint_for_a_misspelt_type():
    assert default_registry().hint("selectr") == "did you mean 'selector'?"


def test_build_node_passes_si_params_to_the_class():
    from waiterbt.core.errors import Mark
    from waiterbt.core.params import ParamMarks
    from waiterbt.mission.model import NodeSpec

    t = default_registry().get("cruise")
    spec = NodeSpec(
        t, "C", {"dock_range": 0.7, "dock_radius": 0.1, "speed": None}, (), Mark("f"), "tree",
        ParamMarks(Mark("f")),
    )  # fmt: skip
    node = build_node(spec)
    assert (node.name, node.dock_range_m, node.dock_radius_m, node.speed) == ("C", 0.7, 0.1, None)
