"""Tree-wide checks: rules between nodes, and between nodes and the mission's limits.

- A node's ``speed`` may not exceed ``limits.speed`` (error).
- An e-stop range must be below every cruise's dock range, and a dock's ``stop_at`` must end
  outside it: otherwise the robot e-stops where it should dock (errors).
- The mission's speed must be stoppable within each e-stop range with the emergency limits
  and 0.1 s latency (docs/motion.md#stopping-distances-with-latency; a warning), and within
  the robot's max speed.
- An ``estop_guard`` only protects when it is re-checked every tick: first in a reactive
  ``selector`` (a warning otherwise).
- A ``restart``-mode guard starts the work over by ending its selector with SUCCESS, so
  something above it must repeat (a ``repeat``): otherwise the first e-stop ends the whole
  mission as a success with the route not done (a warning naming ``mode: resume``).
- ``navigate``, ``seek_guest`` and ``guest_ahead`` need a map (a ``world:`` or ``map:``).
- Every place a ``navigate`` names must exist in the robot's map (the mission's ``map:``
  or ``world:`` file) and be reachable from the robot's start; every point must be free
  (:func:`check_navigation`, ``docs/navigation.md``).
"""

from __future__ import annotations

from pathlib import Path

from waiterbt.core.errors import Diagnostics, Mark
from waiterbt.core.params import did_you_mean
from waiterbt.mission.model import NodeSpec
from waiterbt.motion.limits import Limits, stopping_distance
from waiterbt.robot.profile import RobotProfile
from waiterbt.world.model import World
from waiterbt.world.places import NavMap

#: Time between a reading below the e-stop range and the first braking command (s).
ESTOP_LATENCY_S = 0.1


def check_tree(
    tree: NodeSpec,
    limits: Limits,
    emergency: Limits,
    robot: RobotProfile | None,
    marks: dict[str, Mark],
    diags: Diagnostics,
) -> None:
    """Report every cross-node problem of ``tree`` under the mission's limits."""
    nodes = list(tree.walk())
    _speeds(nodes, limits, diags)
    estops = [n for n in nodes if n.type == "estop_guard"]
    for estop in estops:
        _estop_vs_dock(estop, nodes, diags)
        _stoppable(estop, limits, emergency, diags)
    _placement(tree, diags)
    _restart_repeated(tree, diags)
    if robot is not None and limits.speed > robot.max_speed:
        diags.warning(
            marks["limits.speed"],
            f"limits.speed {limits.speed:g} m/s is above the robot's max speed"
            f" {robot.max_speed:g} m/s ({robot.name})",
        )
    if emergency.accel < limits.accel or emergency.jerk < limits.jerk:
        diags.warning(
            marks["limits.emergency"],
            "the emergency limits are softer than the mission's own limits",
            "an emergency stop should brake at least as hard as a normal one",
        )


def _speeds(nodes: list[NodeSpec], limits: Limits, diags: Diagnostics) -> None:
    for node in nodes:
        speed = node.params.get("speed")
        if isinstance(speed, float) and speed > limits.speed:
            diags.error(
                node.marks.of("speed"),
                f"speed {speed:g} m/s of '{node.name}' is above limits.speed {limits.speed:g} m/s",
                "raise limits.speed or lower this speed",
            )


def _estop_vs_dock(estop: NodeSpec, nodes: list[NodeSpec], diags: Diagnostics) -> None:
    range_m = estop.params["range"]
    for node in nodes:
        if node.type == "cruise" and range_m >= node.params["dock_range"]:
            diags.error(
                estop.marks.of("range"),
                f"e-stop range {range_m:g} m is not below the dock range"
                f" {node.params['dock_range']:g} m of '{node.name}' (line {node.mark.line})",
                "the robot would e-stop before it docks",
            )
            return
        gap = node.params.get("gap") if node.type == "navigate" else None
        if gap is not None and isinstance(node.params["to"], str) and gap <= range_m:
            diags.error(
                node.marks.of("gap"),
                f"'{node.name}' would end {gap:g} m from '{node.params['to']}', inside the"
                f" e-stop range {range_m:g} m of '{estop.name}' (line {estop.mark.line})",
                "the gap must be larger than the e-stop range",
            )
            return
        stop_at = node.params.get("stop_at") if node.type == "dock" else None
        if stop_at is not None and stop_at <= range_m:
            diags.error(
                node.marks.of("stop_at"),
                f"'{node.name}' would stop {stop_at:g} m from the obstacle, inside the e-stop"
                f" range {range_m:g} m of '{estop.name}' (line {estop.mark.line})",
                "stop_at must be larger than the e-stop range",
            )


def _stoppable(estop: NodeSpec, limits: Limits, emergency: Limits, diags: Diagnostics) -> None:
    speed, range_m = limits.speed, estop.params["range"]
    if estop.params["stop"] == "hard":
        need = speed * ESTOP_LATENCY_S
        how = "a hard stop"
    else:
        need = stopping_distance(speed, emergency.accel, emergency.jerk, ESTOP_LATENCY_S)
        how = f"emergency limits {emergency.accel:g} m/s², {emergency.jerk:g} m/s³"
    if need > range_m:
        diags.warning(
            estop.marks.of("range"),
            f"at {speed:g} m/s the robot needs {need:.3f} m to stop ({how},"
            f" {ESTOP_LATENCY_S:g} s latency) but the e-stop range is {range_m:g} m",
            "lower limits.speed, raise the range or harden limits.emergency",
        )


def _placement(tree: NodeSpec, diags: Diagnostics) -> None:
    stack: list[tuple[NodeSpec, NodeSpec | None]] = [(tree, None)]
    while stack:
        node, parent = stack.pop()
        stack.extend((child, node) for child in node.children)
        if node.type != "estop_guard":
            continue
        # restart/resume guards sit first in a reactive selector; abort guards first in a
        # reactive sequence (they return SUCCESS while the way is clear)
        wanted = "reactive_sequence" if node.params.get("mode") == "abort" else "selector"
        if parent is None or parent.type != wanted or parent.children[0] is not node:
            diags.warning(
                node.mark,
                f"'{node.name}' is not the first child of a (reactive) {wanted}, so it is not"
                " checked on every tick",
                f"{wanted}: [estop_guard: {{...}}, sequence: [...]]",
            )


def _restart_repeated(tree: NodeSpec, diags: Diagnostics) -> None:
    """A restart-mode guard with no ``repeat`` above it ends the mission at its first e-stop."""
    stack: list[tuple[NodeSpec, bool]] = [(tree, False)]
    while stack:
        node, repeated = stack.pop()
        repeated = repeated or node.type == "repeat"
        stack.extend((child, repeated) for child in node.children)
        if node.type == "estop_guard" and node.params.get("mode") == "restart" and not repeated:
            diags.warning(
                node.mark,
                f"'{node.name}' is in mode restart, but nothing above it repeats: the first"
                " e-stop ends the mission as a success with the rest not done",
                "a route wants 'mode: resume' (the interrupted step goes on when the way is"
                " clear); a roam wants the selector inside a 'repeat'",
            )


#: node types whose ``to`` names a place of the map
PLACE_NODES = ("navigate",)
#: node types that need the robot's map (and the nav extra)
MAP_NODES = ("navigate", "seek_guest", "guest_ahead")


def check_navigation(
    tree: NodeSpec,
    map_path: Path | None,
    nav_world: World | None,
    robot: RobotProfile,
    diags: Diagnostics,
) -> None:
    """Report map-using nodes without a map, and unknown and unreachable places of every
    ``navigate`` in ``tree``.

    ``map_path`` is the map's file (the ``map:``, else the ``world:``; None: no map) and
    ``nav_world`` its static objects as the loader read them (None: the file had problems,
    reported where it was loaded)."""
    users = [n for n in tree.walk() if n.type in MAP_NODES]
    if not users:
        return
    if map_path is None:
        for node in users:
            diags.error(
                node.mark,
                f"'{node.name}' needs a map",
                "give the mission a 'world:' or 'map:' file",
            )
        return
    try:
        import networkx  # noqa: F401 - the nav extra
        import shapely  # noqa: F401
    except ImportError:
        for node in users:
            diags.error(
                node.mark, f"'{node.name}' needs the nav extra", "pip install 'waiterbt[nav]'"
            )
        return
    nodes = [n for n in users if n.type in PLACE_NODES]
    if not nodes:
        return
    from waiterbt.nav.goals import goal_candidates
    from waiterbt.nav.planner import PathPlanner

    if nav_world is None:
        return  # the world's own problems are reported where it is loaded
    nav_map = NavMap(nav_world)
    planners: dict[float, PathPlanner] = {}
    start = nav_map.start
    for node in nodes:
        to, at = node.params["to"], node.marks.of("to")
        if isinstance(to, str) and nav_map.place(to) is None:
            names = nav_map.names()
            hint = did_you_mean(to, names) or ("places: " + ", ".join(names) if names else None)
            diags.error(at, f"unknown place '{to}' in the map {map_path.name}", hint)
            continue
        inflate = robot.radius_m + node.params["clearance"]
        planner = planners.get(inflate)
        if planner is None:
            planner = planners[inflate] = PathPlanner(nav_map.world, inflate)
        where = to if isinstance(to, str) else f"[{to[0]:g}, {to[1]:g}]"
        goals = goal_candidates(
            nav_map, planner, to, node.params["side"], start, node.params["gap"], robot
        )
        if not goals or not planner.is_free(goals[0]):
            diags.error(
                at,
                f"'{where}' has no free spot for the robot (radius {robot.radius_m:g} m,"
                f" clearance {node.params['clearance']:g} m) in the map {map_path.name}",
            )
        elif all(planner.plan(start, g) is None for g in goals[:6]):
            diags.error(
                at,
                f"'{where}' cannot be reached from the robot's start"
                f" ({start[0]:g}, {start[1]:g}) in the map {map_path.name}",
                "lower the clearance, or move the furniture apart",
            )
