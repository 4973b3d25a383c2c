"""The package's import graph: no cycles (not even deferred ones) and no layer imports a higher one.

Every ``import`` statement counts, wherever it is: at module level, inside a function, or
under ``if TYPE_CHECKING:``. A deferred import still ties the two modules together, so
it is a cycle all the same. The layers, lowest first, are listed in ``LAYERS``
(see docs/architecture.md); a module may import its own layer and the layers below.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE_DIR = Path(__file__).resolve().parent.parent / "waiterbt"

# Lowest first. Each entry is one layer: the names in it are the sub-packages (or top-level
# modules) of waiterbt that belong to it. "top" holds waiterbt/__init__.py and the entry
# points, which may import anything.
LAYERS: list[tuple[str, ...]] = [
    ("core", "kernel"),
    ("robot",),
    ("motion",),
    ("bt",),
    ("world",),
    ("nav",),
    ("sim",),
    ("drivers",),
    ("nodes",),
    ("plugins",),
    ("mission",),
    ("runtime",),
    ("record", "interop", "tools", "view"),
    ("commands",),
    ("__init__", "__main__", "cli", "api", "testing"),
]


def module_files(root: Path, package: str) -> dict[str, Path]:
    """Map each module's dotted name to its file, for the package in directory ``root``."""
    modules = {}
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        modules[".".join([package, *parts])] = path
    return modules


def _resolve(name: str, modules: dict[str, Path]) -> str | None:
    """The module of ``modules`` that importing ``name`` runs: itself, or its closest parent."""
    while name:
        if name in modules:
            return name
        name = name.rpartition(".")[0]
    return None


def imports_of(module: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """The package's modules that ``module`` imports anywhere in its source."""
    tree = ast.parse(path.read_text(), filename=str(path))
    is_package = path.name == "__init__.py"
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                base = base[: len(base) - node.level + (1 if is_package else 0)]
                prefix = ".".join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module or ""
            # ``from a import b`` imports the module a.b when there is one, else a name of a.
            targets = [f"{prefix}.{alias.name}" for alias in node.names]
        else:
            continue
        for target in targets:
            resolved = _resolve(target, modules)
            if resolved is not None and resolved != module:
                found.add(resolved)
    return found


def import_graph(root: Path, package: str) -> dict[str, set[str]]:
    """Each module of the package mapped to the package's modules it imports."""
    modules = module_files(root, package)
    return {name: imports_of(name, path, modules) for name, path in modules.items()}


def find_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for succ in sorted(graph.get(node, ())):
            if succ not in index:
                visit(succ)
                low[node] = min(low[node], low[succ])
            elif succ in on_stack:
                low[node] = min(low[node], index[succ])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return sorted(cycles)


def layer_of(module: str, layers: list[tuple[str, ...]]) -> int:
    """The rank of a module's layer (0 is the lowest); KeyError for a part with no layer."""
    parts = module.split(".")
    part = parts[1] if len(parts) > 1 else "__init__"
    for rank, names in enumerate(layers):
        if part in names:
            return rank
    raise KeyError(f"{module}: {part!r} is in no layer of tests/test_architecture.py LAYERS")


#: the simulator (waiterbt.sim) is the simulator driver's: below the top layer only it imports
#: the package; everything else sees the world through waiterbt.world (docs/architecture.md)
SIM_PACKAGE = "sim"
SIM_IMPORTERS: tuple[str, ...] = (
    "sim",
    "drivers.sim",
    "commands",
    "tools",
    "api",
    "testing",
    "cli",
)


def sim_violations(
    graph: dict[str, set[str]],
    package: str,
    sim: str = SIM_PACKAGE,
    allowed: tuple[str, ...] = SIM_IMPORTERS,
) -> list[str]:
    """Each import of the ``sim`` sub-package by a module outside ``allowed`` (sub-packages or
    modules, dotted below ``package``), as ``"importer -> imported"``."""

    def within(module: str, names: tuple[str, ...]) -> bool:
        return any(
            module == f"{package}.{n}" or module.startswith(f"{package}.{n}.") for n in names
        )

    return [
        f"{importer} -> {imported}"
        for importer, targets in sorted(graph.items())
        if not within(importer, allowed) and importer not in (package, f"{package}.__main__")
        for imported in sorted(targets)
        if within(imported, (sim,))
    ]


def layer_violations(graph: dict[str, set[str]], layers: list[tuple[str, ...]]) -> list[str]:
    """Each import of a higher layer, as ``"importer -> imported"``."""
    return [
        f"{importer} -> {imported}"
        for importer, targets in sorted(graph.items())
        for imported in sorted(targets)
        if layer_of(imported, layers) > layer_of(importer, layers)
    ]


# --- the checker, on small packages planted in tmp_path --------------------------------------


def _plant(root: Path, files: dict[str, str]) -> Path:
    for relative, text in files.items():
        path = root / "pkg" / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root / "pkg"


TOY_LAYERS: list[tuple[str, ...]] = [("low",), ("high",), ("__init__",)]


def test_checker_finds_a_deferred_cycle(tmp_path):
    root = _plant(
        tmp_path,
        {
            "__init__.py": "",
            "low/__init__.py": "",
            "low/a.py": "def f():\n    from pkg.low import b\n    return b\n",
            "low/b.py": "from . import a\n",
        },
    )
    assert find_cycles(import_graph(root, "pkg")) == [["pkg.low.a", "pkg.low.b"]]


def test_checker_finds_a_type_checking_cycle_through_a_package(tmp_path):
    root = _plant(
        tmp_path,
        {
            "__init__.py": "",
            "low/__init__.py": "from .a import A\n",
            "low/a.py": "class A:\n    pass\n",
            "low/c.py": (
                "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..low import A\n"
            ),
            "low/d.py": "import pkg.low.c\n",
        },
    )
    graph = import_graph(root, "pkg")
    assert graph["pkg.low.c"] == {"pkg.low"}  # A is a name of the package, not a module
    assert graph["pkg.low.d"] == {"pkg.low.c"}
    assert find_cycles(graph) == []
    (root / "low" / "a.py").write_text("import pkg.low.d\n")
    assert find_cycles(import_graph(root, "pkg")) == [
        ["pkg.low", "pkg.low.a", "pkg.low.c", "pkg.low.d"]
    ]


def test_checker_finds_a_lower_layer_importing_a_higher_one(tmp_path):
    root = _plant(
        tmp_path,
        {
            "__init__.py": "from pkg.high import h\n",
            "low/__init__.py": "",
            "low/a.py": "def f():\n    import pkg.high.h\n",
            "high/__init__.py": "",
            "high/h.py": "from pkg.low.a import f\n",
        },
    )
    graph = import_graph(root, "pkg")
    assert layer_violations(graph, TOY_LAYERS) == ["pkg.low.a -> pkg.high.h"]
    assert find_cycles(graph) == [["pkg.high.h", "pkg.low.a"]]


def test_checker_rejects_a_module_in_no_layer(tmp_path):
    root = _plant(tmp_path, {"__init__.py": "", "stray.py": "import pkg\n"})
    with pytest.raises(KeyError, match="stray"):
        layer_violations(import_graph(root, "pkg"), TOY_LAYERS)


def test_checker_finds_a_deferred_import_of_the_simulator(tmp_path):
    root = _plant(
        tmp_path,
        {
            "__init__.py": "from pkg.sim import s\n",
            "sim/__init__.py": "",
            "sim/s.py": "from pkg.world import w\n",
            "world/__init__.py": "",
            "world/w.py": "",
            "nav/__init__.py": "",
            "nav/n.py": "def f():\n    from pkg.world import w\n",
            "drivers/__init__.py": "",
            "drivers/sim.py": "import pkg.sim.s\n",
            "drivers/hw.py": "",
        },
    )
    assert sim_violations(import_graph(root, "pkg"), "pkg") == []
    (root / "nav" / "n.py").write_text("def f():\n    from pkg.sim.s import S\n")
    (root / "drivers" / "hw.py").write_text("from pkg.sim import s\n")
    assert sim_violations(import_graph(root, "pkg"), "pkg") == [
        "pkg.drivers.hw -> pkg.sim.s",
        "pkg.nav.n -> pkg.sim.s",
    ]


# --- the package itself ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def graph():
    return import_graph(PACKAGE_DIR, "waiterbt")


def test_the_graph_sees_the_package(graph):
    assert len(graph) > 50
    assert "waiterbt.motion.limits" in graph["waiterbt.motion.engine"]


def test_no_import_cycles(graph):
    assert find_cycles(graph) == []


def test_no_layer_imports_a_higher_one(graph):
    assert layer_violations(graph, LAYERS) == []


def test_only_the_simulator_driver_and_the_top_layer_import_the_simulator(graph):
    assert sim_violations(graph, "waiterbt") == []


def test_the_map_does_not_import_the_simulator_or_navigation(graph):
    bad = [
        f"{importer} -> {imported}"
        for importer, targets in graph.items()
        if importer.startswith("waiterbt.world")
        for imported in targets
        if imported.startswith(("waiterbt.sim", "waiterbt.nav", "waiterbt.drivers"))
    ]
    assert bad == []


@pytest.mark.parametrize("low", ["motion", "bt", "world", "sim"])
def test_motion_bt_and_sim_do_not_import_runtime_tools_or_commands(graph, low):
    forbidden = ("waiterbt.runtime", "waiterbt.tools", "waiterbt.commands")
    bad = [
        f"{importer} -> {imported}"
        for importer, targets in graph.items()
        if importer.startswith(f"waiterbt.{low}")
        for imported in targets
        if imported.startswith(forbidden)
    ]
    assert bad == []


# --- drivers by capability (waiterbt/drivers/simulated.py) ------------------------------------


def name_decisions(path: Path) -> list[str]:
    """Each comparison of a driver's name with a string in ``path``, as ``"file:line"``: what a
    run does must follow the interface a driver implements, never its name."""
    tree = ast.parse(path.read_text(), filename=str(path))
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Compare):
            continue
        sides = [node.left, *node.comparators]
        named = any("driver" in ast.unparse(s) for s in sides if not isinstance(s, ast.Constant))
        text = any(isinstance(s, ast.Constant) and isinstance(s.value, str) for s in sides)
        if named and text:
            found.append(f"{path.name}:{node.lineno}")
    return found


def test_checker_finds_a_decision_by_the_driver_s_name(tmp_path):
    path = tmp_path / "m.py"
    path.write_text(
        'capped = run.driver.name == "sim"\nok = isinstance(d, SimulatedTime)\n'
        'sim = options.driver != "hardware"\nleaf = node.name == "sim"\n'
    )
    assert name_decisions(path) == ["m.py:1", "m.py:3"]


def test_no_part_of_a_run_decides_by_the_driver_s_name():
    parts = ("runtime", "record", "interop", "tools", "api.py", "testing.py")
    bad = [
        hit
        for path in sorted(PACKAGE_DIR.rglob("*.py"))
        if path.relative_to(PACKAGE_DIR).parts[0] in parts
        for hit in name_decisions(path)
    ]
    assert bad == []


def test_the_driver_base_has_only_what_every_robot_has():
    from waiterbt.drivers.base import Driver

    public = {n for n in vars(Driver) if not n.startswith("_") and callable(getattr(Driver, n))}
    assert public == {"open", "read", "command", "advance", "stop", "close"}


def test_recorders_see_the_run_through_its_view_not_the_runner_or_the_nodes(graph):
    recorders = [m for m in graph if m.startswith("waiterbt.record")] + ["waiterbt.interop.btlog"]
    bad = [
        f"{m} -> {imported}"
        for m in recorders
        for imported in graph[m]
        if imported == "waiterbt.runtime.runner" or imported.startswith("waiterbt.nodes")
    ]
    assert bad == []


def world_samplings(path: Path) -> list[str]:
    """Where ``path`` loads a world file and samples it in one expression
    (``sample_world(load_world(...), seed)``): that is :func:`world_of_seed`'s, once."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if not (isinstance(node, ast.Call) and getattr(node.func, "id", None) == "sample_world"):
            continue
        if any(isinstance(a, ast.Call) and getattr(a.func, "id", "") == "load_world"
               for a in node.args):  # fmt: skip
            found.append(f"{path.name}:{node.lineno}")
    return found


def test_checker_finds_a_world_loaded_and_sampled_in_place(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("w = sample_world(load_world(p), seed)\nv = sample_world(base, seed)\n")
    assert world_samplings(path) == ["m.py:1"]


def test_a_world_file_is_loaded_and_sampled_in_one_place():
    hits = [hit for path in sorted(PACKAGE_DIR.rglob("*.py")) for hit in world_samplings(path)]
    assert [hit.split(":")[0] for hit in hits] == ["randomise.py"], hits  # world_of_seed


#: the functions that read a mission's files (docs/architecture.md#the-resolved-mission)
FILE_LOADERS = {
    "load_mission",
    "check_mission",
    "load_runnable",
    "check_file",
    "peek_kind",
    "load_world",
    "load_map",
    "world_of_seed",
    "load_robot",
    "robot_option",
    "world_option",
    "load_file",
    "load_checked",
    "read_text",
}
#: where they may be called: the layers that define them, the mission layer (which resolves
#: a mission), the entry points (commands, the API, testing), and the layers that read files
#: of their own kinds (BT.CPP XML, the live view's reload of an edited file)
LOADING_ALLOWED = ("core", "robot", "world", "mission", "commands", "interop", "view", "top")
#: and the two entries below the top layer, for what they are given as a name or a path:
#: ``RunOptions(robot=..., world=...)`` (the runner reads such an override once; the
#: commands and ``waiterbt.api`` pass loaded objects) and ``plan_sweep(FILE, worlds=...)``
#: (the sweep's client, before any run; its workers read nothing)
ENTRIES = {
    ("runtime/runner.py", "_robot_of", "robot_option"),
    ("runtime/runner.py", "_world_of", "world_option"),
    ("tools/sweep.py", "plan_sweep", "load_mission"),
    ("tools/sweep.py", "plan_sweep", "world_option"),
}


def loader_calls(path: Path) -> list[tuple[str, str, int]]:
    """Where ``path`` calls one of :data:`FILE_LOADERS`: (the function it is in, the
    loader, the line). ``x.read_text()`` is a :class:`~pathlib.Path`'s, not the loader."""
    found = []

    def visit(node: ast.AST, within: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                visit(child, child.name)
                continue
            if isinstance(child, ast.Call):
                func = child.func
                if isinstance(func, ast.Name):
                    name = func.id
                else:
                    name = getattr(func, "attr", "")
                    name = "" if name == "read_text" else name
                if name in FILE_LOADERS:
                    found.append((within, name, child.lineno))
            visit(child, within)

    visit(ast.parse(path.read_text(encoding="utf-8")), "")
    return found


def test_checker_finds_a_loader_call(tmp_path):
    path = tmp_path / "m.py"
    path.write_text(
        "def f(p):\n    return world_of_seed(p, 1)\n"
        "r = profile.load_robot(x)\nv = mission.world\nt = p.read_text()\n"
    )
    assert loader_calls(path) == [("f", "world_of_seed", 2), ("", "load_robot", 3)]


def test_nothing_after_the_load_reads_a_mission_s_files():
    # the runner, the tools (sweep, tune, plot, stats), the recorders, the drivers, the nodes
    # and navigation take the resolved mission (waiterbt/mission/model.py); they never read
    # its files again
    top = {"__init__", "__main__", "cli", "api", "testing"}
    bad = []
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        part = path.relative_to(PACKAGE_DIR).parts[0].removesuffix(".py")
        if ("top" if part in top else part) in LOADING_ALLOWED:
            continue
        where = path.relative_to(PACKAGE_DIR).as_posix()
        bad += [
            f"{where}:{line}: {name} in {within or 'the module'}"
            for within, name, line in loader_calls(path)
            if (where, within, name) not in ENTRIES
        ]
    assert bad == []
