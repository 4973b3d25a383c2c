"""The files a run is given besides its mission's (``--world``, ``--robot``, a sweep's
worlds), each resolved and read once, where the command or the API receives it.

A mission's own robot, world, map and includes are read by its loader
(``waiterbt/mission/loader.py``) into the :class:`~waiterbt.mission.model.Mission`; these two
read the overrides, so nothing after the entry reads a file (``docs/architecture.md``).
"""

from __future__ import annotations

from pathlib import Path

from waiterbt.core.shipped import resolve_option
from waiterbt.robot.profile import RobotProfile, load_robot
from waiterbt.world.model import World, load_world


def robot_option(value: str | Path, option: str = "robot") -> RobotProfile:
    """The robot profile a name (``esther``) or a path names, read once.

    Raises:
        UsageError: no such shipped profile or file (the message names ``option``).
        InvalidFile: the profile's problems, located.
    """
    return load_robot(resolve_option("robot", value, option))


def world_option(value: str | Path, option: str = "world") -> World:
    """The world a name (``ballroom``) or a path names, read once (a randomised one as
    written: sample it per seed).

    Raises:
        UsageError: no such shipped world or file (the message names ``option``).
        InvalidFile: the world's problems, located.
    """
    return load_world(resolve_option("world", value, option))


__all__ = ["robot_option", "world_option"]
