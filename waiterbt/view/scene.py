"""What the page draws once per run: the tree, the room, the robot and the glass, as JSON.

:func:`scene` turns a run that is about to start into one JSON-ready mapping; the page lays
the tree out and draws the room from it, and every later frame (:mod:`waiterbt.view.recorder`)
only moves things in it. Nodes are numbered as :func:`~waiterbt.runtime.transitions.tree_nodes`
numbers them (depth-first pre-order from 1, the uids of ``--record`` and ``--btlog``), so a
transition's uid names the node the page drew. Places are in the world file's frame (``map``);
the robot's odometry (the start frame) is moved there by the world's start.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from waiterbt.mission.model import NodeSpec
from waiterbt.nodes.estop_guard import EstopGuard
from waiterbt.runtime.transitions import tree_nodes

if TYPE_CHECKING:
    import py_trees

    from waiterbt.robot.profile import RobotProfile
    from waiterbt.runtime.runner import Run
    from waiterbt.world.model import World

#: the share of the freeboard ``waiterbt tune`` keeps free (docs/tuning.md): drawn on the glass
SLOSH_MARGIN = 0.5


def scene(run: Run) -> dict[str, Any]:
    """The ``scene`` message of a run whose driver is open (``docs/view.md``); the hub
    numbers it (its ``generation``: the how-many-th run of this ``waiterbt view``).

    Args:
        run: the run, opened (its driver exists: the page needs to know if it simulates).

    Returns:
        A JSON-ready mapping: ``mission``, ``tree``, ``world``, ``robot``, ``glass``.
    """
    sim = run.sim is not None
    world = run.world if sim else None
    mission = run.mission
    return {
        "type": "scene",
        "mission": {
            "name": mission.name,
            "source": mission.source,
            "description": mission.description,
            "seed": run.seed,
            "driver": run.driver_name,
            "tick_hz": mission.tick_hz,
            "duration_s": _number(run.duration_s),
            "speed": run.options.speed,
        },
        "sim": sim,
        "tree": tree_json(run.tree, mission.tree),
        "world": world_json(world, _zones(run.tree)),
        "robot": robot_json(run.robot),
        "glass": {
            "freeboard_m": run.robot.glass.freeboard_m,
            "margin": SLOSH_MARGIN,
        },
    }


def tree_json(root: py_trees.behaviour.Behaviour, spec: NodeSpec | None) -> list[dict[str, Any]]:
    """Every node of the built tree in uid order, with its mission type and parameters.

    The built tree and the mission's tree of :class:`NodeSpec` are walked side by side in
    pre-order (a mission node builds exactly one behaviour); a node that has no spec (a tree
    built by hand) gets its class name as type and no parameters.
    """
    specs = list(spec.walk()) if spec is not None else []
    nodes = tree_nodes(root)
    paired = len(specs) == len(nodes) and all(s.name == n.name for s, n in zip(specs, nodes))
    out = []
    for i, node in enumerate(nodes):
        b = node.behaviour
        entry: dict[str, Any] = {
            "uid": node.uid,
            "parent": node.parent,
            "name": node.name,
            "type": type(b).__name__,
            "kind": "leaf" if not b.children else "composite",
            "params": [],
        }
        if paired:
            s = specs[i]
            entry["type"] = s.type
            entry["kind"] = s.node_type.kind
            entry["params"] = params_json(s)
            entry["at"] = str(s.mark)
            if s.via:
                entry["via"] = list(s.via)
        out.append(entry)
    return out


def params_json(spec: NodeSpec) -> list[list[Any]]:
    """``[name, value as text with its unit, written in the mission?]`` per parameter."""
    out = []
    for key, value in spec.params.items():
        given = spec.marks.given(key)
        if not given and value in (None, ()):
            continue
        out.append([key, spec.param_text(key), given])
    return out


def world_json(world: World | None, zones: Iterable[tuple[float, ...]]) -> dict[str, Any]:
    """The room in the map frame: walls, boxes, tables, goals, keep-out zones, the start.

    ``zones`` are the e-stop guards' keep-out boxes ``(x0, y0, x1, y1)`` in the odometry
    frame (as missions write them); they are moved to the map by the world's start.
    """
    from waiterbt.world.shapes import Table, Wall

    if world is None:
        zone_list = [list(z) for z in zones]
        return {"name": "", "room": None, "walls": [], "boxes": [], "tables": [],
                "goals": [], "keep_out": zone_list, "start": [0.0, 0.0]}  # fmt: skip
    sx, sy = world.start
    boxes, tables = [], []
    for obj in world.objects:
        if isinstance(obj, Table):
            tables.append(
                {"at": list(obj.center), "r": obj.radius, "name": obj.name, "black": obj.black}
            )
        elif not isinstance(obj, Wall):  # boxes, polygons and any other solid: its outline
            corners = [[round(x, 4), round(y, 4)] for x, y in obj.polygon()]
            boxes.append({"corners": corners, "name": obj.name, "black": obj.black})
    return {
        "name": world.name,
        "room": list(world.room) if world.room is not None else None,
        "walls": [[*a, *b, w.black] for w in world.walls() for a, b in w.segments()],
        "boxes": boxes,
        "tables": tables,
        "goals": [list(g) for g in world.goals],
        "keep_out": [[x0 + sx, y0 + sy, x1 + sx, y1 + sy] for x0, y0, x1, y1 in zones],
        "start": [sx, sy],
    }


def robot_json(robot: RobotProfile) -> dict[str, Any]:
    """The robot's disc and its IR array (bearings in degrees, counter-clockwise from x)."""
    ir = robot.ir
    return {
        "name": robot.name,
        "radius_m": robot.radius_m,
        "bearings_deg": list(ir.bearings_deg),
        "fov_deg": ir.fov_deg,
        "min_range_m": ir.min_range_m,
        "max_range_m": ir.max_range_m,
    }


def _zones(root: py_trees.behaviour.Behaviour) -> list[tuple[float, ...]]:
    return [tuple(z) for b in root.iterate() if isinstance(b, EstopGuard) for z in b.zones]


def _number(value: float | None) -> float | None:
    return None if value is None or not math.isfinite(value) else value
