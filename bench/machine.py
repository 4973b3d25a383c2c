"""The machine a benchmark ran on: platform, CPU model, cores, Python (one line)."""

from __future__ import annotations

import os
import platform


def cpu_model() -> str:
    """The CPU model name from /proc/cpuinfo (or the platform's processor string)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_line() -> str:
    return (
        f"machine: {platform.platform()}, {cpu_model()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}"
    )


def print_profile(fn, *args, top: int = 15) -> None:  # noqa: ANN001 - any callable
    """Run ``fn(*args)`` under cProfile and print the ``top`` items by own time."""
    import cProfile
    import pstats

    profiler = cProfile.Profile()
    profiler.enable()
    fn(*args)
    profiler.disable()
    pstats.Stats(profiler).sort_stats("tottime").print_stats(top)
