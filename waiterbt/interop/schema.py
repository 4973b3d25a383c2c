"""JSON Schemas (draft 7) of mission files, world files and robot profiles, for editors.

Generated from the same :class:`~waiterbt.core.params.Param` declarations the loaders check
against, and for missions from the node registry (so plug-in nodes appear): every node type
with its parameters (type, unit as a pattern such as ``"30 cm"``, enum, minimum, default,
description), composites and decorators with ``children:``/``child:``, ``define:`` and
``include:``. The loaders stay the authority -- a schema cannot see cross-field rules
(``move`` takes ``by`` or ``to``), ranges of values written with a unit, or which subtrees an
``include:`` brings -- so a mission that has ``define:`` or ``include:`` may use any
snake_case node name; without them, only registered node types validate.

Node schemas come in three families: ``strict`` (registered types only), ``open`` (also
subtree uses) and ``template`` (inside a define's tree: any value may be a ``$param``).
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Iterable, Sequence
from typing import Any

from waiterbt.bt.registry import NodeType, Registry
from waiterbt.core.params import UNITS, Param
from waiterbt.mission.library import LIBRARY_KEYS, PARAM_KINDS
from waiterbt.mission.loader import EMERGENCY, LIMITS, SEED_PROFILE, TOP

DRAFT = "http://json-schema.org/draft-07/schema#"
KINDS = ("mission", "world", "robot")
FAMILIES = ("strict", "open", "template")
_NUMBER = r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?"
_ALIASES = {"m/s^2": ("m/s2", "m/s²"), "m/s^3": ("m/s3", "m/s³"), "deg": ("°",)}
_DOLLAR = {"type": "string", "pattern": r"\$[A-Za-z_]", "description": "a subtree parameter"}
_SNAKE = r"^[a-z_][a-z0-9_]*$"
#: the one number JSON Schema can tell is infinite: greater than the largest finite double
_INFINITY = {"type": "number", "exclusiveMinimum": sys.float_info.max}


def quantity_pattern(unit: str | None, infinite: bool = False) -> str:
    """A regex for a quantity written as text: ``"30 cm"`` for a length; ``"inf"`` too only
    where the parameter declares that it means something (``infinite``), as the loaders
    accept it (:class:`waiterbt.core.params.Param`)."""
    if unit is None:
        units: list[str] = []
    else:
        dimension = UNITS[unit][0]
        units = [u for u, (d, _) in UNITS.items() if d == dimension]
        units += [a for u in list(units) for a in _ALIASES.get(u, ())]
    suffix = ""
    if units:
        alternatives = "|".join(re.escape(u) for u in sorted(units, key=len, reverse=True))
        suffix = rf"\s*({alternatives})?"
    # the loader reads these words in any case (a JSON Schema pattern has no flags)
    words = "".join(f"|{_any_case(w)}" for w in ("inf", ".inf", "infinity")) if infinite else ""
    return rf"^\s*({_NUMBER}{suffix}{words})\s*$"


def _any_case(word: str) -> str:
    return "".join(f"[{c.lower()}{c.upper()}]" if c.isalpha() else re.escape(c) for c in word)


def _number(param: Param) -> dict[str, Any]:
    out: dict[str, Any] = {"type": "number"}
    if param.min is not None:
        out["exclusiveMinimum" if param.exclusive_min else "minimum"] = param.min
    if param.max is not None:
        out["maximum"] = param.max
    return out


def _quantity(param: Param) -> dict[str, Any]:
    text = {"type": "string", "pattern": quantity_pattern(param.unit, bool(param.infinite))}
    if param.unit:
        text["description"] = f"a number with a unit, e.g. '1 {param.unit}'"
    if param.infinite:  # YAML 1.1's .inf, .Inf, .INF: a float, above every finite one
        return {"anyOf": [_number(param), _INFINITY, text]}
    return {"anyOf": [_number(param), text]}


def value_schema(param: Param, template: bool = False) -> dict[str, Any]:
    """The schema of one parameter's value (``template``: a ``$param`` is allowed too)."""
    kind = param.kind
    if kind == "float":
        out = _quantity(param)
    elif kind == "int":
        out = {**_number(param), "type": "integer"}
    elif kind == "count":
        out = {"anyOf": [{**_number(param), "type": "integer"}, {"const": "forever"}]}
    elif kind == "bool":
        out = {"type": "boolean"}
    elif kind == "str":
        out = {"type": "string"}
    elif kind == "choice":
        out = {"enum": list(param.choices)}
    elif kind == "vec2":
        item = _quantity(param)
        if template:
            item = {"anyOf": [item, _DOLLAR]}
        out = {"type": "array", "items": item, "minItems": 2, "maxItems": 2}
    elif kind == "list":
        out = {"type": "array"}
    elif kind == "scalar":
        out = {"type": ["number", "string", "boolean"]}
    else:  # pragma: no cover - a new kind without a schema
        out = {}
    if template and kind not in ("str", "scalar"):
        out = {"anyOf": [out, _DOLLAR]}
    out["description"] = _describe(param)
    if not param.required and param.default is not None:
        default = _json_default(param.default)
        if default is not None:
            out["default"] = default
    return out


def _describe(param: Param) -> str:
    parts = [param.doc] if param.doc else []
    parts.append(param.type_text())
    parts.append(f"default: {param.default_text()}")
    return " -- ".join(parts)


def _json_default(value: Any) -> Any:
    if isinstance(value, float) and math.isinf(value):
        return None
    if isinstance(value, tuple):
        return [_json_default(v) for v in value]
    return value


def params_object(
    params: Sequence[Param],
    template: bool = False,
    extra: dict[str, Any] | None = None,
    required: Iterable[str] = (),
    description: str = "",
) -> dict[str, Any]:
    """An object schema of ``params`` (plus ``extra`` properties), closed to other keys."""
    props = {p.name: value_schema(p, template) for p in params}
    props.update(extra or {})
    out: dict[str, Any] = {"type": "object", "properties": props, "additionalProperties": False}
    need = [*required, *(p.name for p in params if p.required)]
    if need:
        out["required"] = need
    if description:
        out["description"] = description
    return out


# -- missions ----------------------------------------------------------------------------------


def _ref(name: str) -> dict[str, str]:
    return {"$ref": f"#/definitions/{name}"}


def _body(node_type: NodeType, family: str) -> dict[str, Any]:
    """The schema of what follows ``type:`` in a node of ``node_type``."""
    template = family == "template"
    node = _ref(f"node_{family}")
    name = {"type": "string", "description": "display name (default: the type's label)"}
    doc = f"{node_type.summary}\n\n{node_type.doc}".strip()
    if node_type.kind == "leaf":
        obj = params_object(node_type.params, template, {"name": name}, description=doc)
        if any(p.required for p in node_type.params):
            return obj
        return {"anyOf": [{"type": "null"}, obj], "description": doc}
    if node_type.kind == "composite":
        children = {"type": "array", "items": node, "minItems": 1}
        obj = params_object(
            node_type.params,
            template,
            {"name": name, "children": {**children, "description": "the children, in order"}},
            required=("children",),
        )
        return {"anyOf": [children, obj], "description": doc}
    one = {"type": "array", "items": node, "minItems": 1, "maxItems": 1}
    obj = params_object(
        node_type.params,
        template,
        {"name": name, "child": {**node, "description": "the one child"}},
        required=("child",),
    )
    return {"anyOf": [one, obj], "description": doc}


def _node(registry: Registry, family: str) -> dict[str, Any]:
    types = list(registry)
    bare = [t.name for t in types if t.kind == "leaf" and not any(p.required for p in t.params)]
    shaped: dict[str, Any] = {
        "type": "object",
        "minProperties": 1,
        "maxProperties": 1,
        "properties": {t.name: _ref(f"{family}.{t.name}") for t in types},
    }
    forms: list[dict[str, Any]] = [{"enum": bare}, shaped]
    if family == "strict":
        shaped["additionalProperties"] = False
    else:
        builtin = {"enum": [t.name for t in types]}
        args: dict[str, Any] = {"type": "object"}
        if family == "template":
            args = {"type": "object", "description": "arguments; '$param' values allowed"}
        shaped["propertyNames"] = {"pattern": _SNAKE}
        shaped["additionalProperties"] = {
            "anyOf": [{"type": "null"}, args],
            "description": "a subtree from 'define:' with its arguments",
        }
        forms.append({"type": "string", "pattern": _SNAKE, "not": builtin})
    return {
        "description": "a node: a type name, or {type: parameters}",
        "anyOf": forms,
    }


def _declaration() -> dict[str, Any]:
    return {
        "type": "object",
        "properties": {
            "type": {"enum": list(PARAM_KINDS), "default": "float", "description": "kind"},
            "unit": {"enum": list(UNITS), "description": "unit (float, vec2)"},
            "min": {"type": "number"},
            "max": {"type": "number"},
            "choices": {"type": "array", "items": {"type": "string"}},
            "doc": {"type": "string"},
            "default": {"description": "value when a use does not give one (null: the target's)"},
        },
        "additionalProperties": False,
        "description": "a subtree parameter: {type, unit, default, min, max, choices, doc}",
    }


def mission_schema(registry: Registry) -> dict[str, Any]:
    """The JSON Schema of a mission file, from ``registry``'s node types."""
    definitions: dict[str, Any] = {}
    for family in FAMILIES:
        definitions[f"node_{family}"] = _node(registry, family)
        for t in registry:
            definitions[f"{family}.{t.name}"] = _body(t, family)
    builtin = {"enum": registry.names()}
    definitions["define"] = {
        "type": "object",
        "properties": {
            "description": {"type": "string"},
            "params": {"type": "object", "additionalProperties": _declaration()},
            "tree": _ref("node_template"),
        },
        "required": ["tree"],
        "additionalProperties": False,
    }
    limits = params_object(
        LIMITS,
        extra={"emergency": params_object(EMERGENCY, description="emergency-stop limits")},
        description="motion limits of every node",
    )
    jerk = limits["properties"]["jerk"]
    limits["properties"]["jerk"] = {
        "anyOf": [{k: v for k, v in jerk.items() if k != "description"}, {"const": "slosh"}],
        "description": jerk["description"] + "; 'slosh': from the glass",
    }
    props: dict[str, Any] = {p.name: value_schema(p) for p in TOP}
    props.update(
        {
            "limits": limits,
            "seed_profile": params_object(SEED_PROFILE, description="profile: seed's rule"),
            "define": {
                "type": "object",
                "propertyNames": {"pattern": _SNAKE, "not": builtin},
                "additionalProperties": _ref("define"),
                "description": "named, parameterised subtrees, used like node types",
            },
            "include": {
                "anyOf": [{"type": "string"}, {"type": "array", "items": {"type": "string"}}],
                "description": "library files whose define: this mission uses",
            },
            "tree": {**_ref("node_open"), "description": "the behaviour tree"},
        }
    )
    return {
        "$schema": DRAFT,
        "title": "waiterbt mission",
        "description": "A waiterbt mission file, or an include-only library (docs/missions.md).",
        "type": "object",
        "properties": props,
        # a mission, or an include-only library (docs/missions.md): definitions only, the
        # file a mission's include: names, which 'waiterbt validate' checks on its own
        "anyOf": [
            {"required": ["mission", "tree"]},
            {
                "description": "an include-only library: description, define and include",
                "anyOf": [{"required": ["define"]}, {"required": ["include"]}],
                "propertyNames": {"enum": list(LIBRARY_KEYS)},
            },
        ],
        "additionalProperties": False,
        # without define: or include:, a node must be a registered type
        "if": {"not": {"anyOf": [{"required": ["define"]}, {"required": ["include"]}]}},
        "then": {"properties": {"tree": _ref("node_strict")}},
        "definitions": definitions,
    }


# -- worlds and robots -------------------------------------------------------------------------


def _one_of_kinds(kinds: dict[str, dict[str, Any]], what: str) -> dict[str, Any]:
    return {
        "type": "array",
        "items": {
            "type": "object",
            "minProperties": 1,
            "maxProperties": 1,
            "properties": kinds,
            "additionalProperties": False,
        },
        "description": what,
    }


def world_schema() -> dict[str, Any]:
    """The JSON Schema of a world file (``docs/worlds.md``)."""
    from waiterbt.world import model as w
    from waiterbt.world.crowd import CROWD, CROWD_RANGES

    point = {"type": "array", "items": _quantity(w._POINT), "minItems": 2, "maxItems": 2}
    objects = {k: params_object(v) for k, v in w.OBJECT_KINDS.items()}
    guests: dict[str, Any] = {k: params_object(v) for k, v in w.GUEST_KINDS.items()}
    guests["waypoints"]["properties"]["path"] = {"type": "array", "items": point}
    crowd_extra: dict[str, Any] = {
        k: {"anyOf": [value_schema(p), {"type": "array", "minItems": 2, "maxItems": 2}]}
        for k, p in CROWD_RANGES.items()
    }
    crowd_extra["area"] = {"type": "array", "items": point, "minItems": 2, "maxItems": 2}
    crowd_extra["kinds"] = {"type": "object", "additionalProperties": {"type": "number"}}
    guests["crowd"] = params_object(CROWD, extra=crowd_extra, description="random guests")
    top = params_object(
        [p for p in w._TOP if p.name not in ("goals", "objects", "guests")],
        extra={
            "room": params_object(w._ROOM, description="the walls of a rectangular room"),
            "robot": params_object(w._ROBOT, description="where the robot starts"),
            "goals": {"type": "array", "items": point, "description": "goal points [[x, y], ...]"},
            "objects": _one_of_kinds(objects, "walls, boxes and tables"),
            "guests": _one_of_kinds(guests, "people, standing or walking"),
            "generate": params_object(w._GENERATE, description="a generated room per seed"),
        },
    )
    # a room written out needs the robot's start; a generated one has its own
    top["anyOf"] = [{"required": ["robot"]}, {"required": ["generate"]}]
    return {"$schema": DRAFT, "title": "waiterbt world", **top}


def robot_schema() -> dict[str, Any]:
    """The JSON Schema of a robot profile (``docs/hardware.md``)."""
    from waiterbt.robot import profile as r

    sections = {k: params_object(v) for k, v in r._SECTIONS.items()}
    return {
        "$schema": DRAFT,
        "title": "waiterbt robot profile",
        **params_object(r._TOP, extra=sections),
    }


def schema(kind: str, registry: Registry) -> dict[str, Any]:
    """The schema of ``kind`` (``mission``, ``world`` or ``robot``)."""
    if kind == "world":
        return world_schema()
    if kind == "robot":
        return robot_schema()
    return mission_schema(registry)
