"""waiterbt: behaviour trees in YAML for an omnidirectional waiter robot.

The public API (``docs/api.md``): load, validate and run missions, and the types node and
driver plug-ins build on::

    import waiterbt

    summary = waiterbt.run_mission(waiterbt.load_mission("missions/rhombus.yaml"))
    print(summary.status)

The names are imported on first use (``waiterbt.run_mission`` loads the runner then), so
``import waiterbt`` itself costs nothing; they live in :mod:`waiterbt.api`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from waiterbt.core.version import __version__ as __version__

if TYPE_CHECKING:
    # for type checkers: the names of waiterbt.api.__all__, the one list of the public API
    from waiterbt.api import *  # noqa: F403


def _public() -> list[str]:
    """``waiterbt.__all__``: the API's names (``waiterbt.api.__all__``) and ``__version__``."""
    import importlib

    return [*importlib.import_module("waiterbt.api").__all__, "__version__"]


def __getattr__(name: str) -> Any:
    # PEP 562: the API is imported when first used, not by "import waiterbt"; so is the list
    # of its names, which is written once, in waiterbt.api (docs/api.md)
    if name == "__all__":
        value: Any = _public()
    elif name.startswith("__") or name not in _public():
        raise AttributeError(f"module 'waiterbt' has no attribute {name!r}")
    else:
        import importlib

        value = getattr(importlib.import_module("waiterbt.api"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_public()))
