"""``define:`` (named, parameterised subtrees) and ``include:`` (other files' definitions).

A definition is checked here once: its parameter declarations, its name (not a built-in
type, not defined twice) and whether it uses itself, directly or through others. Its body
is checked where it is used, after ``$param`` substitution (see :mod:`.tree`).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from waiterbt.bt.registry import Registry
from waiterbt.core.errors import Diagnostics, Mark
from waiterbt.core.params import REQUIRED, UNITS, Param
from waiterbt.core.yamlio import MarkedList, MarkedMap, load_text, read_text
from waiterbt.mission.syntax import MissionReader, describe, references

#: Kinds a subtree parameter may have.
PARAM_KINDS = ("float", "int", "bool", "str", "choice", "vec2", "count")

_DECLARATION = (
    Param("type", "choice", default="float", choices=PARAM_KINDS, doc="kind of value"),
    Param("unit", "choice", default=None, choices=tuple(UNITS), doc="unit (float, vec2)"),
    # a declared bound may be any number: the nodes the argument reaches keep their own
    Param(
        "min", "float", default=None, doc="smallest value, in the unit", min=-math.inf, max=math.inf
    ),
    Param(
        "max", "float", default=None, doc="largest value, in the unit", min=-math.inf, max=math.inf
    ),
    Param("choices", "list", default=None, doc="allowed words (type choice)"),
    Param("doc", "str", default="", doc="one line for the reader"),
)
_DEFINE_KEYS = (Param("description", "str", default="", doc="what the subtree does"),)
LIBRARY_KEYS = ("description", "define", "include")


@dataclass(frozen=True)
class Define:
    """One named subtree: its typed parameters and its raw (unchecked) body."""

    name: str
    params: tuple[Param, ...]
    default_marks: dict[str, Mark]
    body: Any
    body_mark: Mark
    mark: Mark
    description: str = ""

    @property
    def label(self) -> str:
        return self.name.replace("_", " ").title()


@dataclass
class Library:
    """Every definition visible to a mission (its own and all included ones)."""

    registry: Registry
    diags: Diagnostics
    defines: dict[str, Define] = field(default_factory=dict)
    broken: set[str] = field(default_factory=set)  # errors already reported; skip uses
    loaded: set[Path] = field(default_factory=set)
    #: the included files read, in order, as diagnostics name them (each read once)
    files: list[str] = field(default_factory=list)

    def collect(self, doc: MarkedMap, file: str, stack: tuple[Path, ...] = ()) -> None:
        """Take the ``include:`` and ``define:`` of ``doc`` (the contents of ``file``)."""
        here = Path(file).resolve()
        stack = (*stack, here)
        self.loaded.add(here)
        if "include" in doc:
            self._includes(doc["include"], doc.value_mark("include"), file, stack)
        if "define" in doc:
            self._defines(doc["define"], doc.value_mark("define"))

    def check_recursion(self) -> None:
        """Report every definition that uses itself, directly or through others."""
        names = set(self.defines)
        uses = {
            name: references(d.body, d.body_mark, self.registry, names)
            for name, d in self.defines.items()
        }
        state: dict[str, int] = {}  # 1 on the current path, 2 done
        for start in self.defines:
            if start in state:
                continue
            path: list[str] = []
            stack: list[tuple[str, int]] = [(start, 0)]
            while stack:
                name, index = stack.pop()
                if index == 0:
                    state[name] = 1
                    path.append(name)
                if index < len(uses[name]):
                    stack.append((name, index + 1))
                    target, mark = uses[name][index]
                    if state.get(target) == 1:
                        cycle = path[path.index(target) :] + [target]
                        self.broken.update(cycle)
                        self.diags.error(
                            mark,
                            f"subtree '{target}' uses itself: {' -> '.join(cycle)}",
                            "a subtree cannot contain itself; use 'repeat' to loop",
                        )
                    elif target not in state:
                        stack.append((target, 0))
                else:
                    state[name] = 2
                    path.pop()

    def _includes(self, value: Any, mark: Mark, file: str, stack: tuple[Path, ...]) -> None:
        items: list[tuple[Any, Mark]]
        if isinstance(value, str):
            items = [(value, mark)]
        elif isinstance(value, MarkedList):
            items = list(zip(value, value.item_marks))
        else:
            self.diags.error(mark, f"'include' takes a file name or a list, not {describe(value)}")
            return
        for item, item_mark in items:
            if not isinstance(item, str) or not item.strip():
                self.diags.error(item_mark, f"an include must be a file name, not {describe(item)}")
                continue
            path = Path(file).parent / item
            shown = str(Path(_normalise(path)))
            if not path.is_file():
                what = "is a directory" if path.is_dir() else "not found"
                self.diags.error(item_mark, f"included file '{item}' {what} ({shown})")
                continue
            resolved = path.resolve()
            if resolved in stack:
                names = [p.name for p in stack[stack.index(resolved) :]] + [resolved.name]
                self.diags.error(item_mark, f"include cycle: {' -> '.join(names)}")
                continue
            if resolved in self.loaded:
                continue  # included twice by different files: its definitions are in already
            self._load(shown, stack)

    def _load(self, shown: str, stack: tuple[Path, ...]) -> None:
        self.files.append(shown)
        text = read_text(shown, self.diags)
        if text is None:
            return
        before = len(self.diags.errors)
        doc = load_text(text, shown, self.diags)
        if doc is None or len(self.diags.errors) > before:
            return
        if not isinstance(doc, MarkedMap):
            self.diags.error(
                Mark(shown), f"an included file must be a mapping (define:), not {describe(doc)}"
            )
            return
        for key in doc:
            if key not in LIBRARY_KEYS:
                self.diags.error(
                    doc.key_mark(key),
                    f"'{key}' is not allowed in an included file",
                    "an included file holds only description, define and include",
                )
        self.collect(doc, shown, stack)

    def _defines(self, value: Any, mark: Mark) -> None:
        if not isinstance(value, MarkedMap):
            self.diags.error(mark, f"'define' takes a mapping name: subtree, not {describe(value)}")
            return
        for name, body in value.items():
            self._define(name, body, value.key_mark(name), value.value_mark(name))

    def _define(self, name: Any, raw: Any, mark: Mark, raw_mark: Mark) -> None:
        if not isinstance(name, str) or not name.isidentifier() or name != name.lower():
            self.diags.error(mark, f"subtree name {name!r} must be a snake_case word")
            return
        if name in self.registry:
            self.diags.error(mark, f"'{name}' is a built-in node type", "pick another name")
            return
        if name in self.defines:
            first = self.defines[name].mark
            self.diags.error(mark, f"subtree '{name}' is already defined at {first}")
            return
        reader = MissionReader(self.diags)
        if not isinstance(raw, MarkedMap) or "tree" not in raw:
            self.broken.add(name)
            self.defines[name] = Define(name, (), {}, None, raw_mark, mark)
            shape = "" if isinstance(raw, MarkedMap) else f", not {describe(raw)}"
            self.diags.error(
                raw_mark,
                f"subtree '{name}' needs a mapping with 'tree:'{shape}",
                "define: {name: {params: {...}, tree: {sequence: [...]}}}",
            )
            return
        top = reader.params(raw, _DEFINE_KEYS, raw_mark, f"subtree '{name}'", ("tree", "params"))
        params, defaults = self._declarations(raw.get("params"), raw.value_mark("params"), name)
        if top is None or params is None:
            self.broken.add(name)
        self.defines[name] = Define(
            name,
            params or (),
            defaults,
            raw["tree"],
            raw.value_mark("tree"),
            mark,
            (top or {}).get("description", ""),
        )

    def _declarations(
        self, raw: Any, mark: Mark, name: str
    ) -> tuple[tuple[Param, ...] | None, dict[str, Mark]]:
        if raw is None:
            return (), {}
        if not isinstance(raw, MarkedMap):
            self.diags.error(
                mark, f"'params' takes a mapping name: {{type, unit, default}}, not {describe(raw)}"
            )
            return None, {}
        reader = MissionReader(self.diags)
        out: list[Param] = []
        marks: dict[str, Mark] = {}
        for pname, decl in raw.items():
            pmark = raw.key_mark(pname)
            if not isinstance(pname, str) or not pname.isidentifier() or pname == "name":
                reader.error(pmark, f"subtree parameter {pname!r} must be a word, not 'name'")
                continue
            decl_mark = raw.value_mark(pname)
            what = f"parameter '{pname}' of subtree '{name}'"
            spec = reader.params(decl, _DECLARATION, decl_mark, what, extra_keys=("default",))
            if spec is None:
                continue
            param = self._declared(pname, spec, decl, what, reader)
            if param is None:
                continue
            default = decl.get("default", REQUIRED) if isinstance(decl, dict) else REQUIRED
            if default is None:
                param = replace(param, default=None)  # null: the target's own default
                marks[pname] = decl.value_mark("default")
            elif default is not REQUIRED:
                dmark = decl.value_mark("default")
                converted = reader.value(default, param, dmark, f"default of {what}")
                if converted is None:
                    continue
                param = replace(param, default=converted)
                marks[pname] = dmark
            out.append(param)
        if reader.problems:
            return None, marks
        return tuple(out), marks

    def _declared(
        self, pname: str, spec: dict, decl: MarkedMap, what: str, reader: MissionReader
    ) -> Param | None:
        kind, unit, choices = spec["type"], spec["unit"], spec["choices"]
        if unit is not None and kind not in ("float", "vec2"):
            reader.error(
                decl.value_mark("unit"), f"{what}: a unit needs type float or vec2, not {kind}"
            )
            return None
        if kind == "choice":
            if not choices or not all(isinstance(c, str) for c in choices):
                reader.error(
                    decl.value_mark("choices" if choices else "type"),
                    f"{what}: type choice needs 'choices', a list of words",
                )
                return None
        elif choices is not None:
            reader.error(decl.value_mark("choices"), f"{what}: 'choices' needs type choice")
            return None
        return Param(
            pname,
            kind,
            unit,
            REQUIRED,
            spec["doc"],
            min=spec["min"],
            max=spec["max"],
            choices=tuple(choices or ()),
        )


def _normalise(path: Path) -> str:
    return os.path.normpath(str(path))
