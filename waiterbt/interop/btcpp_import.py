"""BehaviorTree.CPP v4 XML -> a waiterbt mission (``waiterbt import tree.xml -o mission.yaml``).

The main ``<BehaviorTree>`` becomes ``tree:``; every other one used through ``<SubTree>``
becomes a ``define:`` whose parameters are the ports its body reads (``range="{range}"`` ->
``range: $range``), declared from the ``<TreeNodesModel>`` when it describes them, else from
the parameter they set. What waiterbt cannot express is refused at its ``FILE:LINE:COL``:
blackboard remappings outside a subtree body (waiterbt parameters are fixed values), BT.CPP's
scripted pre/post-conditions (``_while``, ``_onSuccess`` ...), ``_autoremap``, node IDs with
no waiterbt equivalent (with a "did you mean"). Port values are checked like mission values.
The mapping is in ``docs/interop.md``.
"""

from __future__ import annotations

import json
import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from waiterbt.bt.registry import NodeType, Registry
from waiterbt.core.errors import Diagnostics, InvalidFile, Mark
from waiterbt.core.params import REQUIRED, Param, did_you_mean
from waiterbt.core.shipped import is_name, locate
from waiterbt.interop import btcpp
from waiterbt.interop.safexml import XmlDoc, parse_file
from waiterbt.mission.library import PARAM_KINDS
from waiterbt.mission.syntax import MissionReader
from waiterbt.plugins import default_registry

_REMAP = re.compile(r"^\{([A-Za-z_][A-Za-z0-9_]*)\}$")
_KIND_OF_TYPE = {"double": "float", "float": "float", "int": "int", "bool": "bool"}
_GENERIC = ("Action", "Condition", "Control", "Decorator")
_SUBTREE_SPECIAL = ("ID", "name", "_autoremap")


@dataclass
class _Define:
    """One ``<BehaviorTree>`` used as a subtree: its waiterbt name and parameters."""

    tree_id: str
    name: str
    element: ET.Element | None
    declared: dict[str, Param] = field(default_factory=dict)  # from the TreeNodesModel
    doc: dict[str, str] = field(default_factory=dict)
    description: str = ""
    inferred: dict[str, Param] = field(default_factory=dict)  # from the parameters they set
    body: Any = None
    done: bool = False

    def param(self, name: str) -> Param | None:
        return self.declared.get(name) or self.inferred.get(name)


@dataclass
class Importer:
    """Converts one parsed XML document; problems go to ``diags``."""

    doc: XmlDoc
    registry: Registry
    diags: Diagnostics = field(default_factory=Diagnostics)
    defines: dict[str, _Define] = field(default_factory=dict)
    order: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.ids = btcpp.id_table(self.registry)
        self.reader = MissionReader(self.diags)

    def error(self, mark: Mark, message: str, hint: str | None = None) -> None:
        self.diags.error(mark, message, hint)

    # -- the document ------------------------------------------------------------------------

    def mission(self, out_dir: Path) -> dict[str, Any] | None:
        """The mission as a plain YAML-ready mapping, or None after errors."""
        root = self.doc.root
        if root.tag != "root":
            self.error(self.doc.mark(root), f"the document element is <{root.tag}>, not <root>")
            return None
        fmt = root.get("BTCPP_format")
        if fmt is not None and fmt != btcpp.BTCPP_FORMAT:
            self.error(
                self.doc.mark(root, "BTCPP_format"),
                f"BTCPP_format {fmt} is not supported; only version 4",
                "convert the file with BT.CPP's v3 -> v4 script",
            )
            return None
        trees: dict[str, ET.Element] = {}
        for child in root:
            if child.tag == "BehaviorTree":
                tree_id = child.get("ID", "")
                if tree_id in trees:
                    self.error(self.doc.mark(child, "ID"), f"BehaviorTree '{tree_id}' twice")
                trees[tree_id] = child
            elif child.tag == "include":
                self.error(
                    self.doc.mark(child),
                    "<include> is not followed",
                    "put every BehaviorTree in one file",
                )
            elif child.tag not in ("TreeNodesModel", btcpp.MISSION_TAG):
                self.error(self.doc.mark(child), f"unexpected <{child.tag}> in <root>")
        if not trees:
            self.error(self.doc.mark(root), "no <BehaviorTree> in the file")
            return None
        main_id = root.get("main_tree_to_execute") or next(iter(trees))
        if main_id not in trees:
            self.error(
                self.doc.mark(root, "main_tree_to_execute"),
                f"main_tree_to_execute names '{main_id}', which is not a BehaviorTree here",
                did_you_mean(main_id, trees),
            )
            return None
        for tree_id, element in trees.items():
            if tree_id != main_id:
                self.defines[tree_id] = _Define(tree_id, _define_name(tree_id), element)
        self._models(root.find("TreeNodesModel"))
        out = self._settings(root.find(btcpp.MISSION_TAG), main_id, out_dir)
        tree = self._tree(trees[main_id], None)
        if tree is None or self.diags.errors:
            return None
        if self.order:
            out["define"] = {
                self.defines[t].name: self._define_yaml(self.defines[t]) for t in self.order
            }
        out["tree"] = tree
        return out

    def _tree(self, element: ET.Element, define: _Define | None) -> Any:
        children = list(element)
        if len(children) != 1:
            self.error(
                self.doc.mark(element),
                f"<BehaviorTree> must have exactly one child, has {len(children)}",
            )
            return None
        return self._node(children[0], define)

    # -- nodes -------------------------------------------------------------------------------

    def _node(self, element: ET.Element, define: _Define | None) -> Any:
        if element.tag == "SubTree":
            return self._use(element, define)
        tag = element.get("ID") if element.tag in _GENERIC else element.tag
        mark = self.doc.mark(element)
        if not tag:
            self.error(mark, f"<{element.tag}> needs an ID attribute")
            return None
        type_name = self.ids.get(tag) or (tag if tag in self.registry else None)
        if type_name is None:
            self._unknown(tag, mark)
            for child in element:  # every problem in one pass: the nodes under it too
                self._node(child, define)
            return None
        node_type = self.registry.types[type_name]
        if element.tag == "Condition" and not node_type.condition:
            self.error(
                mark,
                f"<Condition ID=\"{tag}\">: '{type_name}' is not a condition (it acts)",
                f'write <Action ID="{tag}"/> or <{tag}/>',
            )
            return None
        attrs = self._attributes(
            element, tag, ("ID", "name") if element.tag in _GENERIC else ("name",)
        )
        params = self._params(element, node_type, tag, attrs, define)
        children = [self._node(child, define) for child in element]
        if params is None or any(c is None for c in children):
            return None
        return self._shape(element, node_type, tag, params, children)

    def _unknown(self, tag: str, mark: Mark) -> None:
        if tag in btcpp.OTHER_BUILTINS:
            hints = {
                "Timeout": "waiterbt's MissionTimeout (timeout) counts mission-clock seconds",
                "SequenceWithMemory": "Sequence (waiterbt sequence) resumes at the running child",
                "AlwaysSuccess": "invert a failing node, or drop the node",
            }
            self.error(
                mark,
                f"BT.CPP's '{tag}' has no waiterbt equivalent",
                hints.get(tag, "see docs/interop.md for the node types waiterbt maps"),
            )
            return
        hint = did_you_mean(tag, [*self.ids, *self.registry.names()])
        self.error(mark, f"unknown node ID '{tag}'", hint or "'waiterbt nodes' lists them")

    def _attributes(
        self, element: ET.Element, tag: str, special: tuple[str, ...]
    ) -> dict[str, str]:
        """The port attributes of ``element``; refuses scripts and reserved ``_`` attributes."""
        out: dict[str, str] = {}
        for key, value in element.attrib.items():
            if key in special or key in btcpp.IGNORED_ATTRIBUTES:
                continue
            mark = self.doc.mark(element, key)
            if key in btcpp.SCRIPT_ATTRIBUTES:
                self.error(
                    mark,
                    f"pre/post-condition '{key}' on <{tag}> cannot be expressed in waiterbt",
                    "model the condition as a node: a guard decorator or a selector",
                )
            elif key == "_autoremap":
                if value.strip().lower() not in ("false", "0"):
                    self.error(
                        mark,
                        "'_autoremap' (blackboard auto-remapping) cannot be expressed",
                        "pass each port as an attribute of the <SubTree>",
                    )
            elif key.startswith("_"):
                self.error(mark, f"unknown reserved attribute '{key}' on <{tag}>")
            else:
                out[key] = value
        return out

    def _params(
        self,
        element: ET.Element,
        node_type: NodeType,
        tag: str,
        attrs: dict[str, str],
        define: _Define | None,
    ) -> dict[str, Any] | None:
        before = len(self.diags.errors)
        params: dict[str, Any] = {}
        if node_type.name == "parallel":
            attrs = self._parallel(element, tag, attrs, params)
        elif node_type.name in ("repeat", "retry"):
            attrs = self._count(element, node_type, tag, attrs, params, define)
        by_name = {p.name: p for p in node_type.params}
        for key, text in attrs.items():
            mark = self.doc.mark(element, key)
            param = by_name.get(key)
            if param is None or (key in params):
                self.error(
                    mark,
                    f"<{tag}> has no port '{key}'",
                    did_you_mean(key, by_name) or _known(by_name),
                )
                continue
            value = self._port_value(text, param, mark, define, f"'{key}'")
            if value is not _BAD:
                params[key] = value
        if len(self.diags.errors) > before:
            return None
        return params

    def _parallel(
        self, element: ET.Element, tag: str, attrs: dict[str, str], params: dict[str, Any]
    ) -> dict[str, str]:
        rest = dict(attrs)
        if tag == btcpp.PARALLEL_ALL.btcpp:
            params["synchronise"] = False
            return rest
        children = len(list(element))
        success = rest.pop("success_count", "-1").strip()
        failure = rest.pop("failure_count", "1").strip()
        if failure != "1":
            self.error(
                self.doc.mark(element, "failure_count"),
                f"failure_count {failure}: waiterbt's parallel fails as soon as one child fails",
                'use failure_count="1"',
            )
        if success == "1" and children > 1:
            params["policy"] = "success_on_one"
        elif success in ("-1", str(children)):
            pass  # success_on_all, the default
        else:
            self.error(
                self.doc.mark(element, "success_count"),
                f"success_count {success} of {children} children has no waiterbt policy",
                "waiterbt's parallel succeeds on one child (1) or on all (-1)",
            )
        return rest

    def _count(
        self,
        element: ET.Element,
        node_type: NodeType,
        tag: str,
        attrs: dict[str, str],
        params: dict[str, Any],
        define: _Define | None,
    ) -> dict[str, str]:
        rest = dict(attrs)
        port = "num_cycles" if node_type.name == "repeat" else "num_attempts"
        if port not in rest:
            if node_type.name == "retry":
                self.error(self.doc.mark(element), f"<{tag}> needs '{port}'")
            return rest
        text = rest.pop(port).strip()
        mark = self.doc.mark(element, port)
        param = node_type.params[0]
        if text == "-1":
            if node_type.name == "retry":
                self.error(mark, "retrying without end has no waiterbt form", "give a count")
            else:
                params["count"] = "forever"
            return rest
        value = self._port_value(text, param, mark, define, f"'{port}'")
        if value is not _BAD:
            params["count"] = value
        return rest

    def _port_value(
        self, text: str, param: Param, mark: Mark, define: _Define | None, what: str
    ) -> Any:
        """A port's text as a checked YAML value (``{p}`` in a subtree body: ``$p``)."""
        remap = _REMAP.match(text.strip())
        if remap or ("{" in text and "}" in text):
            if remap is None:
                self.error(mark, f"{what}: '{text}' mixes text and a blackboard entry")
                return _BAD
            port = remap.group(1)
            if define is None:
                self.error(
                    mark,
                    f"{what}: blackboard remapping '{text}' cannot be expressed here",
                    "waiterbt parameters are fixed values; only a <SubTree> body may read "
                    "its own ports",
                )
                return _BAD
            if param.kind in ("list", "scalar") and port not in define.declared:
                self.error(
                    mark,
                    f"{what}: a {param.kind} parameter cannot be a subtree port",
                    "declare the port in the <TreeNodesModel> with a kind",
                )
                return _BAD
            define.inferred.setdefault(port, replace(param, default=REQUIRED, doc=""))
            return "$" + port
        raw = _raw(text, param)
        if raw is _BAD:
            self.error(mark, f"{what} must be {_want(param)}, not '{text}'")
            return _BAD
        value = self.reader.value(raw, param, mark, what)
        if value is None:
            return _BAD
        return _yaml_value(value)

    def _shape(
        self,
        element: ET.Element,
        node_type: NodeType,
        tag: str,
        params: dict[str, Any],
        children: list[Any],
    ) -> Any:
        mark = self.doc.mark(element)
        body: dict[str, Any] = {}
        name = element.get("name")
        if name is not None and name != tag and name.strip():
            body["name"] = name
        body.update(params)
        if node_type.kind == "leaf":
            if children:
                self.error(mark, f"<{tag}> is an action and takes no children")
                return None
            return {node_type.name: body} if body else node_type.name
        if node_type.kind == "decorator":
            if len(children) != 1:
                self.error(mark, f"<{tag}> takes exactly one child, has {len(children)}")
                return None
            body["child"] = children[0]
            return {node_type.name: body}
        if not children:
            self.error(mark, f"<{tag}> has no children")
            return None
        if not body:
            return {node_type.name: children}
        body["children"] = children
        return {node_type.name: body}

    # -- subtrees ----------------------------------------------------------------------------

    def _use(self, element: ET.Element, outer: _Define | None) -> Any:
        mark = self.doc.mark(element)
        tree_id = element.get("ID", "")
        define = self.defines.get(tree_id)
        if define is None:
            self.error(
                self.doc.mark(element, "ID") if tree_id else mark,
                f"<SubTree> names '{tree_id}', which is not a BehaviorTree in this file",
                did_you_mean(tree_id, self.defines),
            )
            return None
        if list(element):
            self.error(mark, "<SubTree> takes no children")
            return None
        if not define.done:
            self._convert(define, mark)
        if define.body is None:
            return None
        attrs = self._attributes(element, "SubTree", ("ID", "name"))
        body: dict[str, Any] = {}
        name = element.get("name")
        if name is not None and name.strip() and name != tree_id:
            body["name"] = name
        for key, text in attrs.items():
            amark = self.doc.mark(element, key)
            param = define.param(key)
            if param is None:
                self.error(
                    amark,
                    f"subtree '{tree_id}' has no port '{key}'",
                    did_you_mean(key, [*define.declared, *define.inferred]),
                )
                continue
            if not text.strip() and not param.required and param.default is None:
                continue  # an empty port of an optional parameter: the target's default
            value = self._port_value(text, param, amark, outer, f"'{key}'")
            if value is not _BAD:
                body[key] = value
        for key in [*define.declared, *define.inferred]:
            param = define.param(key)
            if param is not None and param.required and key not in attrs:
                self.error(
                    mark,
                    f"<SubTree ID=\"{tree_id}\"> does not set port '{key}', which its body reads",
                )
        return {define.name: body} if body else define.name

    def _convert(self, define: _Define, mark: Mark) -> None:
        define.done = True
        if define.element is None:
            return
        if define.name in self.registry:
            self.error(mark, f"subtree '{define.tree_id}' has the name of a node type")
            return
        define.body = self._tree(define.element, define)
        if define.body is not None:
            self.order.append(define.tree_id)

    def _define_yaml(self, define: _Define) -> dict[str, Any]:
        params: dict[str, Any] = {}
        for name in [*define.declared, *(n for n in define.inferred if n not in define.declared)]:
            param = define.param(name)
            assert param is not None
            decl: dict[str, Any] = {}
            kind = param.kind if param.kind in PARAM_KINDS else "str"
            if kind != "float":
                decl["type"] = kind
            if param.unit and kind in ("float", "vec2"):
                decl["unit"] = param.unit
            for bound in ("min", "max"):
                value = getattr(param, bound)
                if value is not None:
                    decl[bound] = value
            if kind == "choice":
                decl["choices"] = list(param.choices)
            if not param.required:
                decl["default"] = _yaml_value(param.default)
            if define.doc.get(name):
                decl["doc"] = define.doc[name]
            params[name] = decl
        out: dict[str, Any] = {}
        if define.description:
            out["description"] = define.description
        if params:
            out["params"] = params
        out["tree"] = define.body
        return out

    def _models(self, models: ET.Element | None) -> None:
        if models is None:
            return
        for model in models:
            if model.tag != "SubTree" or model.get("ID") not in self.defines:
                continue
            define = self.defines[model.get("ID", "")]
            for port in model:
                if port.tag == "description":
                    define.description = (port.text or "").strip()
                    continue
                if port.tag != "input_port" or not port.get("name"):
                    continue
                param = self._declaration(port)
                if param is not None:
                    define.declared[param.name] = param
                    define.doc[param.name] = (port.text or "").strip()

    def _declaration(self, port: ET.Element) -> Param | None:
        """A subtree port of the model as a define parameter (``kind``, ``unit`` ...)."""
        name = port.get("name", "")
        kind = port.get("kind") or _KIND_OF_TYPE.get(port.get("type", ""), "str")
        if kind not in PARAM_KINDS:
            self.error(
                self.doc.mark(port, "kind"), f"port kind '{kind}' is not one of {PARAM_KINDS}"
            )
            return None
        bounds: dict[str, float | None] = {}
        for bound in ("min", "max"):
            text = port.get(bound)
            try:
                bounds[bound] = float(text) if text is not None else None
            except ValueError:
                self.error(self.doc.mark(port, bound), f"'{bound}' must be a number, not '{text}'")
                return None
        param = Param(
            name,
            kind,
            port.get("unit") or None,
            REQUIRED,
            min=bounds["min"],
            max=bounds["max"],
            choices=tuple(c for c in (port.get("choices") or "").split(";") if c),
        )
        if port.get("optional") == "true":
            return replace(param, default=None)
        default = port.get("default")
        if default is None:
            return param
        mark = self.doc.mark(port, "default")
        value = self._port_value(default, param, mark, None, f"default of '{name}'")
        return None if value is _BAD else replace(param, default=value)

    # -- top-level settings ------------------------------------------------------------------

    def _settings(self, element: ET.Element | None, main_id: str, out_dir: Path) -> dict[str, Any]:
        if element is None:
            return {"mission": main_id}
        out: dict[str, Any] = {"mission": element.get("name") or main_id}
        if element.get("description"):
            out["description"] = element.get("description")
        numbers = {"tick_hz": "tick_hz", "duration": "duration", "seed": "seed"}
        for attr, key in numbers.items():
            if element.get(attr) is not None:
                out[key] = self._number(element, attr, integer=attr == "seed")
        for attr in ("profile", "planar"):
            if element.get(attr):
                out[attr] = element.get(attr)
        for attr in ("robot", "world", "map"):
            text = element.get(attr)
            if not text:
                continue
            found = locate(attr, text, Path(self.doc.file).parent)
            if found.path is None:  # reported at the XML, where it is written
                self.error(self.doc.mark(element, attr), found.message, found.hint)
            elif is_name(text):
                out[attr] = text  # a shipped file, by name: the same wherever the mission goes
            else:  # a path relative to the XML file: rewritten relative to the mission
                target = found.path.resolve()
                out[attr] = Path(os.path.relpath(target, out_dir.resolve())).as_posix()
        limits: dict[str, Any] = {}
        for key in ("speed", "accel", "jerk"):
            if element.get(f"limits.{key}") is not None:
                limits[key] = self._number(element, f"limits.{key}")
        if element.get("limits.profile") is not None:  # s-curve | slosh, checked by the loader
            limits["profile"] = element.get("limits.profile")
        emergency = {
            key: self._number(element, f"limits.emergency.{key}")
            for key in ("accel", "jerk")
            if element.get(f"limits.emergency.{key}") is not None
        }
        if emergency:
            limits["emergency"] = emergency
        if limits:
            out["limits"] = limits
        seed = {
            key: self._number(element, f"seed_profile.{key}")
            for key in ("step", "accel_period", "decel_period")
            if element.get(f"seed_profile.{key}") is not None
        }
        if seed:
            out["seed_profile"] = seed
        known = {"name", "description", "profile", "planar", "robot", "world", "map", *numbers}
        for attr in element.attrib:
            if attr not in known and not attr.startswith(("limits.", "seed_profile.")):
                self.error(self.doc.mark(element, attr), f"unknown mission setting '{attr}'")
        return out

    def _number(self, element: ET.Element, attr: str, integer: bool = False) -> Any:
        text = element.get(attr, "")
        try:
            return int(text) if integer else float(text)
        except ValueError:
            self.error(self.doc.mark(element, attr), f"'{attr}' must be a number, not '{text}'")
            return None


class _Bad:
    def __repr__(self) -> str:
        return "<bad>"


_BAD: Any = _Bad()


def _known(by_name: dict[str, Param]) -> str | None:
    return ("ports: " + ", ".join(by_name)) if by_name else "it takes no ports"


def _want(param: Param) -> str:
    return {
        "vec2": "two numbers 'x;y'",
        "list": "a JSON list",
        "bool": "true or false",
        "int": "a whole number",
        "count": "a whole number (-1: forever)",
    }.get(param.kind, "a value")


def _raw(text: str, param: Param) -> Any:
    """Port text as the YAML value a mission would hold, for the parameter checker."""
    kind = param.kind
    text = text.strip()
    if kind == "vec2":
        parts = [p.strip() for p in re.split(r"[;,]", text.strip("[] "))]
        return [_number_or_text(p) for p in parts] if len(parts) == 2 else _BAD
    if kind == "list":
        try:
            return json.loads(text)
        except json.JSONDecodeError:
            return _BAD
    if kind == "bool":
        return {"true": True, "false": False}.get(text.lower(), _BAD)
    if kind in ("int", "count"):
        if kind == "count" and text in ("-1", "forever"):
            return "forever"
        try:
            return int(text)
        except ValueError:
            return _BAD
    if kind == "float":
        return _number_or_text(text)
    if kind == "scalar":
        try:
            value = yaml.safe_load(text) if text else ""
        except yaml.YAMLError:
            return text
        return value if isinstance(value, (bool, int, float, str)) else text
    return text


def _number_or_text(text: str) -> Any:
    try:
        return float(text)
    except ValueError:
        return text  # "30 cm", "inf": the checker converts or reports it


def _yaml_value(value: Any) -> Any:
    if isinstance(value, tuple):
        return [_yaml_value(v) for v in value]
    if isinstance(value, list):
        return [_yaml_value(v) for v in value]
    return value


def _define_name(tree_id: str) -> str:
    """A BehaviorTree ID as a define name: ``MoveToTable`` -> ``move_to_table``."""
    if tree_id.isidentifier() and tree_id == tree_id.lower():
        return tree_id
    snake = re.sub(r"(?<=[a-z0-9])([A-Z])", r"_\1", tree_id)
    snake = re.sub(r"[^A-Za-z0-9_]+", "_", snake).strip("_").lower()
    return snake if snake and not snake[0].isdigit() else f"tree_{snake}"


# -- the command's work ------------------------------------------------------------------------


class _Dumper(yaml.SafeDumper):
    pass


def _float(dumper: yaml.SafeDumper, value: float) -> yaml.Node:
    if value != value or value in (float("inf"), float("-inf")):
        return dumper.represent_float(value)
    return dumper.represent_scalar("tag:yaml.org,2002:float", repr(value))


_Dumper.add_representer(float, _float)


def import_xml(path: str | Path, out: str | Path, registry: Registry | None = None) -> str:
    """The mission YAML text for the BT.CPP XML at ``path``, to be written at ``out``.

    Raises:
        InvalidFile: the XML is unsafe or malformed, or cannot be expressed in waiterbt.
    """
    doc = parse_file(path)
    importer = Importer(doc, registry or default_registry())
    mission = importer.mission(Path(out).parent)
    if mission is None:
        raise InvalidFile(importer.diags.errors)
    body = yaml.dump(mission, Dumper=_Dumper, sort_keys=False, default_flow_style=None, width=100)
    return (
        f"# Imported from {Path(path).name} (BehaviorTree.CPP v4 XML) by waiterbt import.\n{body}"
    )
