"""Bad input: a clear message, exit status 2, and nothing written."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.support.runs import TINY, run_dir

BASE = ["--algo", "td3", "--env", "Pendulum-v1", "--steps", "100"]
E = "algo: [td3]\nenv: [Pendulum-v1]\nsteps: 100\n"  # a valid experiment file, quick to run


def _without(args: list[str], flag: str) -> list[str]:
    i = args.index(flag)
    return args[:i] + args[i + 2 :]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--algo", "td4", "--env", "Pendulum-v1"], "Did you mean 'td3'"),
        (["--algo", "td3", "--env", "Pendulum-v9"], "Unknown environment 'Pendulum-v9'"),
        ([*BASE, "--set", "learning_rat=0.1"], "Did you mean 'learning_rate'"),
        ([*BASE, "--set", "learning_starts=soon"], "expects an integer"),
        ([*BASE, "--set", "net_arch=[a]"], "expects an integer"),
        ([*BASE, "--seeds", "0"], "--seeds must be positive"),
        ([*_without(BASE, "--steps"), "--steps", "0"], "--steps must be a positive"),
        ([*BASE, "--eval-every", "-5"], "--eval-every must be a positive"),
        ([*BASE, "--preset", "huge"], "Unknown preset 'huge'"),
        (["--algo", "td3", "--env", "CartPole-v1"], "discrete action space"),
        ([*BASE, "--seed-list", "1,x"], "--seed-list expects"),
        ([*BASE, "--seeds", "2", "--seed-list", "3,5"], "either seeds or seed_list"),
        (
            [*BASE, "--set", "learning_rate=-0.1"],
            "'learning_rate' = -0.1 is out of range (algorithm 'td3' on Pendulum-v1): allowed > 0",
        ),
        ([*BASE, "--set", "gamma=1.5"], "'gamma' = 1.5 is out of range"),
        ([*BASE, "--set", "net_arch=[64,0]"], "'net_arch' = [64, 0] (item 0) is out of range"),
        (
            ["--algo", "aeap", "--env", "Pendulum-v1", "--set", "pruning.xi=0"],
            "'pruning.xi' = 0.0 is out of range (algorithm 'aeap' on Pendulum-v1): allowed > 0",
        ),
        (["--algo", "sac", "--env", "Pendulum-v1", "--set", "ent_coef_init=0"], "allowed > 0"),
        (  # targets frozen for ever
            ["--algo", "sac", "--env", "Pendulum-v1", "--set", "tau=0"],
            "'tau' = 0.0 is out of range (algorithm 'sac' on Pendulum-v1): allowed > 0 and <= 1",
        ),
        ([*BASE, "--set", "gradient_steps=0"], "'gradient_steps' = 0 is out of range"),
        ([*BASE, "--finish-by", "soon"], "--finish-by expects a positive duration"),
        ([*BASE, "--finish-by", "1h", "--no-estimate"], "--finish-by plans with the cost estimate"),
    ],
)
def test_bad_cli_input(bench, tmp_path, args, message):
    out = tmp_path / "results"
    result = bench("run", *args, "--out", str(out))
    assert result.code == 2
    assert message in " ".join(result.err.split()), result.err
    assert not out.exists()


def test_wrong_option_type_is_a_usage_error(bench, tmp_path):
    result = bench("run", *BASE, "--seeds", "three", "--out", str(tmp_path / "r"))
    assert result.code == 2 and not (tmp_path / "r").exists()


@pytest.mark.parametrize(
    "text, message",
    [
        ("algo: [td3\nenv: x", "Malformed YAML"),
        (E + "step: 5\n", "unknown field(s) ['step']"),
        ("- just\n- a list\n", "expected a mapping"),
        (E + "seeds: '3'\n", "--seeds must be a positive integer, got '3'"),
        (E + "seeds: 2.5\n", "--seeds must be a positive integer, got 2.5"),
        (E + "seed_list: 3\n", "seed_list must be a list of integers, got 3"),
        (E + "seed_list: [a]\n", "seed_list must be a list of integers, got ['a']"),
        (E + "experiment: 5\n", "Bad experiment name 5"),
        (E + "experiment: '..'\n", "Bad experiment name '..'"),
        (E + "workers: true\n", "--workers must be a positive integer, got True"),
        (E + "preset: [a]\n", "'preset' must be a preset name"),
        ("algo: [1]\nenv: [Pendulum-v1]\n", "'algo' must be a list of names, got [1]"),
        ("algo: [td3]\nenv: [1]\n", "'env' must be a list of names, got [1]"),
        (E + "config:\n  td3:\n", "'config' block 'td3' must be a mapping of key: value"),
        (E + "config:\n  td3: [1]\n", "'config' block 'td3' must be a mapping"),
        (
            "algo: [v]\nenv: [Pendulum-v1]\nsteps: 100\nvariants:\n  v: {algo: td3, config: [1]}\n",
            "variant 'v': 'config' must be a mapping",
        ),
        (
            "algo: [v]\nenv: [Pendulum-v1]\nsteps: 100\nvariants:\n  v: {algo: 5}\n",
            "variant 'v': 'algo' must name a plugin, got 5",
        ),
        (
            "algo: [v]\nenv: [Pendulum-v1]\nsteps: 100\nvariants:\n  v: {algo: td3, preset: 5}\n",
            "variant 'v': 'preset' must be a preset name, got 5",
        ),
    ],
)
def test_bad_experiment_file(bench, tmp_path, text, message):
    exp = tmp_path / "exp.yaml"
    exp.write_text(text)
    result = bench("run", str(exp), "--out", str(tmp_path / "r"))
    assert result.code == 2 and message in " ".join(result.err.split()), result.err
    assert "Traceback" not in result.err
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("out, shown", [("5", "5"), ("null", "None"), ("''", "''")])
def test_bad_out_field_in_an_experiment_file(bench, tmp_path, monkeypatch, out, shown):
    monkeypatch.chdir(tmp_path)  # no --out: the file's own field is used
    (tmp_path / "exp.yaml").write_text(E + f"out: {out}\n")
    result = bench("run", "exp.yaml")
    assert result.code == 2, result.out
    assert f"'out' must be a folder path, got {shown}" in result.err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["exp.yaml"]


@pytest.mark.parametrize("flag", ["--run-timeout", "--ray-cpus-per-run"])
@pytest.mark.parametrize("value", ["nan", "inf", "0", "-1"])
def test_timeouts_and_cpus_must_be_positive_and_finite(bench, tmp_path, flag, value):
    result = bench("run", *BASE, flag, value, "--out", str(tmp_path / "r"))
    assert result.code == 2, result.err
    assert f"{flag} must be a positive number" in result.err
    assert not (tmp_path / "r").exists()


def test_report_into_a_file_is_refused_and_the_file_kept(bench, tmp_path):
    demo = Path(__file__).resolve().parents[2] / "results" / "reference" / "demo"
    target = tmp_path / "report"
    target.write_text("mine")
    result = bench("report", str(demo), "--no-figures", "--out", str(target))
    assert result.code == 2 and "cannot write the report to" in " ".join(result.err.split())
    assert target.read_text() == "mine"


def test_missing_experiment_file(bench, tmp_path):
    result = bench("run", str(tmp_path / "nope.yaml"))
    assert result.code == 2 and "not found" in result.err


def test_existing_folder_with_other_content_is_never_overwritten(bench, tmp_path):
    args = ["run", "--algo", "td3", "--env", "Pendulum-v1", "--out", str(tmp_path), *TINY]
    assert bench(*args).code == 0
    rdir = run_dir(tmp_path, "Pendulum-v1", "td3")
    before = {p: p.read_bytes() for p in rdir.iterdir() if p.is_file()}
    result = bench(*args, "--set", "gamma=0.9")
    assert result.code == 2 and "Refusing to overwrite" in " ".join(result.err.split())
    assert {p: p.read_bytes() for p in rdir.iterdir() if p.is_file()} == before


def test_foreign_files_in_run_folder_are_refused(bench, tmp_path):
    rdir = run_dir(tmp_path, "Pendulum-v1", "td3")
    rdir.mkdir(parents=True)
    (rdir / "notes.txt").write_text("mine")
    result = bench("run", "--algo", "td3", "--env", "Pendulum-v1", "--out", str(tmp_path), *TINY)
    assert result.code == 2 and (rdir / "notes.txt").read_text() == "mine"


def test_config_block_with_a_typo_is_refused(bench, tmp_path):
    exp = tmp_path / "exp.yaml"
    exp.write_text(E + "config:\n  td33: {gamma: 0.9}\n")
    result = bench("run", str(exp), "--out", str(tmp_path / "r"))
    assert result.code == 2, result.err
    assert "'config' names unknown algorithms: ['td33']" in " ".join(result.err.split())
    assert not (tmp_path / "r").exists()


def test_algo_filter_leaves_other_config_blocks_unused():
    """``bench run study.yaml --algo td3`` on a file whose config block tunes another of its
    algorithms (or a variant) runs td3 alone; the blocks are not typos (the reference study's
    files were refused so)."""
    from benchsuite.grid.experiment import build_experiment, expand

    file_fields = {
        "algo": ["td3", "sac", "aeap-fast"],
        "env": ["Pendulum-v1"],
        "variants": {"aeap-fast": {"algo": "aeap", "preset": "aggressive"}},
        "config": {"sac": {"gamma": 0.9}, "aeap-fast": {"pruning": {"kappa": 500}}},
    }
    runs = expand(build_experiment(file_fields, {"algo": ["td3"]}))
    assert [(r.algo, r.seed) for r in runs] == [("td3", 0)]
    assert runs[0].config["gamma"] == 0.99
    sac = expand(build_experiment(file_fields, {"algo": ["sac"]}))
    assert sac[0].config["gamma"] == 0.9


def test_runs_one_level_up_are_refused_not_rerun(bench, tmp_path):
    """--out naming the experiment folder itself, or a folder its runs were copied into without
    it (`cp -r study/. OUT/`): the grid would start finished runs again from step 0 beside the
    originals; it is refused with the fix, and nothing is written."""
    grid = ["run", "--algo", "td3", "--env", "Pendulum-v1", *TINY]
    assert bench(*grid, "--out", str(tmp_path / "r")).code == 0
    experiment_folder = tmp_path / "r" / "default"

    as_out = bench(*grid, "--out", str(experiment_folder))
    message = " ".join(as_out.err.split())
    assert as_out.code == 2, as_out.err
    assert "without the experiment folder 'default'" in message
    assert f"give --out {tmp_path / 'r'}" in message
    assert not (experiment_folder / "default").exists()

    copied = tmp_path / "copied"
    copied.mkdir()
    experiment_folder.joinpath("Pendulum-v1").rename(copied / "Pendulum-v1")
    result = bench(*grid, "--out", str(copied))
    assert result.code == 2, result.err
    assert f"into {copied / 'default'}/" in " ".join(result.err.split())
    assert sorted(p.name for p in copied.iterdir()) == ["Pendulum-v1"]
    (copied / "default").mkdir()
    (copied / "Pendulum-v1").rename(copied / "default" / "Pendulum-v1")  # the fix it gives
    assert "1 already done" in bench(*grid, "--out", str(copied)).out

