"""The worlds and robot profiles that ship inside the package, named by name; every other
file named by its path (``docs/missions.md#files``).

A value with no ``/`` (nor ``\\``) that does not end in ``.yaml`` or ``.yml`` is a **name**:
``world: ballroom`` is ``waiterbt/data/worlds/ballroom.yaml`` wherever the mission is, and
``robot: esther_tray`` is ``waiterbt/data/robots/esther_tray.yaml``. Anything else is a
**path**, relative to the folder of the file that names it (or to the working directory, for
a command-line option): ``world: worlds/ballroom.yaml`` is that file beside the mission and
nothing else -- a path that is not there is an error, never a shipped file of the same name.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from waiterbt.core.errors import UsageError
from waiterbt.core.params import did_you_mean

#: the package's own data: ``worlds/`` and ``robots/`` (``missions/worlds`` and ``robots/``
#: in the repository are links to them)
DATA = Path(__file__).resolve().parent.parent / "data"

#: the kinds of file a name may stand for, and the folder of ``DATA`` that holds them
FOLDERS = {"world": "worlds", "map": "worlds", "robot": "robots"}

_SUFFIXES = (".yaml", ".yml")


def is_name(value: str) -> bool:
    """Whether ``value`` names a shipped file (no ``/`` or ``\\``, no ``.yaml`` ending)."""
    text = value.strip()
    return (
        bool(text)
        and text not in (".", "..")
        and not any(sep in text for sep in "/\\")
        and not text.lower().endswith(_SUFFIXES)
    )


def names(kind: str) -> list[str]:
    """The names of the shipped files of ``kind`` (``world``, ``map`` or ``robot``), sorted."""
    return sorted(p.stem for p in (DATA / FOLDERS[kind]).glob("*.yaml"))


def shipped_path(kind: str, name: str) -> Path | None:
    """The shipped file of ``kind`` called ``name``, or None if there is none."""
    if not is_name(name):
        return None
    path = DATA / FOLDERS[kind] / f"{name.strip()}.yaml"
    return path if _is_file(path) else None


def _is_file(path: Path) -> bool:
    """``path.is_file()``, False for a name the system refuses (too long, ...)."""
    try:
        return path.is_file()
    except OSError:
        return False


def _short(value: str) -> str:
    """``value`` as an error message shows it: at most 60 characters."""
    return value if len(value) <= 60 else f"{value[:57]}..."


def shipped_name(kind: str, path: str | Path) -> str | None:
    """The name of ``path`` if it is (a link to) a shipped file of ``kind``, else None."""
    real = Path(path).resolve()
    if real.parent == DATA / FOLDERS[kind] and real.suffix == ".yaml" and real.is_file():
        return real.stem
    return None


@dataclass(frozen=True)
class Located:
    """Where a ``world:``/``robot:``/``map:`` value leads: a file, or why it leads nowhere."""

    path: Path | None
    message: str = ""  # what is wrong, when ``path`` is None
    hint: str | None = None


def locate(kind: str, value: str, folder: Path, against: str | None = None) -> Located:
    """Resolve a ``kind`` value (a shipped name or a path) against ``folder``.

    Args:
        kind: ``world``, ``map`` or ``robot`` (what the value is called in messages).
        value: the value as written.
        folder: the folder a relative path is relative to.
        against: how messages name ``folder`` (default: the folder itself, with a ``/``).

    Returns:
        The file, or no file with a message and a hint ("did you mean", the shipped name).
    """
    shown = against if against is not None else _shown(folder)
    if is_name(value):
        path = shipped_path(kind, value)
        if path is not None:
            return Located(path)
        known = names(kind)
        hint = did_you_mean(value.strip(), known) or (
            f"the shipped {_noun(kind)}s are {', '.join(known)}"
        )
        for beside in (value, f"{value}.yaml"):
            if _is_file(folder / beside):
                written = beside if beside.endswith(".yaml") else f"./{beside}"
                noun = _noun(kind)
                hint = (
                    f"a name means a shipped {noun}; for the file in {shown} "
                    f"write '{kind}: {written}'"
                )
        return Located(None, f"no shipped {_noun(kind)} named '{_short(value)}'", hint)
    path = folder / value
    try:
        if path.is_file():
            return Located(path)
    except OSError as exc:  # a name the system refuses (too long, ...): no file there
        return Located(None, f"{kind} file '{_short(value)}' cannot be opened: {exc.strerror}")
    what = "is a directory" if path.is_dir() else "not found"
    where = "" if Path(value).is_absolute() else f" (relative to {shown})"
    name = Path(value).name
    stem = name[: -len(Path(value).suffix)] if Path(value).suffix in _SUFFIXES else name
    shipped = shipped_path(kind, stem) is not None
    named = f"the shipped {stem} is '{kind}: {stem}'" if shipped else None
    return Located(None, f"{kind} file '{value}' {what}{where}", named)


def resolve_option(kind: str, value: str | Path, option: str) -> Path:
    """A command-line option's file (``--world``, ``--robot``): a shipped name, or a path
    relative to the working directory; raise :class:`UsageError` if it leads nowhere."""
    if isinstance(value, Path):
        value = str(value)
    found = locate(kind, value, Path.cwd(), against="the working directory")
    if found.path is None:
        hint = f"; {found.hint}" if found.hint else ""
        raise UsageError(f"{option}: {found.message}{hint}")
    return found.path


def _noun(kind: str) -> str:
    return "world" if kind == "map" else kind


def _shown(folder: Path) -> str:
    text = folder.as_posix()
    return "./" if text in ("", ".") else text.rstrip("/") + "/"


__all__ = [
    "DATA",
    "FOLDERS",
    "Located",
    "is_name",
    "locate",
    "names",
    "resolve_option",
    "shipped_name",
    "shipped_path",
]
