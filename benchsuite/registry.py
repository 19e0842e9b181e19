"""Plugin discovery through entry points; lookup by name with helpful errors.

The built-in plugins register through the same entry points a third-party package uses, so
this module never imports ``algorithms`` or ``envs`` by name.
"""

from __future__ import annotations

import functools
from importlib.metadata import entry_points

from benchsuite.errors import UserError, unknown_name_error
from benchsuite.plugins import AlgorithmPlugin, EnvInfo, EnvPlugin

ALGORITHM_GROUP = "benchsuite.algorithms"
ENV_GROUP = "benchsuite.envs"


BROKEN: dict[str, str] = {}
"""Entry points that failed to load: ``{"group:name": reason}`` (shown by ``bench list``)."""


def _load_group(group: str, expected: type) -> dict[str, object]:
    found: dict[str, object] = {}
    for ep in entry_points(group=group):
        try:
            plugin = ep.load()
        except (ImportError, AttributeError) as exc:
            # One broken third-party plugin must not take the whole tool down.
            BROKEN[f"{group}:{ep.name}"] = f"{ep.value}: {type(exc).__name__}: {exc}"
            continue
        if not isinstance(plugin, expected):
            raise UserError(f"Entry point {ep.name} = {ep.value} is not a {expected.__name__}")
        found[plugin.name] = plugin
    return found


@functools.cache
def algorithms() -> dict[str, AlgorithmPlugin]:
    """Every registered algorithm plugin, by name."""
    return dict(sorted(_load_group(ALGORITHM_GROUP, AlgorithmPlugin).items()))  # type: ignore[arg-type]


@functools.cache
def env_plugins() -> list[EnvPlugin]:
    """Every registered environment plugin, highest priority first."""
    plugins = list(_load_group(ENV_GROUP, EnvPlugin).values())
    return sorted(plugins, key=lambda p: -p.priority)  # type: ignore[attr-defined]


def algorithm(name: str) -> AlgorithmPlugin:
    """The algorithm plugin called ``name`` (UserError listing the known ones otherwise)."""
    table = algorithms()
    if name not in table:
        raise unknown_name_error("algorithm", name, table)
    return table[name]


def env_plugin_for(env_id: str) -> EnvPlugin:
    """The highest-priority environment plugin that handles ``env_id``."""
    for plugin in env_plugins():
        if plugin.handles(env_id):
            return plugin
    known = {i for p in env_plugins() for i in p.listed_ids()}
    raise unknown_name_error("environment", env_id, known)


def env_info(env_id: str) -> EnvInfo:
    """Metadata of ``env_id`` from the plugin that handles it."""
    return env_plugin_for(env_id).info(env_id)
