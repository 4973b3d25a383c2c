"""Typed, unit-checked parameters shared by missions, worlds and robot profiles.

A :class:`Param` declares one parameter: its kind, its unit, its default and its range.
:meth:`Reader.params` checks a mapping from a YAML file against a list of them and returns
the values in their declared units (SI for m, s, m/s ...), reporting every problem (unknown
key with a "did you mean", missing key, wrong type, wrong unit, out of range) at its line and
column.

A quantity may be written as a bare number, taken in the parameter's unit (``range: 0.3`` is
0.3 m), or as a string with a unit (``range: 30 cm``, ``seconds: 1.5 min``). A unit of the
wrong dimension (``range: 3 s``) is an error.

Every number has bounds: a parameter that declares no ``min`` or ``max`` gets the bound of
its dimension (:data:`BOUNDS`, e.g. 1000 m for a length, 24 h for a time), so no file can
ask for a box, a move or a count so large that memory or time would grow with it; ``inf``
is accepted only where the declaration says it means something (``leave: inf``). A number
that YAML 1.1 reads as text (``5.0e7``, without a dot or with an unsigned exponent) is
named as such in the error, with how to write it (:func:`text_number_hint`).
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from waiterbt.core.errors import Diagnostics, Mark
from waiterbt.core.yamlio import MarkedList, MarkedMap


class _Required:
    """The default of a parameter that has none; one object, kept when pickled (a registry
    is sent to a sweep's worker processes)."""

    def __repr__(self) -> str:
        return "REQUIRED"

    def __reduce__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()

# unit -> (dimension, factor to SI)
UNITS: dict[str, tuple[str, float]] = {
    "m": ("length", 1.0),
    "cm": ("length", 0.01),
    "mm": ("length", 0.001),
    "s": ("time", 1.0),
    "ms": ("time", 0.001),
    "min": ("time", 60.0),
    "h": ("time", 3600.0),
    "m/s": ("speed", 1.0),
    "cm/s": ("speed", 0.01),
    "mm/s": ("speed", 0.001),
    "m/s^2": ("acceleration", 1.0),
    "m/s^3": ("jerk", 1.0),
    "Hz": ("frequency", 1.0),
    "/min": ("frequency", 1 / 60.0),  # rates of events: orders per minute, per hour
    "/h": ("frequency", 1 / 3600.0),
    "deg": ("angle", math.pi / 180.0),
    "rad": ("angle", 1.0),
    "rpm": ("angular speed", 2 * math.pi / 60.0),
    "rad/s": ("angular speed", 1.0),
    "kg": ("mass", 1.0),
}
_ALIASES = {"m/s2": "m/s^2", "m/s²": "m/s^2", "m/s3": "m/s^3", "m/s³": "m/s^3", "°": "deg"}
_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([^\s\d].*?)?\s*$")

KINDS = ("float", "int", "bool", "str", "choice", "vec2", "count", "list", "place")

#: the largest magnitude of a number of each dimension, in SI units, for a parameter that
#: declares no bound of its own: far beyond any restaurant, within what the simulator, the
#: planner (Ruckig) and the records handle in constant memory and time
BOUNDS: dict[str, float] = {
    "length": 1000.0,  # m: a room is at most 100 m (docs/worlds.md)
    "time": 86400.0,  # s: a day
    "speed": 10.0,  # m/s
    "acceleration": 100.0,  # m/s^2
    "jerk": 1000.0,  # m/s^3
    "frequency": 10000.0,  # Hz
    "angle": 2.0 * math.pi,  # rad: a full turn
    "angular speed": 100.0,  # rad/s
    "mass": 1000.0,  # kg
    "number": 1e6,  # a plain number (a share, a weight, a factor)
}
#: the largest magnitude of a whole number (counts, ticks, attempts, seeds) without its own
MAX_INT = 10**9
_NUMERIC = ("float", "vec2", "place", "int", "count")


@dataclass(frozen=True)
class Param:
    """One declared parameter.

    Args:
        name: the key as files write it (``dock_range``).
        kind: ``float`` (a quantity in ``unit``), ``int``, ``bool``, ``str``, ``choice`` (one
            of ``choices``), ``vec2`` (two quantities in ``unit``), ``place`` (a name, or a
            ``vec2``), ``count`` (a positive int
            or the word ``forever``), ``list`` (a YAML list, checked by the caller).
        unit: the unit of a bare number (``"m"``, ``"m/s"`` ...; see :data:`UNITS`); values
            reach the code in SI units. None for a dimensionless value.
        default: the value when the key is absent; :data:`REQUIRED` (the default) makes the
            key mandatory.
        doc: one line for ``waiterbt nodes``.
        min: lower bound of a number (and of each vec2 component), or None.
        max: upper bound, or None.
        exclusive_min: make the lower bound strict (``jerk > 0``).
        choices: the allowed words of a ``choice``.
        infinite: accept ``inf`` (and ``-inf``) beyond the bounds; True by default when the
            default is infinite (``leave: inf``, "never").

    A number kind without ``min`` or ``max`` gets the bound of its dimension from
    :data:`BOUNDS` (whole numbers: :data:`MAX_INT`), filled in when the parameter is made,
    so ``waiterbt nodes``, the schemas and the checks all show the same bounds.
    """

    name: str
    kind: str = "float"
    unit: str | None = None
    default: Any = REQUIRED
    doc: str = ""
    min: float | None = None
    max: float | None = None
    exclusive_min: bool = False
    choices: tuple[str, ...] = ()
    infinite: bool | None = None

    def __post_init__(self) -> None:
        if self.infinite is None:
            infinite = isinstance(self.default, float) and math.isinf(self.default)
            object.__setattr__(self, "infinite", infinite)
        if self.kind not in _NUMERIC:
            return
        if self.kind in ("int", "count"):
            bound: float = MAX_INT
        else:
            dimension = UNITS[self.unit][0] if self.unit else "number"
            declared = UNITS[self.unit][1] if self.unit else 1.0
            bound = float(f"{BOUNDS[dimension] / declared:.12g}")
        if self.min is None:
            object.__setattr__(self, "min", -bound)
        if self.max is None:
            object.__setattr__(self, "max", bound)

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def type_text(self) -> str:
        """Human text of the type, as ``waiterbt nodes`` lists it: ``float [m/s] > 0``."""
        if self.kind == "choice":
            return "one of " + "|".join(self.choices)
        text = {"count": "int|forever", "vec2": "[x, y]", "place": "name|[x, y]"}.get(
            self.kind, self.kind
        )
        if self.unit:
            text += f" [{self.unit}]"
        if self.min is not None:
            text += f" {'>' if self.exclusive_min else '>='} {self.min:g}"
        if self.max is not None:
            text += f" <= {self.max:g}"
        if self.infinite:
            text += " or inf"
        return text

    def default_text(self) -> str:
        if self.required:
            return "required"
        if self.default is None:
            return "none"
        if isinstance(self.default, bool):
            return "true" if self.default else "false"
        if isinstance(self.default, float) and math.isinf(self.default):
            return "inf"
        return str(self.default)


def did_you_mean(word: str, options: Iterable[str]) -> str | None:
    """A "did you mean 'x'?" hint for a misspelt ``word``, or None."""
    match = difflib.get_close_matches(str(word), list(options), n=1, cutoff=0.6)
    return f"did you mean '{match[0]}'?" if match else None


def text_number_hint(value: Any, whole: bool = False) -> str | None:
    """If ``value`` is text that Python would read as a number but YAML 1.1 reads as text
    (``5.0e7``, ``1e3``): a sentence saying so and how to write the number (``whole``: only
    as a whole number); else None."""
    if not isinstance(value, str):
        return None
    text = value.strip()
    if not re.fullmatch(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?", text):
        return None
    number = float(text)
    mantissa, _, exponent = text.lower().partition("e")
    if "." not in mantissa:
        mantissa += ".0"
    if exponent and exponent[0] not in "+-":
        exponent = "+" + exponent
    written = f"{mantissa}e{exponent}" if exponent else mantissa
    plain = f"{int(number)}" if number.is_integer() and abs(number) < 1e16 else None
    forms = [plain] if whole and plain else [written, plain]
    ways = " or ".join(f"`{w}`" for w in dict.fromkeys(forms) if w)
    return f"YAML reads `{text}` as text, not a number: write {ways}"


def describe_number(value: Any, whole: bool = False) -> str:
    """:func:`_describe` for a place where a number is expected: text that looks like a
    number says why YAML read it as text (``whole``: a whole number is expected)."""
    hint = text_number_hint(value, whole)
    return f"the text '{value}' ({hint})" if hint else _describe(value)


def _describe(value: Any) -> str:
    if isinstance(value, (MarkedMap, dict)):
        return "a mapping"
    if isinstance(value, (MarkedList, list)):
        return "a list"
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, str):
        return f"the text '{value}'"
    return f"{value!r}"


@dataclass
class Reader:
    """Checks values against :class:`Param` declarations, reporting to ``diags``."""

    diags: Diagnostics
    problems: int = field(default=0)

    def error(self, mark: Mark, message: str, hint: str | None = None) -> None:
        self.problems += 1
        self.diags.error(mark, message, hint)

    def quantity(self, value: Any, param: Param, mark: Mark, what: str) -> float | None:
        """A number in ``param.unit`` (bare, or with any unit of the same dimension)."""
        if isinstance(value, bool) or value is None or isinstance(value, (list, dict)):
            self.error(
                mark,
                f"{what} must be a number{_unit_text(param.unit)}, not {describe_number(value)}",
            )
            return None
        if isinstance(value, (int, float)):
            number = float(value)
            factor = UNITS[param.unit][1] if param.unit else 1.0
        elif isinstance(value, str):
            if value.strip().lower() in ("inf", ".inf", "infinity"):
                number, factor = math.inf, 1.0
            else:
                parsed = _QUANTITY.match(value)
                if not parsed:
                    unit = _unit_text(param.unit)
                    self.error(mark, f"{what} must be a number{unit}, not {describe_number(value)}")
                    return None
                number = float(parsed.group(1))
                unit = parsed.group(2)
                if unit is None:
                    factor = UNITS[param.unit][1] if param.unit else 1.0
                else:
                    unit = _ALIASES.get(unit, unit)
                    if unit not in UNITS:
                        self.error(
                            mark,
                            f"{what}: unknown unit '{unit}'",
                            _unit_hint(unit, param.unit),
                        )
                        return None
                    if param.unit is None or UNITS[unit][0] != UNITS[param.unit][0]:
                        want = UNITS[param.unit][0] if param.unit else "a plain number"
                        self.error(
                            mark,
                            f"{what} is {UNITS[unit][0]} ({unit}) but must be {want}"
                            + (f" ({param.unit})" if param.unit else ""),
                            _accepted(param.unit),
                        )
                        return None
                    factor = UNITS[unit][1]
        else:
            self.error(mark, f"{what} must be a number, not {describe_number(value)}")
            return None
        if math.isnan(number):
            self.error(mark, f"{what} must be a number, not NaN")
            return None
        # values come back in the declared unit (SI for m, s, m/s ...; degrees for deg)
        declared = UNITS[param.unit][1] if param.unit else 1.0
        # the same unit passes through untouched: 120 deg must stay 120.0, not 119.99999999999999
        converted = number if factor == declared else number * factor / declared
        return converted if self._in_range(converted, param, mark, what) else None

    def _in_range(self, value: float, param: Param, mark: Mark, what: str) -> bool:
        lo, hi = param.min, param.max
        unit = f" {param.unit}" if param.unit else ""
        if param.infinite and isinstance(value, float) and math.isinf(value):
            lo, hi = (lo, None) if value > 0 else (None, hi)
        if lo is not None and (value < lo or (param.exclusive_min and value <= lo)):
            op = ">" if param.exclusive_min else ">="
            self.error(mark, f"{what} must be {op} {lo:g}{unit}, got {value:g}{unit}")
            return False
        if hi is not None and value > hi:
            self.error(mark, f"{what} must be <= {hi:g}{unit}, got {value:g}{unit}")
            return False
        return True

    def value(self, value: Any, param: Param, mark: Mark, what: str) -> Any:
        """Check one value against ``param``; return it converted, or None after an error."""
        kind = param.kind
        if kind == "float":
            return self.quantity(value, param, mark, what)
        if kind in ("int", "count"):
            if kind == "count" and value == "forever":
                return "forever"
            if isinstance(value, bool) or not isinstance(value, int):
                extra = " or 'forever'" if kind == "count" else ""
                text = describe_number(value, whole=True)
                self.error(mark, f"{what} must be a whole number{extra}, not {text}")
                return None
            return value if self._in_range(value, param, mark, what) else None
        if kind == "bool":
            if not isinstance(value, bool):
                self.error(mark, f"{what} must be true or false, not {_describe(value)}")
                return None
            return value
        if kind == "str":
            if not isinstance(value, str):
                self.error(mark, f"{what} must be text, not {_describe(value)}")
                return None
            return value
        if kind == "choice":
            if not isinstance(value, str) or value not in param.choices:
                hint = did_you_mean(value, param.choices) if isinstance(value, str) else None
                self.error(
                    mark,
                    f"{what} must be one of {', '.join(param.choices)}, not {_describe(value)}",
                    hint,
                )
                return None
            return value
        if kind == "vec2":
            if not isinstance(value, list) or len(value) != 2:
                self.error(
                    mark,
                    f"{what} must be a list of two numbers [x, y], not {describe_number(value)}",
                )
                return None
            marks = value.item_marks if isinstance(value, MarkedList) else [mark, mark]
            out = [
                self.quantity(v, param, m, f"{what}[{i}]")
                for i, (v, m) in enumerate(zip(value, marks))
            ]
            return None if None in out else (out[0], out[1])
        if kind == "place":  # a name, or a point [x, y] in ``unit``
            if isinstance(value, str):
                return value
            return self.value(value, replace(param, kind="vec2"), mark, what)
        if kind == "list":
            if not isinstance(value, list):
                self.error(mark, f"{what} must be a list, not {_describe(value)}")
                return None
            return value
        raise ValueError(f"unknown parameter kind {kind!r}")  # a bug in a declaration

    def params(
        self,
        mapping: Any,
        params: Sequence[Param],
        mark: Mark,
        what: str,
        extra_keys: Iterable[str] = (),
    ) -> dict[str, Any] | None:
        """Check ``mapping`` (or None: all defaults) against ``params``.

        Returns a dict with every declared parameter (defaults filled in), or None if any
        problem was reported. Keys in ``extra_keys`` are allowed and left to the caller.
        """
        before = self.problems
        if mapping is None:
            mapping = {}
        if not isinstance(mapping, dict):
            self.error(mark, f"{what} takes a mapping of parameters, not {_describe(mapping)}")
            return None
        by_name = {p.name: p for p in params}
        allowed = set(by_name) | set(extra_keys)
        key_mark = mapping.key_mark if isinstance(mapping, MarkedMap) else (lambda k: mark)
        value_mark = mapping.value_mark if isinstance(mapping, MarkedMap) else (lambda k: mark)
        for key in mapping:
            if key not in allowed:
                hint = did_you_mean(key, allowed)
                if hint is None and allowed:
                    hint = "known: " + ", ".join(sorted(allowed))
                self.error(key_mark(key), f"unknown parameter '{key}' for {what}", hint)
        out: dict[str, Any] = {}
        for p in params:
            if p.name in mapping:
                out[p.name] = self.value(mapping[p.name], p, value_mark(p.name), f"'{p.name}'")
            elif p.required:
                self.error(mark, f"missing parameter '{p.name}' for {what}")
            else:
                out[p.name] = p.default
        return out if self.problems == before else None


def _accepted(unit: str | None) -> str | None:
    """ "accepted: m, cm, mm" -- every unit of ``unit``'s dimension (None without a unit)."""
    if unit is None:
        return "write a plain number, without a unit"
    dimension = UNITS[unit][0]
    same = [u for u, (d, _) in UNITS.items() if d == dimension]
    return f"accepted units of {dimension}: " + ", ".join(same)


def _unit_hint(unit: str, declared: str | None) -> str | None:
    """A "did you mean" for a misspelt unit, and the units this parameter accepts."""
    dimension = UNITS[declared][0] if declared else None
    # a rate (/h, /min) is a hint only for a rate: 'km/h' for a length is no misspelt '/h'
    known = [u for u in UNITS if not u.startswith("/") or dimension == "frequency"]
    parts = [h for h in (did_you_mean(unit, known), _accepted(declared)) if h]
    return "; ".join(parts) or None


def _unit_text(unit: str | None) -> str:
    return f" (in {unit})" if unit else ""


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
