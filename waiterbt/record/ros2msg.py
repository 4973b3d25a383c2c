"""ROS 2 message definitions and their CDR encoding, with nothing of ROS installed.

A rosbag2 MCAP file names each channel's type (``geometry_msgs/msg/Twist``) and stores its
full definition as the schema, in the ``ros2msg`` format: the type's own ``.msg`` text, then
every type it uses, each after a line of 80 ``=`` and a ``MSG: pkg/Type`` line. The field
lists below are those of the ROS 2 interface packages (``common_interfaces``,
``geometry2``'s ``tf2_msgs``, ``rcl_interfaces``' ``builtin_interfaces`` and Nav2's
``nav2_msgs``), without their comments, for each ROS 2 distribution :data:`DISTROS` names:
:data:`DEFINITIONS` are Jazzy's, :data:`HUMBLE` what Humble has instead (its
``sensor_msgs/Range`` has no ``variance``, its ``visualization_msgs/Marker`` no
``ARROW_STRIP``, its ``nav2_msgs/BehaviorTreeStatusChange`` no ``uid``; every other type
written here is the same in both, checked against the humble and jazzy branches of
``common_interfaces`` and ``navigation2``). The encoding (CDR, below) is the same in both.

Messages are encoded as plain little-endian CDR (XCDR1, what ROS 2's default middleware
writes): a 4-byte encapsulation header, then each field aligned to its own size (counted
from after the header), strings as a ``uint32`` length including the terminating NUL, then
the bytes and the NUL, sequences as a ``uint32`` count then the items.

Two encoders: :class:`Layout` compiles a message whose strings and sequence lengths are
fixed (the per-tick ones: a Twist, an Odometry with fixed frames) into a few
``struct.pack`` calls, so a message costs a microsecond or two; :class:`CdrWriter` writes
any message field by field, for the rare variable ones (a tick's status changes, the map).
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

#: CDR, little endian (the representation identifier 0x0001, then two option bytes)
ENCAPSULATION = b"\x00\x01\x00\x00"

SEPARATOR = "=" * 80

#: the ROS 2 distributions whose definitions a recording can be written with (the default last)
DISTROS = ("humble", "jazzy")
DEFAULT_DISTRO = "jazzy"

#: type -> its fields and constants (the .msg text without comments)
DEFINITIONS: dict[str, str] = {
    "builtin_interfaces/msg/Time": "int32 sec\nuint32 nanosec\n",
    "builtin_interfaces/msg/Duration": "int32 sec\nuint32 nanosec\n",
    "std_msgs/msg/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
    "std_msgs/msg/String": "string data\n",
    "std_msgs/msg/Float64": "float64 data\n",
    "std_msgs/msg/ColorRGBA": "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
    "geometry_msgs/msg/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/msg/Point": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/msg/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
    "geometry_msgs/msg/Pose": "Point position\nQuaternion orientation\n",
    "geometry_msgs/msg/PoseWithCovariance": "Pose pose\nfloat64[36] covariance\n",
    "geometry_msgs/msg/Twist": "Vector3 linear\nVector3 angular\n",
    "geometry_msgs/msg/TwistWithCovariance": "Twist twist\nfloat64[36] covariance\n",
    "geometry_msgs/msg/Transform": "Vector3 translation\nQuaternion rotation\n",
    "geometry_msgs/msg/TransformStamped": (
        "std_msgs/Header header\nstring child_frame_id\nTransform transform\n"
    ),
    "nav_msgs/msg/Odometry": (
        "std_msgs/Header header\nstring child_frame_id\n"
        "geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n"
    ),
    "tf2_msgs/msg/TFMessage": "geometry_msgs/TransformStamped[] transforms\n",
    "sensor_msgs/msg/Range": (
        "std_msgs/Header header\nuint8 ULTRASOUND=0\nuint8 INFRARED=1\nuint8 radiation_type\n"
        "float32 field_of_view\nfloat32 min_range\nfloat32 max_range\nfloat32 range\n"
        "float32 variance\n"
    ),
    "sensor_msgs/msg/CompressedImage": "std_msgs/Header header\nstring format\nuint8[] data\n",
    "visualization_msgs/msg/UVCoordinate": "float32 u\nfloat32 v\n",
    "visualization_msgs/msg/MeshFile": "string filename\nuint8[] data\n",
    "visualization_msgs/msg/Marker": (
        "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\n"
        "int32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\n"
        "int32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\n"
        "int32 ARROW_STRIP=12\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n"
        "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n"
        "geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\n"
        "builtin_interfaces/Duration lifetime\nbool frame_locked\n"
        "geometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\n"
        "string texture_resource\nsensor_msgs/CompressedImage texture\n"
        "UVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\n"
        "MeshFile mesh_file\nbool mesh_use_embedded_materials\n"
    ),
    "visualization_msgs/msg/MarkerArray": "Marker[] markers\n",
    "nav2_msgs/msg/BehaviorTreeStatusChange": (
        "builtin_interfaces/Time timestamp\nstring node_name\nuint16 uid\n"
        "string previous_status\nstring current_status\n"
    ),
    "nav2_msgs/msg/BehaviorTreeLog": (
        "builtin_interfaces/Time timestamp\nBehaviorTreeStatusChange[] event_log\n"
    ),
}

#: what ROS 2 Humble defines otherwise than :data:`DEFINITIONS` (Jazzy)
HUMBLE: dict[str, str] = {
    "sensor_msgs/msg/Range": DEFINITIONS["sensor_msgs/msg/Range"].replace("float32 variance\n", ""),
    "visualization_msgs/msg/Marker": DEFINITIONS["visualization_msgs/msg/Marker"].replace(
        "int32 ARROW_STRIP=12\n", ""
    ),
    "nav2_msgs/msg/BehaviorTreeStatusChange": DEFINITIONS[
        "nav2_msgs/msg/BehaviorTreeStatusChange"
    ].replace("uint16 uid\n", ""),
}


def definitions(distro: str = DEFAULT_DISTRO) -> dict[str, str]:
    """Every type's definition in ``distro`` (one of :data:`DISTROS`)."""
    if distro not in DISTROS:
        raise ValueError(f"no ROS 2 distribution '{distro}' (one of {', '.join(DISTROS)})")
    return DEFINITIONS if distro == "jazzy" else {**DEFINITIONS, **HUMBLE}


_PRIMITIVES = {
    "bool",
    "byte",
    "char",
    "float32",
    "float64",
    "int8",
    "uint8",
    "int16",
    "uint16",
    "int32",
    "uint32",
    "int64",
    "uint64",
    "string",
    "wstring",
}


def _uses(type_name: str) -> list[str]:
    """The non-primitive types the fields of ``type_name`` name, as ``pkg/msg/Type``."""
    package = type_name.split("/")[0]
    out = []
    for line in DEFINITIONS[type_name].splitlines():
        field_type = line.split()[0].split("[")[0]
        if field_type in _PRIMITIVES or "=" in line:
            continue
        if "/" in field_type:
            pkg, name = field_type.split("/")[0], field_type.split("/")[-1]
        else:
            pkg, name = package, field_type
        out.append(f"{pkg}/msg/{name}")
    return out


def dependencies(type_name: str) -> list[str]:
    """Every type ``type_name`` uses, directly or not, each once, depth first."""
    seen: list[str] = []

    def walk(name: str) -> None:
        for used in _uses(name):
            if used not in seen:
                seen.append(used)
                walk(used)

    walk(type_name)
    return seen


def schema_text(type_name: str, distro: str = DEFAULT_DISTRO) -> str:
    """The ``ros2msg`` schema of ``type_name`` in ``distro``: its definition, then each
    dependency's."""
    defs = definitions(distro)
    parts = [defs[type_name]]
    for dep in dependencies(type_name):
        pkg, _, name = dep.split("/")
        parts.append(f"{SEPARATOR}\nMSG: {pkg}/{name}\n{defs[dep]}")
    return "".join(parts)


def stamp(t_ns: int) -> tuple[int, int]:
    """A ``builtin_interfaces/Time`` (sec, nanosec) from nanoseconds."""
    return t_ns // 1_000_000_000, t_ns % 1_000_000_000


_SIZES = {"b": 1, "B": 1, "?": 1, "h": 2, "H": 2, "i": 4, "I": 4, "f": 4, "d": 8, "q": 8, "Q": 8}


class Layout:
    """A CDR message of fixed shape, compiled to ``struct`` calls.

    Add the fields in order: :meth:`var` for a value given at each encoding, :meth:`const`
    for a fixed one, :meth:`string` for a fixed string, :meth:`count` for a fixed sequence
    length. :meth:`compile` returns ``encode(*values) -> bytes``, taking the ``var`` values
    in the order they were added.
    """

    def __init__(self) -> None:
        self._offset = 0
        #: (struct code, True for a variable / the constant value)
        self._items: list[tuple[str, bool, Any]] = []

    def _align(self, size: int) -> None:
        pad = -self._offset % size
        if pad:
            self._items.append((f"{pad}x", False, None))
            self._offset += pad

    def var(self, codes: str, names: Sequence[str] = ()) -> Layout:
        """Variable fields, one struct code each (``"d"`` float64, ``"f"`` float32 ...).

        With ``names``, the fields are named arguments of the encoder (before the others,
        each once however often it is used: the stamps of a message's headers)."""
        for i, code in enumerate(codes):
            self._align(_SIZES[code])
            self._items.append((code, True, names[i] if names else None))
            self._offset += _SIZES[code]
        return self

    @property
    def positional(self) -> int:
        """How many unnamed values :meth:`compile`'s encoder takes."""
        return sum(1 for code, is_var, name in self._items if is_var and name is None)

    @property
    def stamped(self) -> bool:
        """True if the encoder takes the named ``sec, nsec`` (the layout has a header)."""
        return any(is_var and name == "sec" for _code, is_var, name in self._items)

    @property
    def size(self) -> int:
        """The encoded size in bytes (encapsulation included): fixed, for a layout."""
        return 4 + self._offset

    def const(self, codes: str, *values: Any) -> Layout:
        """Fixed fields with their values."""
        for code, value in zip(codes, values, strict=True):
            self._align(_SIZES[code])
            self._items.append((code, False, value))
            self._offset += _SIZES[code]
        return self

    def blob(self, size: int, align: int = 8) -> Layout:
        """A variable run of ``size`` bytes, given as one ``bytes`` value (an array's)."""
        self._align(align)
        self._items.append((f"{size}s", True, None))
        self._offset += size
        return self

    def string(self, text: str) -> Layout:
        data = text.encode() + b"\0"
        self.const("I", len(data))
        self._items.append((f"{len(data)}s", False, data))
        self._offset += len(data)
        return self

    def count(self, n: int) -> Layout:
        return self.const("I", n)

    def time(self) -> Layout:
        """A ``builtin_interfaces/Time``: the named arguments ``sec`` and ``nsec``."""
        return self.var("iI", ("sec", "nsec"))

    def header(self, frame_id: str) -> Layout:
        """A ``std_msgs/Header`` with a variable stamp and a fixed frame."""
        return self.time().string(frame_id)

    def compile(self) -> Callable[..., bytes]:
        """``encode(*values) -> bytes``: the named ``var`` values first (``sec, nsec`` of a
        header), then the others in the order they were added.

        The whole message is one ``struct`` format, each run of constants one bytes field in
        it, packed by one generated function (as ``namedtuple`` generates its class): an
        encoding is one C call."""
        return _compile([("4s", False, ENCAPSULATION), *self._items])


def record_group(
    messages: Sequence[tuple[int, Layout]],
) -> tuple[Callable[..., bytes], list[tuple[int, int]]]:
    """Several fixed-shape messages of one time as consecutive MCAP message records.

    Returns ``encode(t, <named values>, <each message's values in turn>) -> bytes`` (``t``
    the log and publish time in ns) and each message's (channel id, offset of its record
    in those bytes), for the chunk's message index (``waiterbt/record/mcap_file.py``)."""
    items, offsets = _record_items(messages)
    return _compile(items), offsets


def _record_items(
    messages: Sequence[tuple[int, Layout]],
) -> tuple[list[tuple[str, bool, Any]], list[tuple[int, int]]]:
    """The items (code, variable?, value or name) of :func:`record_group`'s records."""
    items: list[tuple[str, bool, Any]] = []
    offsets: list[tuple[int, int]] = []
    at = 0
    for channel, layout in messages:
        offsets.append((channel, at))
        # opcode MESSAGE, record length, channel, sequence, log time, publish time: unaligned
        items += [
            ("B", False, 0x05),
            ("Q", False, 2 + 4 + 8 + 8 + layout.size),
            ("H", False, channel),
            ("I", False, 0),
            ("Q", True, "t"),
            ("Q", True, "t"),
            ("4s", False, ENCAPSULATION),
            *layout._items,
        ]
        at += 1 + 8 + 22 + layout.size
    return items, offsets


@dataclass(frozen=True)
class RecordTemplate:
    """Several fixed-shape messages of one time as MCAP message records, split into what
    never changes and what does (for :meth:`~waiterbt.record.mcap_file.McapStream.group`).

    ``template`` is the records with every variable field zero; ``values`` packs one
    time's variable fields, each named one once (``values.pack(t, <named>, <positional>)``,
    the arguments of :func:`record_group`'s encoder); ``scatter`` says where each packed
    byte goes: ``template[dst[k]] = row[src[k]]`` gives the very bytes of the encoder.
    ``offsets`` are each record's (channel id, offset in the records)."""

    template: bytes
    values: struct.Struct
    dst: list[int]
    src: list[int]
    offsets: list[tuple[int, int]]


def record_template(messages: Sequence[tuple[int, Layout]]) -> RecordTemplate:
    """:func:`record_group`'s records as a template and the places of their values."""
    items, offsets = _record_items(messages)
    template = bytearray()
    named: list[str] = []  # the named values, in order of appearance
    placed: list[tuple[int, int, str | int]] = []  # (offset in the records, size, value)
    codes_named: list[str] = []
    codes_positional: list[str] = []
    for code, is_var, value in items:
        size = struct.calcsize("<" + code)
        if not is_var:
            template += struct.pack("<" + code, value) if not code.endswith("x") else bytes(size)
            continue
        if value is None:
            placed.append((len(template), size, len(codes_positional)))
            codes_positional.append(code)
        else:
            if value not in named:
                named.append(value)
                codes_named.append(code)
            placed.append((len(template), size, value))
        template += bytes(size)
    fmt = "<" + "".join(codes_named + codes_positional)
    # each value's offset in a packed row: the named ones first, in order of appearance
    at = 0
    starts_named: dict[str, int] = {}
    for name, code in zip(named, codes_named, strict=True):
        starts_named[name] = at
        at += struct.calcsize("<" + code)
    starts_positional = []
    for code in codes_positional:
        starts_positional.append(at)
        at += struct.calcsize("<" + code)
    dst: list[int] = []
    src: list[int] = []
    for offset, size, which in placed:
        start = starts_named[which] if isinstance(which, str) else starts_positional[which]
        dst += range(offset, offset + size)
        src += range(start, start + size)
    return RecordTemplate(bytes(template), struct.Struct(fmt), dst, src, offsets)


def _compile(items: Sequence[tuple[str, bool, Any]]) -> Callable[..., bytes]:
    """The generated encoder of ``items`` (code, variable?, constant value or argument name)."""
    runs: list[tuple[bool, list[str], list[Any]]] = []
    for code, is_var, value in items:
        pad = code.endswith("x")
        if not runs or (runs[-1][0] != is_var and not pad):
            runs.append((is_var, [], []))
        runs[-1][1].append(code)
        if not pad and (not is_var or value is not None):
            runs[-1][2].append(value)
        elif is_var and not pad:
            runs[-1][2].append(None)
    names: dict[str, Any] = {}
    fmt = ["<"]
    pieces: list[str] = []
    named: list[str] = []
    args: list[str] = []
    for k, (is_var, codes, values) in enumerate(runs):
        if is_var:
            fmt += codes
            for value in values:
                if value is None:
                    args.append(f"v{len(args)}")
                    pieces.append(args[-1])
                else:
                    if value not in named:
                        named.append(value)
                    pieces.append(value)
        else:  # a constant run: its bytes, as one "Ns" field
            data = struct.pack("<" + "".join(codes), *values)
            names[f"C{k}"] = data
            fmt.append(f"{len(data)}s")
            pieces.append(f"C{k}")
    names["PACK"] = struct.Struct("".join(fmt)).pack
    source = f"def encode({', '.join(named + args)}):\n    return PACK({', '.join(pieces)})\n"
    exec(source, names)  # noqa: S102 - our own generated source, no input in it
    encode: Callable[..., bytes] = names["encode"]
    return encode


class CdrWriter:
    """Writes a CDR message field by field (any shape; slower than a :class:`Layout`)."""

    def __init__(self) -> None:
        self.buf = bytearray(ENCAPSULATION)

    def _put(self, code: str, value: Any) -> CdrWriter:
        size = _SIZES[code]
        pad = -(len(self.buf) - 4) % size
        if pad:
            self.buf += b"\0" * pad
        self.buf += struct.pack("<" + code, value)
        return self

    def u8(self, v: int) -> CdrWriter:
        return self._put("B", v)

    def boolean(self, v: bool) -> CdrWriter:
        return self._put("?", v)

    def u16(self, v: int) -> CdrWriter:
        return self._put("H", v)

    def i32(self, v: int) -> CdrWriter:
        return self._put("i", v)

    def u32(self, v: int) -> CdrWriter:
        return self._put("I", v)

    def f32(self, v: float) -> CdrWriter:
        return self._put("f", v)

    def f64(self, *vs: float) -> CdrWriter:
        for v in vs:
            self._put("d", v)
        return self

    def string(self, text: str) -> CdrWriter:
        data = text.encode() + b"\0"
        self.u32(len(data))
        self.buf += data
        return self

    def time(self, t_ns: int) -> CdrWriter:
        sec, nsec = stamp(t_ns)
        return self.i32(sec).u32(nsec)

    def header(self, t_ns: int, frame_id: str) -> CdrWriter:
        return self.time(t_ns).string(frame_id)

    def points(self, pts: Sequence[tuple[float, float, float]]) -> CdrWriter:
        self.u32(len(pts))
        for p in pts:
            self.f64(*p)
        return self

    def bytes(self) -> bytes:
        return bytes(self.buf)
