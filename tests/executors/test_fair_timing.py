"""Run conditions recorded, fair order, pinning, exclusive grids, and the report's mark of
runs that shared a core."""

from __future__ import annotations

import csv
import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from benchsuite.errors import UserError
from benchsuite.grid.executors.base import fair_order
from benchsuite.grid.experiment import build_experiment, expand, load_experiment_file
from benchsuite.report.command import report_command
from benchsuite.run import pinning as affinity
from benchsuite.store.results import CONDITION_KEYS, read_jsonl
from tests.support.runs import TINY, run_dir

needs_affinity = pytest.mark.skipif(
    not affinity.HAS_AFFINITY, reason="the platform has no sched_setaffinity"
)


def _summary(path: Path) -> dict:
    return json.loads((path / "summary.json").read_text())


def test_fair_order_interleaves_two_algorithms_by_seed(tmp_path: Path) -> None:
    specs = expand(
        build_experiment(
            {}, {"algo": ["td3", "sac"], "env": ["Pendulum-v1"], "seeds": 3, "out": str(tmp_path)}
        )
    )
    assert [(s.algo, s.seed) for s in specs][:3] == [("td3", 0), ("td3", 1), ("td3", 2)]
    ordered = [(s.algo, s.seed) for s in fair_order(specs)]
    assert ordered == [
        ("td3", 0), ("sac", 0), ("td3", 1), ("sac", 1), ("td3", 2), ("sac", 2),
    ]


def test_fair_order_keeps_every_run_of_uneven_groups(tmp_path: Path) -> None:
    exp = {"algo": ["td3", "sac"], "env": ["Pendulum-v1", "MountainCarContinuous-v0"],
           "seeds": 2, "out": str(tmp_path)}
    specs = expand(build_experiment({}, exp))
    uneven = [s for s in specs if not (s.algo == "sac" and s.seed == 1)]
    ordered = fair_order(uneven)
    assert sorted(s.run_id for s in ordered) == sorted(s.run_id for s in uneven)
    assert [(s.env_id[:4], s.algo, s.seed) for s in ordered] == [
        ("Pend", "td3", 0), ("Pend", "sac", 0), ("Moun", "td3", 0), ("Moun", "sac", 0),
        ("Pend", "td3", 1), ("Moun", "td3", 1),
    ]


@needs_affinity
def test_core_sets() -> None:
    free = affinity.Counter()  # no other process pinned
    assert affinity.core_sets(2, 1, [0, 1], free) == [[0], [1]]
    assert affinity.core_sets(2, 2, [0, 1, 2, 3, 4], free) == [[0, 1], [2, 3]]
    assert affinity.core_sets(3, 1, [4, 6, 7], free) == [[4], [6], [7]]
    assert affinity.core_sets(3, 1, [0, 1], free) == []  # do not fit: nothing pinned


def test_a_single_worker_takes_the_core_other_pinned_runs_left_free() -> None:
    """A second `bench run --workers 1` beside one pinned to core 0 takes core 1, not core 0."""
    beside_one = affinity.pinned_counts([0, 1, 2, 3], [[0], [0, 1, 2, 3], [2, 3], [7]])
    assert beside_one == {0: 1, 2: 1, 3: 1}  # the unpinned process and another CPU set: no count
    assert affinity.core_sets(1, 1, [0, 1, 2, 3], beside_one) == [[1]]
    assert affinity.core_sets(2, 1, [0, 1, 2, 3], beside_one) == [[1], [0]]
    assert affinity.core_sets(1, 2, [0, 1, 2, 3], beside_one) == [[0, 1]]
    # every core in use (the grid fills them): the order stays the cores' own
    assert affinity.core_sets(2, 1, [0, 1], affinity.pinned_counts([0, 1], [[0]])) == [[0], [1]]
    assert affinity.core_sets(1, 1, [0, 1], affinity.Counter()) == [[0]]
    assert isinstance(affinity.pinned_counts(affinity.usable_cores()), affinity.Counter)


def test_exclusive_key_in_the_experiment_file(tmp_path: Path) -> None:
    path = tmp_path / "exp.yaml"
    path.write_text(yaml.safe_dump({"algo": "td3", "env": "Pendulum-v1", "exclusive": True}))
    assert build_experiment(load_experiment_file(path), {}).exclusive is True
    path.write_text(yaml.safe_dump({"algo": "td3", "env": "Pendulum-v1", "exclusive": "yes"}))
    with pytest.raises(UserError, match="'exclusive' must be true or false"):
        build_experiment(load_experiment_file(path), {})


@pytest.mark.slow
def test_conditions_recorded_per_interval_and_pinning(bench, tmp_path: Path) -> None:
    result = bench("run", "--algo", "td3,sac", "--env", "Pendulum-v1", "--workers", "2",
                   "--out", str(tmp_path), *TINY)
    assert result.code == 0, result.err
    pinned = []
    for algo in ("td3", "sac"):
        folder = run_dir(tmp_path, "Pendulum-v1", algo)
        records = list(read_jsonl(folder / "metrics.jsonl"))
        assert len(records) == 2
        for record in records:
            assert set(CONDITION_KEYS) <= set(record)
            assert 0 < record["cpu_share"] < 4 and 0 <= record["co_runners"] <= 1
            assert (record["load_avg"] is None) == (not hasattr(os, "getloadavg"))
        assert 0 < records[0]["time_train_cpu_s"] < records[1]["time_train_cpu_s"]
        summary = _summary(folder)
        assert summary["time_train_cpu_s"] == records[-1]["time_train_cpu_s"]
        assert summary["cpu_share_mean"] == pytest.approx(
            summary["time_train_cpu_s"] / summary["time_train_s"]
        )
        assert summary["cpu_share_std"] >= 0 and summary["exclusive"] is False
        assert summary["co_runners_mean"] == pytest.approx(
            sum(r["co_runners"] for r in records) / 2
        )
        fingerprint = summary["fingerprint"]
        pinned.append(fingerprint["pinned_cores"])
        if fingerprint["pinned_cores"] is not None:
            assert fingerprint["cpu_affinity"] == fingerprint["pinned_cores"]
    if affinity.HAS_AFFINITY and len(affinity.usable_cores()) >= 2:
        assert sorted(pinned) == [[c] for c in affinity.usable_cores()[:2]]
    else:
        assert pinned == [None, None]


@pytest.mark.slow
def test_exclusive_grid_runs_alone(bench, tmp_path: Path) -> None:
    result = bench("run", "--algo", "td3", "--env", "Pendulum-v1", "--seeds", "2",
                   "--exclusive", "--out", str(tmp_path), *TINY)
    assert result.code == 0, result.err
    for seed in (0, 1):
        folder = run_dir(tmp_path, "Pendulum-v1", "td3", seed)
        summary = _summary(folder)
        assert summary["exclusive"] is True and summary["co_runners_mean"] == 0
        assert all(r["co_runners"] == 0 for r in read_jsonl(folder / "metrics.jsonl"))
        if affinity.HAS_AFFINITY:
            assert summary["fingerprint"]["pinned_cores"] == affinity.usable_cores()[:1]


def _register_co_runner(experiment_dir: Path, pid: int) -> Path:
    """A folder that the co-runner count sees as a run of the experiment, run by ``pid``."""
    folder = experiment_dir / "burner"
    folder.mkdir(parents=True)
    (folder / "config.yaml").write_text("run_id: burner\n")
    status = {"state": "running", "host": socket.gethostname(), "pid": pid}
    (folder / "status.json").write_text(json.dumps(status))
    return folder


@pytest.mark.slow
@needs_affinity
def test_report_marks_runs_that_shared_a_core(bench, tmp_path: Path) -> None:
    """td3's runs share their core with a CPU burner, registered as a run of the grid; sac's
    run alone. The burner is pinned to the first usable core, and td3's one worker has only that
    core to take (``bench run`` would otherwise choose a core no other process is pinned to): td3's
    CPU share is at most about 1/2 by construction, whatever else loads the machine, and its
    co-runner count is exactly 1 (sac's exactly 0), so the mark does not depend on speed."""
    usable = affinity.usable_cores()
    core = usable[0]
    grid = ["--env", "Pendulum-v1", "--seeds", "2", "--workers", "1", "--out", str(tmp_path),
            *TINY]
    burner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        os.sched_setaffinity(burner.pid, {core})
        registered = _register_co_runner(tmp_path / "default", burner.pid)
        os.sched_setaffinity(0, {core})  # bench run (in this process) may use that core only
        assert bench("run", "--algo", "td3", *grid).code == 0
    finally:
        os.sched_setaffinity(0, usable)
        burner.kill()
        burner.wait()
    for path in registered.iterdir():
        path.unlink()
    registered.rmdir()
    assert bench("run", "--algo", "sac", *grid).code == 0

    for seed in (0, 1):
        td3 = _summary(run_dir(tmp_path, "Pendulum-v1", "td3", seed))
        assert td3["fingerprint"]["pinned_cores"] == [core]
        assert td3["cpu_share_mean"] < 0.75 and td3["co_runners_mean"] == 1.0
        assert _summary(run_dir(tmp_path, "Pendulum-v1", "sac", seed))["co_runners_mean"] == 0

    out = tmp_path / "report"
    assert report_command(tmp_path, fmt="csv", out=out, figures=False, reps=50) == 0
    with open(out / "efficiency.csv") as fh:
        rows = {row["algorithm"]: row for row in csv.DictReader(fh)}
    assert set(rows) == {"td3", "sac"} and rows["td3"]["unfair"] == "1"
    assert "more co-runners: 1.0 vs 0.0 (sac)" in rows["td3"]["unfair_reason"]
    assert "co-runners" not in rows["sac"]["unfair_reason"]
