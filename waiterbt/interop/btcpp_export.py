"""A checked mission -> BehaviorTree.CPP v4 XML (``waiterbt show --format btcpp``, ``export``).

The mission's tree becomes the main ``<BehaviorTree>``. A ``define:`` subtree whose
parameters only ever replace whole values (``range: $range``) becomes a ``<BehaviorTree>``
of its own, used through ``<SubTree ID=... range="0.3"/>``: its body reads ``range="{range}"``,
BT.CPP's port remapping. A subtree whose parameters are spliced into text or lists
(``by: [$dx, 0]``, ``name: leg $n``) has no BT.CPP form and is expanded inline at each use.
Node names are written only where the mission gave one (BT.CPP shows the ID otherwise), so
that importing the XML numbers unnamed nodes exactly as the mission did. The
``<TreeNodesModel>`` declares every node type used, with its ports; the mission's top-level
settings travel in a ``<WaiterbtMission>`` element, which BT.CPP ignores.
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from waiterbt.bt.registry import NodeType, Registry
from waiterbt.core.errors import Diagnostics, InvalidFile, Mark
from waiterbt.core.params import UNITS, Param
from waiterbt.core.shipped import shipped_name
from waiterbt.core.yamlio import MarkedMap, load_text, read_text
from waiterbt.interop import btcpp
from waiterbt.mission.library import Define, Library
from waiterbt.mission.model import Mission, NodeSpec
from waiterbt.mission.syntax import split_node
from waiterbt.plugins import default_registry

#: (node path, "" or the subtree an argument belongs to, parameter) -> "{port}"
Ports = dict[tuple[str, str, str], str]
_WHOLE = re.compile(r"^\$([A-Za-z_][A-Za-z0-9_]*)$")


@dataclass(frozen=True)
class Port:
    """A whole-value ``$param`` in a define's body, ``rel`` child indices below its root.

    ``target`` is None for a node parameter ``key``; for an argument ``key`` of a nested
    subtree use, it names that subtree.
    """

    rel: tuple[int, ...]
    key: str
    param: str
    target: str | None = None


@dataclass(frozen=True)
class Template:
    """How one define is exported: its ports, or None when it must be expanded inline."""

    define: Define
    ports: tuple[Port, ...] | None
    root_name: str | None  # the name its body's root is given in the define, if any


def mission_library(mission: Mission, registry: Registry) -> Library:
    """The definitions visible to ``mission`` (its own and included ones), re-read raw."""
    diags = Diagnostics()
    text = read_text(mission.source, diags)
    doc = load_text(text, mission.source, diags) if text is not None else None
    library = Library(registry, diags)
    if isinstance(doc, MarkedMap):
        library.collect(doc, mission.source)
    if diags.errors:
        raise InvalidFile(diags.errors)
    return library


def _has_dollar(raw: Any) -> bool:
    if isinstance(raw, str):
        return "$" in raw
    if isinstance(raw, dict):
        return any(_has_dollar(k) or _has_dollar(v) for k, v in raw.items())
    if isinstance(raw, list):
        return any(_has_dollar(v) for v in raw)
    return False


@dataclass
class _Analysis:
    """Finds the whole-value ports of every define (memoised)."""

    library: Library
    done: dict[str, Template] = field(default_factory=dict)

    def template(self, name: str) -> Template:
        if name not in self.done:
            define = self.library.defines[name]
            ports: list[Port] = []
            ok = self._node(define.body, (), ports)
            self.done[name] = Template(
                define, tuple(ports) if ok else None, _root_name(define.body)
            )
        return self.done[name]

    def _node(self, raw: Any, rel: tuple[int, ...], ports: list[Port]) -> bool:
        node = split_node(raw, Mark(""))
        if node is None or not isinstance(node.type, str):
            return False
        body = node.body
        if node.type in self.library.defines:
            ok = self.template(node.type).ports is not None
            if isinstance(body, dict):
                for key, value in body.items():
                    ok = self._value(rel, key, value, ports, node.type) and ok
            return ok
        node_type = self.library.registry.get(node.type)
        if node_type is None:
            return False
        ok = True
        children: list[Any] = []
        if isinstance(body, list):
            children = list(body)
        elif isinstance(body, dict):
            for key, value in body.items():
                if key == "children" and isinstance(value, list):
                    children = list(value)
                elif key == "child":
                    children = list(value) if isinstance(value, list) else [value]
                elif key != "name" and btcpp.port_name(node_type, str(key)) is None:
                    ok = ok and not _has_dollar(value)
                else:
                    ok = self._value(rel, key, value, ports, None) and ok
        for i, child in enumerate(children):
            ok = self._node(child, (*rel, i), ports) and ok
        return ok

    @staticmethod
    def _value(
        rel: tuple[int, ...], key: Any, value: Any, ports: list[Port], target: str | None
    ) -> bool:
        if key == "name":
            return not _has_dollar(value)
        found = _WHOLE.match(value) if isinstance(value, str) else None
        if found:
            ports.append(Port(rel, str(key), found.group(1), target))
            return True
        return not _has_dollar(value)


def _root_name(raw: Any) -> str | None:
    if isinstance(raw, MarkedMap) and len(raw) == 1:
        body = next(iter(raw.values()))
        if isinstance(body, dict) and isinstance(body.get("name"), str):
            return str(body["name"])
    return None


def _is_auto(name: str, label: str) -> bool:
    """True if ``name`` is what an unnamed node of ``label`` is called (``Move``, ``Move #2``)."""
    return re.fullmatch(re.escape(label) + r"( #\d+)?", name) is not None


def _find(spec: NodeSpec, rel: tuple[int, ...]) -> NodeSpec:
    for i in rel:
        spec = spec.children[i]
    return spec


def _abs(path: str, rel: tuple[int, ...]) -> str:
    return path + "".join(f".{i}" for i in rel)


@dataclass
class _Exporter:
    mission: Mission
    registry: Registry
    analysis: _Analysis
    subtrees: bool = True
    uids: bool = False
    trees: dict[str, ET.Element] = field(default_factory=dict)
    used: dict[str, NodeType] = field(default_factory=dict)
    subtree_models: dict[str, tuple[Template, NodeSpec]] = field(default_factory=dict)
    next_uid: int = 1

    # -- nodes -------------------------------------------------------------------------------

    def element(
        self, spec: NodeSpec, depth: int, ports: Ports, root_name: Any = None
    ) -> ET.Element:
        """The element of ``spec``, already inside ``depth`` of its ``via`` subtrees."""
        if len(spec.via) > depth:
            template = self.analysis.template(spec.via[depth])
            if self.subtrees and template.ports is not None:
                return self._subtree(spec, depth, template, ports)
            return self.element(spec, depth + 1, ports)
        node_type = spec.node_type
        tag = btcpp.node_id(node_type, dict(spec.params))
        attrs: dict[str, str] = {}
        if self.uids:  # a log's tree: every node by the name the run gives it
            attrs["name"] = spec.name
        elif root_name is not False:
            if isinstance(root_name, str):
                attrs["name"] = root_name
            elif not _is_auto(spec.name, node_type.label):
                attrs["name"] = spec.name
        if node_type.kind == "leaf":
            attrs.update(btcpp.leaf_ports(node_type.params, dict(spec.params)))
        else:
            attrs.update(btcpp.control_ports(node_type, dict(spec.params)))
        for key in node_type.params:
            remapped = ports.get((spec.path, "", key.name))
            port = btcpp.port_name(node_type, key.name)
            if remapped is not None and port is not None:
                attrs[port] = remapped
        self.used.setdefault(tag, node_type)
        element = self._new(tag, attrs)
        for child in spec.children:
            element.append(self.element(child, depth, ports))
        return element

    def _new(self, tag: str, attrs: dict[str, str]) -> ET.Element:
        if self.uids:
            attrs["_uid"] = str(self.next_uid)
            self.next_uid += 1
        return ET.Element(tag, attrs)

    def _subtree(
        self,
        spec: NodeSpec,
        depth: int,
        template: Template,
        outer: Ports,
    ) -> ET.Element:
        define = template.define
        attrs = {"ID": define.name}
        if not _is_auto(spec.name, define.label) and spec.name != template.root_name:
            attrs["name"] = spec.name
        for p in define.params:
            # no value (a null argument): "" -- BT.CPP wants every port of the model set
            attrs[p.name] = self._arg(spec, template, p.name, outer) or ""
        element = self._new("SubTree", attrs)
        if define.name not in self.trees:
            inner = {
                (_abs(spec.path, port.rel), port.target or "", port.key): "{" + port.param + "}"
                for port in template.ports or ()
            }
            self.trees[define.name] = ET.Element("BehaviorTree", {"ID": define.name})
            root = self.element(spec, depth + 1, inner, template.root_name or False)
            self.trees[define.name].append(root)
            self.subtree_models.setdefault(define.name, (template, spec))
        return element

    def _arg(self, spec: NodeSpec, template: Template, pname: str, outer: Ports) -> str | None:
        """Port text of argument ``pname`` of the use of ``template`` rooted at ``spec``."""
        given = outer.get((spec.path, template.define.name, pname))
        if given is not None:
            return given
        for port in template.ports or ():
            if port.param != pname:
                continue
            node = _find(spec, port.rel)
            if port.target is not None:
                return self._arg(node, self.analysis.template(port.target), port.key, outer)
            value = node.params.get(port.key)
            return None if value is None else btcpp.port_text(node.node_type, port.key, value)
        return None

    def target_param(self, spec: NodeSpec, template: Template, pname: str) -> Param | None:
        """The node parameter that argument ``pname`` of a use (rooted at ``spec``) sets."""
        for port in template.ports or ():
            if port.param != pname:
                continue
            node = _find(spec, port.rel)
            if port.target is not None:
                return self.target_param(node, self.analysis.template(port.target), port.key)
            return next((p for p in node.node_type.params if p.name == port.key), None)
        return None


# -- the document ----------------------------------------------------------------------------


def export_xml(
    mission: Mission,
    registry: Registry | None = None,
    *,
    subtrees: bool = True,
    uids: bool = False,
    base: str | Path | None = None,
) -> str:
    """``mission`` as a BT.CPP v4 XML document.

    Args:
        mission: a checked mission.
        registry: its node types (default: :func:`waiterbt.plugins.default_registry`).
        subtrees: write defines as ``<SubTree>`` where they can be (False: all inline).
        uids: number the nodes with ``_uid`` in depth-first pre-order from 1, name every
            node, and leave the mission settings out -- the tree of a ``.btlog``
            (see :mod:`.btlog`).
        base: the folder the XML will be read from; the robot, world and map files are
            written relative to it (default: the current folder), but a shipped one by its
            name (``ballroom``), so the XML names it wherever it is read.
    """
    registry = registry or default_registry()
    library = mission_library(mission, registry)
    exporter = _Exporter(mission, registry, _Analysis(library), subtrees, uids)
    main = exporter.element(mission.tree, 0, {})
    main_id = main_tree_id(mission.name, set(library.defines))
    attrs = {"BTCPP_format": btcpp.BTCPP_FORMAT}
    if not uids:
        attrs["main_tree_to_execute"] = main_id
    root = ET.Element("root", attrs)
    if not uids:
        root.append(mission_element(mission, Path(base) if base is not None else Path.cwd()))
    tree = ET.SubElement(root, "BehaviorTree", {"ID": main_id})
    if uids:
        tree.set("_fullpath", "")
    tree.append(main)
    for subtree in exporter.trees.values():
        root.append(subtree)
    root.append(_models(exporter))
    ET.indent(root, "  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def main_tree_id(name: str, taken: set[str]) -> str:
    """A BehaviorTree ID for the mission ``name`` that no define uses."""
    tree_id = re.sub(r"[^A-Za-z0-9_]+", "_", name).strip("_") or "main"
    while tree_id in taken:
        tree_id += "_main"
    return tree_id


def mission_element(mission: Mission, base: Path) -> ET.Element:
    """The mission's top-level settings as a ``<WaiterbtMission>`` element."""
    attrs = {"name": mission.name}
    if mission.description:
        attrs["description"] = mission.description
    attrs["tick_hz"] = btcpp.number(mission.tick_hz)
    if mission.duration_s is not None:
        attrs["duration"] = btcpp.number(mission.duration_s)
    # limits: {profile: slosh} is the optimal profile, shaped: written back as it was read
    attrs["profile"] = "optimal" if mission.profile == "slosh" else mission.profile
    attrs["planar"] = mission.planar
    attrs["seed"] = str(mission.seed)
    files = (
        ("robot", mission.robot_path),
        ("world", mission.world_path),
        ("map", mission.map_path),
    )
    for key, path in files:
        if path is not None:
            # a shipped file by its name (found wherever the XML goes), any other file by its
            # path relative to the folder the XML is written to
            attrs[key] = shipped_name(key, path) or _relative(path, base)
    limits, emergency = mission.limits, mission.emergency
    attrs["limits.speed"] = btcpp.number(limits.speed)
    attrs["limits.accel"] = btcpp.number(limits.accel)
    attrs["limits.jerk"] = btcpp.number(limits.jerk)
    if mission.profile == "slosh":
        attrs["limits.profile"] = "slosh"
    attrs["limits.emergency.accel"] = btcpp.number(emergency.accel)
    attrs["limits.emergency.jerk"] = btcpp.number(emergency.jerk)
    if mission.profile == "seed":
        seed = mission.seed_profile
        attrs["seed_profile.step"] = btcpp.number(seed.step)
        attrs["seed_profile.accel_period"] = btcpp.number(seed.accel_period_s)
        attrs["seed_profile.decel_period"] = btcpp.number(seed.decel_period_s)
    return ET.Element(btcpp.MISSION_TAG, attrs)


def _relative(path: Path, base: Path) -> str:
    return Path(os.path.relpath(path.resolve(), base.resolve())).as_posix()


_BUILTIN_PORTS = {
    "Parallel": (("success_count", "int", "-1"), ("failure_count", "int", "1")),
    "Repeat": (("num_cycles", "int", None),),
    "RetryUntilSuccessful": (("num_attempts", "int", None),),
}


def _models(exporter: _Exporter) -> ET.Element:
    """``<TreeNodesModel>``: every node type and subtree used, with its ports."""
    models = ET.Element("TreeNodesModel")
    for tag, node_type in sorted(exporter.used.items()):
        model = ET.SubElement(
            models, btcpp.category(node_type), {"ID": tag, "waiterbt": node_type.name}
        )
        if tag in _BUILTIN_PORTS:
            for name, kind, default in _BUILTIN_PORTS[tag]:
                port = ET.SubElement(model, "input_port", {"name": name, "type": kind})
                if default is not None:
                    port.set("default", default)
        elif tag != btcpp.PARALLEL_ALL.btcpp:
            for param in node_type.params:
                _port(model, param).text = btcpp.port_description(param)
        ET.SubElement(model, "description").text = node_type.summary
    for name, (template, spec) in exporter.subtree_models.items():
        model = ET.SubElement(models, "SubTree", {"ID": name})
        for param in template.define.params:
            target = exporter.target_param(spec, template, param.name)
            declared = _in_unit(param, target.unit if target is not None else None)
            port = _port(model, declared)
            port.set("kind", declared.kind)
            if declared.default is None:  # null: the target's own default
                port.set("optional", "true")
            if declared.choices:
                port.set("choices", ";".join(declared.choices))
            for bound in ("min", "max"):
                value = getattr(declared, bound)
                if value is not None:
                    port.set(bound, btcpp.number(value))
            port.text = declared.doc
        if template.define.description:
            ET.SubElement(model, "description").text = template.define.description
    return models


def _port(model: ET.Element, param: Param) -> ET.Element:
    port = ET.SubElement(model, "input_port", {"name": param.name, "type": btcpp.port_type(param)})
    default = btcpp.port_default(param)
    if default is not None:
        port.set("default", default)
    if param.unit:
        port.set("unit", param.unit)
    return port


def _in_unit(param: Param, unit: str | None) -> Param:
    """A define's parameter declared in ``unit`` (its target's unit): values converted."""
    if unit is None or param.unit is None or unit == param.unit:
        return param
    factor = UNITS[param.unit][1] / UNITS[unit][1]

    def scaled(value: Any) -> Any:
        if isinstance(value, float):
            return value * factor
        if isinstance(value, tuple):
            return tuple(v * factor for v in value)
        return value

    return replace(
        param,
        unit=unit,
        default=param.default if param.required else scaled(param.default),
        min=scaled(param.min),
        max=scaled(param.max),
    )
