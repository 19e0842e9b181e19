"""Plugin discovery through entry points, and the import-direction rule."""

from __future__ import annotations

import ast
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
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


def test_benchsuite_never_imports_plugins_by_name():
    offenders = {
        str(path.relative_to(ROOT)): sorted(_imported_modules(path) & {"algorithms", "envs"})
        for path in (ROOT / "benchsuite").rglob("*.py")
    }
    assert {k: v for k, v in offenders.items() if v} == {}
