"""Plugin discovery through entry points, and the import-direction rule."""

from __future__ import annotations

import ast
from collections.abc import Callable
from pathlib import Path

from benchsuite import registry
from benchsuite.plugins import AlgorithmPlugin, EnvPlugin

ROOT = Path(__file__).resolve().parents[2]


def test_builtin_algorithms_register_through_entry_points():
    algos = registry.algorithms()
    assert {"td3", "sac"} <= set(algos)
    assert all(isinstance(p, AlgorithmPlugin) for p in algos.values())


def test_no_plugin_of_ours_is_broken():
    registry.algorithms()
    registry.env_plugins()
    assert registry.BROKEN == {}


def test_env_plugins_sorted_by_priority_and_generic_fallback():
    plugins = registry.env_plugins()
    assert all(isinstance(p, EnvPlugin) for p in plugins)
    assert [p.priority for p in plugins] == sorted((p.priority for p in plugins), reverse=True)
    assert registry.env_plugin_for("Pendulum-v1").name in {p.name for p in plugins}
    info = registry.env_info("Pendulum-v1")
    assert (info.task, info.version, info.action_kind, info.action_dim) == (
        "Pendulum",
        "v1",
        "box",
        1,
    )


def _imported_modules(path: Path) -> set[str]:
    """The dotted names a module of this repository imports (``from a.b import c``: ``a.b``
    and ``a.b.c``), relative imports resolved against its package."""
    package = list(path.relative_to(ROOT).with_suffix("").parts[:-1])
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            module = ".".join([*base, *([node.module] if node.module else [])])
            names.add(module)
            names.update(f"{module}.{alias.name}" for alias in node.names)
    return names


def _offenders(rule: Callable[[str], bool]) -> dict[str, list[str]]:
    """Modules under benchsuite/ with the imported names that break ``rule``."""
    found = {
        str(path.relative_to(ROOT)): sorted(n for n in _imported_modules(path) if not rule(n))
        for path in (ROOT / "benchsuite").rglob("*.py")
    }
    return {module: names for module, names in found.items() if names}


def test_benchsuite_never_imports_plugins_by_name():
    assert _offenders(lambda name: name.split(".")[0] not in {"algorithms", "envs"}) == {}


def test_benchsuite_never_imports_test_support():
    """Synthetic runs (tests/support/synthetic.py) are for tests and benchmarks: the product
    reads and writes only real runs, and has no module of that name either."""
    assert _offenders(lambda name: name.split(".")[0] != "tests" and "synthetic" not in name) == {}
    assert list((ROOT / "benchsuite").rglob("*synthetic*")) == []
