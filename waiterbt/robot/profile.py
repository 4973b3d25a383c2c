"""The robot profile: geometry, sensors, wheels, glass and serial ports, from a YAML file.

:data:`DEFAULT` is the built-in profile (the report's robot, "Esther"); ``robots/esther.yaml``
spells the same values out with comments. A profile file may give any subset of sections and
keys; everything else keeps its default. Errors are reported with file:line:column.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from waiterbt.core.errors import Diagnostics, Mark
from waiterbt.core.params import Param, Reader
from waiterbt.core.yamlio import MarkedList, MarkedMap, load_checked

#: Bearing of sensor i is 157.5 - 45 i degrees (docs/robot.md#sensor-bearings).
DEFAULT_BEARINGS_DEG = tuple(157.5 - 45.0 * i for i in range(8))

#: Direction n (1..8) -> its unit vector (docs/robot.md#directions).
_S = 1.0 / math.sqrt(2.0)
DIRECTIONS: dict[int, tuple[float, float]] = {
    1: (-_S, _S),
    2: (_S, _S),
    3: (1.0, 0.0),
    4: (-1.0, 0.0),
    5: (_S, -_S),
    6: (-_S, -_S),
    7: (0.0, 1.0),
    8: (0.0, -1.0),
}
DIRECTION_NAMES = {
    1: "X-Y+",
    2: "X+Y+",
    3: "X+",
    4: "X-",
    5: "X+Y-",
    6: "X-Y-",
    7: "Y+",
    8: "Y-",
}
#: The two sensors either side of each heading (22.5 degrees off): waiterbt takes their minimum.
COVER_SENSORS: dict[int, tuple[int, ...]] = {
    1: (0, 1),
    2: (2, 3),
    3: (3, 4),
    4: (7, 0),
    5: (4, 5),
    6: (6, 7),
    7: (1, 2),
    8: (5, 6),
}
#: The report's own mapping: one sensor, or the mean of two for 7 and 8
#: (docs/robot.md#the-reports-mapping-appendix-e).
REPORT_SENSORS: dict[int, tuple[int, ...]] = {
    1: (1,),
    2: (2,),
    3: (3,),
    4: (0,),
    5: (5,),
    6: (6,),
    7: (1, 2),
    8: (5, 6),
}


@dataclass(frozen=True)
class IRConfig:
    port: str = "/dev/ttyACM0"
    baud: int = 115200
    bearings_deg: tuple[float, ...] = DEFAULT_BEARINGS_DEG
    fov_deg: float = 17.0
    min_range_m: float = 0.05
    max_range_m: float = 1.2
    noise_sigma_m: float = 0.01
    dropout_prob: float = 0.002
    max_age_s: float = 0.2
    rate_hz: float = 50.0  # the array's measurement rate, shared by its active sensors
    cover: dict[int, tuple[int, ...]] = field(default_factory=lambda: dict(COVER_SENSORS))


@dataclass(frozen=True)
class WheelConfig:
    port: str = "/dev/ttyUSB0"
    baud: int = 57600
    ids: tuple[int, int, int] = (1, 2, 3)
    angles_deg: tuple[float, float, float] = (0.0, 120.0, 240.0)
    radius_m: float = 0.1  # not given by the report: measure it
    base_m: float = 0.2  # wheel distance from the centre: measure it
    max_speed_rad_s: float = 45.0 * 2 * math.pi / 60.0  # MX-106 no-load at 12 V
    signs: tuple[int, int, int] = (1, 1, 1)
    watchdog_s: float = 0.1
    #: first-order time constant of the wheels' speed response (s): how far the base lags a
    #: command. The simulator's base follows it; ``navigate`` and ``seek_guest`` allow for it
    motor_lag_s: float = 0.1

    @property
    def angles_rad(self) -> tuple[float, ...]:
        return tuple(math.radians(a) for a in self.angles_deg)


@dataclass(frozen=True)
class GlassConfig:
    radius_m: float = 0.035
    fill_m: float = 0.08
    freeboard_m: float = 0.01
    damping: float = 0.01


@dataclass(frozen=True)
class SimConfig:
    """What only the simulator uses: its odometry errors. (The motor lag, which it used to
    hold, is the wheels': :attr:`WheelConfig.motor_lag_s`; ``sim: {motor_lag}`` in a file
    still sets it.)"""

    #: relative sigma of wheel-speed noise seen by odometry, every tick (docs/navigation.md)
    odometry_slip: float = 0.02
    #: relative sigma of each wheel's effective radius, drawn once per run (docs/navigation.md)
    wheel_scale: float = 0.02


@dataclass(frozen=True)
class TrayConfig:
    """The tray's places for glasses; None: no tray (drinks never run out)."""

    glasses: int | None = None


#: the two message types a command topic may take
CMD_TYPES = ("geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped")
#: where the ranges come from on a ROS robot: one Range topic per sensor, or one LaserScan
RANGE_SOURCES = ("range", "scan")
_ROS_NAME = re.compile(r"^/?[A-Za-z_~][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$")


@dataclass(frozen=True)
class RosConfig:
    """A robot behind rosbridge (``--driver ros``, ``docs/ros2.md``)."""

    url: str = "ws://localhost:9090"
    cmd_topic: str = "/cmd_vel"
    cmd_type: str = "geometry_msgs/msg/Twist"
    frame_id: str = "base_link"  # header.frame_id of a TwistStamped command
    odom_topic: str = "/odom"  # nav_msgs/msg/Odometry
    source: str = "range"  # "range": one sensor_msgs/msg/Range per sensor; "scan": a LaserScan
    range_topics: tuple[str, ...] = tuple(f"/range_{i}" for i in range(8))
    scan_topic: str = "/scan"
    scan_offset_m: tuple[float, float] = (0.0, 0.0)  # the lidar's origin in the base frame
    scan_yaw_deg: float = 0.0  # the lidar's mounting yaw in the base frame
    max_age_s: float = 0.5  # odometry or ranges older than this stop the robot
    connect_timeout_s: float = 5.0
    clock_tolerance_s: float = 1.0  # a robot clock further than this from ours is refused
    use_sim_time: bool = False  # follow the robot's /clock (a simulation) instead of the wall
    sensor_qos: str = "best_effort"  # --driver ros2: the readings' reliability QoS


@dataclass(frozen=True)
class RobotProfile:
    """A robot: its geometry, IR array, wheels, the glass it carries and its simulation.

    Args:
        name: the profile's name.
        radius_m: radius of the base disc, m (docs/robot.md#body).
        max_speed: the hardware's speed limit, m/s.
        ir: the IR array: port, bearings, ranges, covering sensors.
        wheels: the wheel servos: port, IDs, angles, radius, signs, motor lag.
        glass: the glass on the tray (the slosh model, docs/motion.md#the-slosh-model).
        sim: the simulator's odometry errors.
        source: the file it was read from.
    """

    name: str = "esther"
    radius_m: float = 0.25
    max_speed: float = 0.5  # m/s
    base: str = "holonomic"  # waiterbt's directions need a base that translates sideways
    ir: IRConfig = field(default_factory=IRConfig)
    wheels: WheelConfig = field(default_factory=WheelConfig)
    glass: GlassConfig = field(default_factory=GlassConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    ros: RosConfig = field(default_factory=RosConfig)
    tray: TrayConfig = field(default_factory=TrayConfig)
    source: str = "<built-in>"


DEFAULT = RobotProfile()

# the parameters of a profile file; each default is the profile's own (the dataclasses
# above), written there once
_TOP = [
    Param("robot", "str", default=RobotProfile.name, doc="profile name"),
    Param(
        "radius", "float", "m", RobotProfile.radius_m, "radius of the base disc", min=0.05, max=2.0
    ),
    Param(
        "max_speed",
        "float",
        "m/s",
        RobotProfile.max_speed,
        "hardware speed limit",
        min=0.0,
        exclusive_min=True,
    ),
    Param(
        "base",
        "choice",
        default=RobotProfile.base,
        doc="drive kind: waiterbt needs a holonomic one",
        choices=("holonomic", "differential"),
    ),
]
_IR = [
    Param("port", "str", default=IRConfig.port, doc="Multiflex serial port or pyserial URL"),
    Param("baud", "int", default=IRConfig.baud, min=1200),
    Param("bearings", "list", "deg", IRConfig.bearings_deg, "bearing of each of the 8 sensors"),
    Param(
        "fov", "float", "deg", IRConfig.fov_deg, "field of view of one sensor", min=1.0, max=90.0
    ),
    Param("min_range", "float", "m", IRConfig.min_range_m, "closer than this reads -inf", min=0.0),
    Param(
        "max_range",
        "float",
        "m",
        IRConfig.max_range_m,
        "farther than this reads +inf",
        min=0.1,
        max=20.0,
    ),
    Param(
        "noise_sigma",
        "float",
        "m",
        IRConfig.noise_sigma_m,
        "Gaussian range noise (simulator)",
        min=0.0,
    ),
    Param(
        "dropout",
        "float",
        None,
        IRConfig.dropout_prob,
        "chance a reading is lost (simulator)",
        min=0.0,
        max=1.0,
    ),
    Param(
        "max_age",
        "float",
        "s",
        IRConfig.max_age_s,
        "a frame older than this stops the robot",
        min=0.01,
    ),
    Param(
        "rate",
        "float",
        "Hz",
        IRConfig.rate_hz,
        "measurement rate, divided among the sensors",
        min=0.1,
        max=1e4,
    ),
    Param("cover", "list", None, None, "sensors covering each direction 1..8 (8 lists)"),
]
_MOTOR_LAG = Param(
    "motor_lag", "float", "s", WheelConfig.motor_lag_s, "first-order motor time constant", min=0.0
)
_WHEELS = [
    Param("port", "str", default=WheelConfig.port, doc="Dynamixel bus serial port"),
    Param("baud", "int", default=WheelConfig.baud, min=9600),
    Param("ids", "list", None, WheelConfig.ids, "servo IDs of wheels 0, 1, 2"),
    Param("angles", "list", "deg", WheelConfig.angles_deg, "angle of each wheel"),
    Param(
        "radius", "float", "m", WheelConfig.radius_m, "wheel radius", min=0.0, exclusive_min=True
    ),
    Param(
        "base",
        "float",
        "m",
        WheelConfig.base_m,
        "wheel distance from the centre",
        min=0.0,
        exclusive_min=True,
    ),
    Param(
        "max_speed",
        "float",
        "rad/s",
        WheelConfig.max_speed_rad_s,
        "wheel speed limit",
        min=0.0,
        exclusive_min=True,
    ),
    Param("signs", "list", None, WheelConfig.signs, "+1 or -1 per wheel (calibration)"),
    Param(
        "watchdog",
        "float",
        "s",
        WheelConfig.watchdog_s,
        "servo bus watchdog (0 disables)",
        min=0.0,
        max=2.54,
    ),
    _MOTOR_LAG,
]
_GLASS = [
    Param("radius", "float", "m", GlassConfig.radius_m, "inner radius", min=0.005, max=0.2),
    Param("fill", "float", "m", GlassConfig.fill_m, "liquid height", min=0.005, max=0.5),
    Param(
        "freeboard",
        "float",
        "m",
        GlassConfig.freeboard_m,
        "rim height above the liquid",
        min=0.0,
        exclusive_min=True,
    ),
    Param(
        "damping",
        "float",
        None,
        GlassConfig.damping,
        "damping ratio of the first slosh mode",
        min=0.0,
        max=1.0,
    ),
]
_SIM = [
    replace(_MOTOR_LAG, doc="the wheels' motor lag, as 'wheels: {motor_lag}' (older files)"),
    Param(
        "odometry_slip",
        "float",
        None,
        SimConfig.odometry_slip,
        "relative wheel-speed noise in odometry",
        min=0.0,
        max=1.0,
    ),
    Param(
        "wheel_scale",
        "float",
        None,
        SimConfig.wheel_scale,
        "relative error of each wheel's effective radius, drawn per run",
        min=0.0,
        max=0.5,
    ),
]
_ROS = [
    Param("url", "str", default=RosConfig.url, doc="rosbridge_server WebSocket URL"),
    Param("cmd_topic", "str", default=RosConfig.cmd_topic, doc="velocity command topic"),
    Param(
        "cmd_type", "choice", default=RosConfig.cmd_type, doc="its message type", choices=CMD_TYPES
    ),
    Param("frame_id", "str", default=RosConfig.frame_id, doc="frame of a TwistStamped command"),
    Param("odom_topic", "str", default=RosConfig.odom_topic, doc="nav_msgs/msg/Odometry topic"),
    Param(
        "source",
        "choice",
        default=RosConfig.source,
        doc="range topics or a scan",
        choices=RANGE_SOURCES,
    ),
    Param(
        "range_topics",
        "list",
        None,
        RosConfig.range_topics,
        "one sensor_msgs/msg/Range topic per sensor",
    ),
    Param("scan_topic", "str", default=RosConfig.scan_topic, doc="sensor_msgs/msg/LaserScan topic"),
    Param(
        "scan_offset", "vec2", "m", RosConfig.scan_offset_m, "the lidar's origin in the base frame"
    ),
    Param(
        "scan_yaw",
        "float",
        "deg",
        RosConfig.scan_yaw_deg,
        "the lidar's mounting yaw",
        min=-360.0,
        max=360.0,
    ),
    Param(
        "max_age",
        "float",
        "s",
        RosConfig.max_age_s,
        "older odometry or ranges stop the robot",
        min=0.01,
    ),
    Param(
        "connect_timeout",
        "float",
        "s",
        RosConfig.connect_timeout_s,
        "how long to try reaching rosbridge",
        min=0.1,
    ),
    Param(
        "clock_tolerance",
        "float",
        "s",
        RosConfig.clock_tolerance_s,
        "largest accepted robot clock offset",
        min=0.001,
    ),
    Param(
        "use_sim_time",
        "bool",
        default=RosConfig.use_sim_time,
        doc="follow the robot's /clock (a simulation)",
    ),
    Param(
        "sensor_qos",
        "choice",
        default=RosConfig.sensor_qos,
        doc="--driver ros2: the readings' QoS reliability",
        choices=("best_effort", "reliable"),
    ),
]
_TRAY = [
    Param(
        "glasses", "int", None, TrayConfig.glasses, "places for glasses on the tray", min=1, max=100
    )
]
_SECTIONS = {
    "ir": _IR,
    "wheels": _WHEELS,
    "glass": _GLASS,
    "sim": _SIM,
    "ros": _ROS,
    "tray": _TRAY,
}


def load_robot(path: str | Path | None) -> RobotProfile:
    """Load and check a robot profile.

    Args:
        path: the profile file (YAML, e.g. ``robots/esther.yaml``), or None for the built-in
            default.

    Returns:
        The profile; keys the file does not give keep their defaults.

    Raises:
        InvalidFile: every problem found, as ``FILE:LINE:COL: error: WHAT`` lines.
    """
    if path is None:
        return DEFAULT
    return load_checked(path, parse_robot)


def parse_robot(doc: Any, name: str, diags: Diagnostics) -> RobotProfile | None:
    """Check a loaded profile document; problems go to ``diags``."""
    reader = Reader(diags)
    top_mark = getattr(doc, "mark", Mark(name))
    top = reader.params(doc, _TOP, top_mark, "the robot profile", extra_keys=_SECTIONS)
    if not isinstance(doc, dict):
        return None
    values: dict[str, dict[str, Any]] = {}
    for section, params in _SECTIONS.items():
        sub = doc.get(section)
        mark = doc.value_mark(section) if isinstance(doc, MarkedMap) else top_mark
        values[section] = reader.params(sub, params, mark, f"section '{section}'") or {}
    if reader.problems:
        return None
    ir = values["ir"]
    wheels = values["wheels"]
    raw_ir, raw_wheels = _section(doc, "ir"), _section(doc, "wheels")
    bearings = _numbers(reader, raw_ir.get("bearings"), ir, "bearings", 8, "deg")
    angles = _numbers(reader, raw_wheels.get("angles"), wheels, "angles", 3, "deg")
    ids = _numbers(reader, raw_wheels.get("ids"), wheels, "ids", 3, None, integer=True)
    signs = _numbers(reader, raw_wheels.get("signs"), wheels, "signs", 3, None, integer=True)
    if signs is not None and any(s not in (1, -1) for s in signs):
        reader.error(_mark_in(doc, "wheels", "signs", top_mark), "'signs' must each be 1 or -1")
    if ids is not None and (len(set(ids)) != 3 or any(not 0 <= i <= 252 for i in ids)):
        reader.error(
            _mark_in(doc, "wheels", "ids", top_mark), "'ids' must be three different IDs 0..252"
        )
    cover = _cover(reader, raw_ir.get("cover"), _mark_in(doc, "ir", "cover", top_mark))
    if ir.get("min_range", 0) >= ir.get("max_range", 1):
        reader.error(
            _mark_in(doc, "ir", "min_range", top_mark), "'min_range' must be below 'max_range'"
        )
    if top is not None and top["base"] != "holonomic":
        reader.error(
            doc.value_mark("base") if isinstance(doc, MarkedMap) else top_mark,
            f"base '{top['base']}' cannot run waiterbt missions: they move in 8 directions "
            "without turning, which needs a holonomic base (omni or mecanum wheels)",
            "see docs/ros2.md",
        )
    motor_lag: float = wheels.get("motor_lag", WheelConfig.motor_lag_s)
    if "motor_lag" in _section(doc, "sim"):  # the older place of the wheels' lag
        if "motor_lag" in raw_wheels:
            reader.error(
                _mark_in(doc, "sim", "motor_lag", top_mark),
                "'motor_lag' is given in both 'wheels' and 'sim'",
                "keep 'wheels: {motor_lag: ...}'",
            )
        motor_lag = values["sim"]["motor_lag"]
    ros = _ros(reader, doc, values["ros"], len(bearings or ()), top_mark)
    if reader.problems or top is None or ros is None:
        return None
    # each list is None only after an error was reported
    assert bearings is not None and angles is not None and ids is not None and signs is not None
    return RobotProfile(
        name=top["robot"],
        radius_m=top["radius"],
        max_speed=top["max_speed"],
        base=top["base"],
        ir=IRConfig(
            port=ir["port"],
            baud=ir["baud"],
            bearings_deg=tuple(bearings),
            fov_deg=ir["fov"],
            min_range_m=ir["min_range"],
            max_range_m=ir["max_range"],
            noise_sigma_m=ir["noise_sigma"],
            dropout_prob=ir["dropout"],
            max_age_s=ir["max_age"],
            rate_hz=ir["rate"],
            cover=cover,
        ),
        wheels=WheelConfig(
            port=wheels["port"],
            baud=wheels["baud"],
            ids=tuple(ids),
            angles_deg=tuple(angles),
            radius_m=wheels["radius"],
            base_m=wheels["base"],
            max_speed_rad_s=wheels["max_speed"],
            signs=tuple(signs),
            watchdog_s=wheels["watchdog"],
            motor_lag_s=motor_lag,
        ),
        glass=GlassConfig(**{_GLASS_FIELDS[k]: v for k, v in values["glass"].items()}),
        sim=SimConfig(**{_SIM_FIELDS[k]: v for k, v in values["sim"].items() if k in _SIM_FIELDS}),
        ros=ros,
        tray=TrayConfig(glasses=values["tray"].get("glasses")),
        source=name,
    )


_GLASS_FIELDS = {
    "radius": "radius_m",
    "fill": "fill_m",
    "freeboard": "freeboard_m",
    "damping": "damping",
}
_SIM_FIELDS = {
    "odometry_slip": "odometry_slip",
    "wheel_scale": "wheel_scale",
}


def _section(doc: dict, name: str) -> dict:
    """The raw mapping of section ``name`` ({} when absent or left empty: ``wheels:``)."""
    raw = doc.get(name)
    return raw if isinstance(raw, dict) else {}


def _mark_in(doc: Any, section: str, key: str, default: Mark) -> Mark:
    sub = doc.get(section) if isinstance(doc, dict) else None
    if isinstance(sub, MarkedMap):
        return sub.value_mark(key)
    return default


def _numbers(
    reader: Reader,
    raw: Any,
    checked: dict[str, Any],
    key: str,
    count: int,
    unit: str | None,
    integer: bool = False,
) -> list | None:
    """A list of exactly ``count`` numbers (a default tuple passes through unchanged)."""
    value: Any = checked.get(key)
    if raw is None:
        return list(value)
    mark = getattr(raw, "mark", Mark("?"))
    if len(value) != count:
        reader.error(mark, f"'{key}' must list exactly {count} values, got {len(value)}")
        return None
    item = Param(key, "int" if integer else "float", unit)
    marks = raw.item_marks if isinstance(raw, MarkedList) else [mark] * count
    out = [reader.value(v, item, m, f"'{key}[{i}]'") for i, (v, m) in enumerate(zip(raw, marks))]
    if None in out:
        return None
    return out


def _cover(reader: Reader, raw: Any, mark: Mark) -> dict[int, tuple[int, ...]]:
    if raw is None:
        return dict(COVER_SENSORS)
    if len(raw) != 8:
        reader.error(mark, f"'cover' must list 8 sensor lists (directions 1..8), got {len(raw)}")
        return dict(COVER_SENSORS)
    out: dict[int, tuple[int, ...]] = {}
    marks = raw.item_marks if isinstance(raw, MarkedList) else [mark] * 8
    for n, (item, m) in enumerate(zip(raw, marks), start=1):
        if (
            not isinstance(item, list)
            or not item
            or any(isinstance(s, bool) or not isinstance(s, int) or not 0 <= s <= 7 for s in item)
        ):
            reader.error(m, f"'cover[{n - 1}]' must be a non-empty list of sensor numbers 0..7")
            continue
        out[n] = tuple(item)
    return out


def _ros(
    reader: Reader, doc: Any, ros: dict[str, Any], sensors: int, top_mark: Mark
) -> RosConfig | None:
    """The ``ros:`` section: topic names, the range source, and its sensor count."""
    if not ros:
        return None
    raw = doc.get("ros") if isinstance(doc, dict) else None
    raw = raw if isinstance(raw, dict) else {}

    def mark(key: str) -> Mark:
        return _mark_in(doc, "ros", key, top_mark)

    url = ros["url"]
    if not re.match(r"^wss?://[^/\s:]+(:\d+)?(/\S*)?$", url):
        reader.error(mark("url"), f"'url' must be a WebSocket URL like ws://host:9090, not '{url}'")
    for key in ("cmd_topic", "odom_topic", "scan_topic"):
        _ros_name(reader, ros[key], mark(key), f"'{key}'")
    topics = ros["range_topics"]
    if "range_topics" in raw:
        topic_marks = (
            raw["range_topics"].item_marks
            if isinstance(raw["range_topics"], MarkedList)
            else [mark("range_topics")] * len(topics)
        )
        if sensors and len(topics) != sensors:
            reader.error(
                mark("range_topics"),
                f"'range_topics' must list one topic per sensor ({sensors}), got {len(topics)}",
            )
        for i, (topic, m) in enumerate(zip(topics, topic_marks)):
            _ros_name(reader, topic, m, f"'range_topics[{i}]'")
    if reader.problems:
        return None
    return RosConfig(
        url=url,
        cmd_topic=ros["cmd_topic"],
        cmd_type=ros["cmd_type"],
        frame_id=ros["frame_id"],
        odom_topic=ros["odom_topic"],
        source=ros["source"],
        range_topics=tuple(str(t) for t in topics),
        scan_topic=ros["scan_topic"],
        scan_offset_m=tuple(ros["scan_offset"]),
        scan_yaw_deg=ros["scan_yaw"],
        max_age_s=ros["max_age"],
        connect_timeout_s=ros["connect_timeout"],
        clock_tolerance_s=ros["clock_tolerance"],
        use_sim_time=ros["use_sim_time"],
        sensor_qos=ros["sensor_qos"],
    )


def _ros_name(reader: Reader, name: Any, mark: Mark, what: str) -> None:
    if not isinstance(name, str) or not _ROS_NAME.match(name):
        reader.error(mark, f"{what} must be a ROS topic name like /cmd_vel, not {name!r}")
