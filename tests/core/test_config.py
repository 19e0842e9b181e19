"""Config resolution: defaults < env overrides < preset < experiment YAML < --set; strict types."""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass
from typing import Literal

import pytest
import yaml

from benchsuite import AlgorithmPlugin, UserError, param, registry
from benchsuite.config import (
    apply_overrides,
    check_ranges,
    field_ranges,
    is_numeric_type,
    leaf_fields,
    parse_assignment,
    valid_keys,
)


@dataclass(frozen=True)
class Inner:
    on: bool = param(True, "a switch")


@dataclass(frozen=True)
class Cfg:
    lr: float = param(1e-3, "learning rate")
    n: int = param(3, "count")
    arch: list[int] = param([64, 64], "layers")
    mode: Literal["a", "b"] = param("a", "mode")
    opt: float | None = param(None, "optional")
    inner: Inner = param(Inner(), "nested")


def _plugin(tmp_path) -> AlgorithmPlugin:
    overrides = tmp_path / "fake.yml"
    overrides.write_text("Swim*:\n  n: 10\n  lr: 0.5\nSwimmer-v5:\n  lr: 0.25\n")
    return AlgorithmPlugin(
        name="fake",
        description="",
        config_cls=Cfg,
        build=lambda *a: None,
        presets={"big": {"n": 20, "arch": [256, 256]}},
        env_overrides_file=overrides,
    )


def test_defaults_then_env_then_preset_then_yaml_then_set(tmp_path):
    plugin = _plugin(tmp_path)
    assert plugin.resolve_config("Hopper-v5") == Cfg()
    env_only = plugin.resolve_config("Swimmer-v5")
    assert (env_only.n, env_only.lr) == (10, 0.25)  # glob first, exact id on top
    with_preset = plugin.resolve_config("Swimmer-v5", "big")
    assert (with_preset.n, with_preset.arch, with_preset.lr) == (20, [256, 256], 0.25)
    full = plugin.resolve_config(
        "Swimmer-v5", "big", [("yaml", {"n": 30, "inner": {"on": False}}), ("--set", {"n": 40})]
    )
    assert (full.n, full.inner.on, full.arch) == (40, False, [256, 256])


def test_dotted_keys_and_type_coercion():
    cfg = apply_overrides(Cfg(), {"inner.on": False, "n": "1e3", "lr": 1, "opt": 0.5}, "test")
    assert (cfg.inner.on, cfg.n, cfg.lr, cfg.opt) == (False, 1000, 1.0, 0.5)
    assert isinstance(cfg.lr, float) and isinstance(cfg.n, int)
    assert valid_keys(Cfg) == ["lr", "n", "arch", "mode", "opt", "inner.on"]


@pytest.mark.parametrize(
    "overrides, message",
    [
        ({"nope": 1}, "Unknown config key 'nope'"),
        ({"n": 2.5}, "expects an integer"),
        ({"n": True}, "expects an integer"),
        ({"lr": "fast"}, "expects a number"),
        ({"inner.on": "yes"}, "expects true or false"),
        ({"mode": "c"}, "not one of a, b"),
        ({"arch": ["x"]}, "expects an integer"),
    ],
)
def test_bad_overrides_are_named(overrides, message):
    with pytest.raises(UserError, match=message):
        apply_overrides(Cfg(), overrides, "test")


def test_parse_assignment_reads_yaml_values():
    assert parse_assignment("net_arch=[32, 32]") == ("net_arch", [32, 32])
    assert parse_assignment("pruning.redundancy=false") == ("pruning.redundancy", False)
    with pytest.raises(UserError):
        parse_assignment("no-equals-sign")


def test_unknown_preset_is_refused(tmp_path):
    with pytest.raises(UserError, match="Unknown preset"):
        _plugin(tmp_path).resolve_config("Hopper-v5", "tiny")


def _numeric_keys_without_range(config_cls: type) -> list[str]:
    ranges = field_ranges(config_cls)
    leaves = leaf_fields(config_cls).items()
    return [k for k, (_, tp) in leaves if is_numeric_type(tp) and ranges[k] is None]


@pytest.mark.parametrize("name", sorted(registry.algorithms()))
def test_every_numeric_key_of_every_plugin_declares_its_range(name):
    plugin = registry.algorithm(name)
    assert _numeric_keys_without_range(plugin.config_cls) == []
    # Defaults, presets and every env override in the plugin's Zoo file are in range too.
    check_ranges(plugin.config_cls(), "(defaults)")
    for preset in plugin.presets:
        check_ranges(plugin.resolve_config("Hopper-v5", preset), f"(preset {preset})")
    if plugin.env_overrides_file is None:
        return
    listed = [i for env in registry.env_plugins() for i in env.listed_ids()]
    for pattern in yaml.safe_load(plugin.env_overrides_file.read_text()) or {}:
        ids = [i for i in listed if i == pattern or fnmatch.fnmatch(i, pattern)]
        assert ids, f"{plugin.env_overrides_file.name}: '{pattern}' matches no listed env id"
        for env_id in ids:
            for preset in (None, *plugin.presets):
                config = plugin.resolve_config(env_id, preset)
                check_ranges(config, f"({plugin.env_overrides_file.name}:{env_id}, {preset})")


@dataclass(frozen=True)
class RangedInner:
    p: float = param(0.5, "a probability", ge=0, le=1)


@dataclass(frozen=True)
class Outer:
    n: int = param(3, "a count", ge=1)
    sizes: list[int] = param([4, 4], "widths", gt=0)
    inner: RangedInner = param(RangedInner(), "nested")
    free: float = param(-3.0, "anything", free=True)


def test_range_check_names_key_value_and_range():
    check_ranges(Outer(), "(here)")
    with pytest.raises(UserError, match=r"'n' = 0 is out of range \(here\): allowed >= 1"):
        check_ranges(Outer(n=0), "(here)")
    with pytest.raises(UserError, match=r"'inner.p' = 1.5 .* allowed >= 0 and <= 1"):
        check_ranges(Outer(inner=RangedInner(p=1.5)), "(here)")
    with pytest.raises(UserError, match=r"'sizes' = \[4, -1\] \(item -1\)"):
        check_ranges(Outer(sizes=[4, -1]), "(here)")
    with pytest.raises(UserError, match="nan"):
        check_ranges(Outer(inner=RangedInner(p=float("nan"))), "(here)")
    assert _numeric_keys_without_range(Outer) == []
