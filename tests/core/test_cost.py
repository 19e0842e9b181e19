"""The cost model on stand-in timings: hand-checked run and grid estimates, recorded runs as a
source, the calibration's cache, and `bench run --dry-run`'s estimate (the calibration replaced
by a stand-in measurement, or fed from committed reference runs). Nothing here depends on how
fast this machine runs, except the one slow test that checks the real subprocess answers."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
import yaml

from benchsuite.grid import calibration, cost
from benchsuite.grid.cost import CalibrationError, Spread, StepCosts
from benchsuite.run import fingerprint
from benchsuite.store.results import (
    Machine,
    RunState,
    RunSummary,
    cpu_kind,
    prepare_run_dir,
    read_jsonl,
    write_summary,
)
from tests.support.runs import TD3_PENDULUM, TINY, one_spec

REFERENCE = Path(__file__).resolve().parents[2] / "results" / "reference"

STAND_IN = StepCosts(
    warmup_cpu_s=0.001,
    learning_cpu_s=Spread(0.01, 0.02, 0.04),
    eval_episode_s=0.5,
    wall_per_cpu=1.0,
    source="stand-in",
)


def _t(spread: Spread | None) -> tuple[float, float, float]:
    assert spread is not None
    return (spread.low, spread.mid, spread.high)


def _spec(out: Path, seed: int = 0, algo: str = "td3", **fields):
    """A td3 run on Pendulum: 1,000 steps, learning from step 100, 4 evaluations of 2
    episodes."""
    defaults = dict(steps=1000, eval_every=250, eval_episodes=2, set={"learning_starts": 100})
    return one_spec(out, algo=[algo], env=["Pendulum-v1"], seed_list=[seed], **defaults | fields)


def test_a_run_costs_its_warm_up_learning_and_evaluations(tmp_path: Path) -> None:
    spec = _spec(tmp_path)
    # 100 warm-up steps at 1 ms, 900 learning steps at 10/20/40 ms, 4 evaluations of 2
    # episodes at 0.5 s.
    assert _t(cost.run_cpu_s(spec, STAND_IN)) == pytest.approx((13.1, 22.1, 40.1))
    # Resumed at 500: 500 learning steps and the evaluations at 750 and 1,000 left.
    assert _t(cost.run_cpu_s(spec, STAND_IN, from_step=500)) == pytest.approx((7.0, 12.0, 22.0))
    # A budget that is no multiple of eval_every evaluates at its end too: 5 evaluations.
    longer = _spec(tmp_path, steps=1100)
    assert cost.run_cpu_s(longer, STAND_IN).mid == pytest.approx(0.1 + 1000 * 0.02 + 5)


def test_the_grid_is_scheduled_on_its_workers_with_a_range(tmp_path: Path) -> None:
    specs = [_spec(tmp_path, seed) for seed in (0, 1, 2)]
    other = _spec(tmp_path, algo="sac")
    planned = [(s, 0) for s in [*specs, other]]
    costs = {("Pendulum-v1", "td3"): STAND_IN, ("Pendulum-v1", "sac"): "no recorded run"}
    estimate = cost.estimate_grid(planned, costs, workers=2)
    # Each td3 run: 13.1 / 22.1 / 40.1 s; three on two workers end after two of them.
    assert _t(estimate.wall_s) == pytest.approx((26.2, 44.2, 80.2))
    assert _t(estimate.cpu_s) == pytest.approx((39.3, 66.3, 120.3))
    assert (estimate.runs, estimate.unestimated) == (4, 1)
    td3, sac = estimate.cells
    assert (td3.algo, td3.runs, td3.costs) == ("td3", 3, STAND_IN)
    assert _t(td3.per_run_cpu_s) == pytest.approx((13.1, 22.1, 40.1))
    assert _t(td3.cell_cpu_s) == pytest.approx((39.3, 66.3, 120.3))
    assert (sac.per_run_cpu_s, sac.missing) == (None, "no recorded run")
    plan = estimate.plans[specs[0].run_id]
    assert (plan.warmup_s, plan.learning_s, plan.eval_s) == pytest.approx((0.001, 0.02, 1.0))
    assert other.run_id not in estimate.plans
    assert cost.grid_line(estimate) == (
        "grid: 4 runs on 2 worker(s): about 44s wall-clock (26s to 1m20s), 0.02 CPU-hours "
        "(0.01 to 0.03); 1 run(s) without an estimate left out"
    )
    assert cost.day_warning(estimate) is None


def test_wall_clock_is_cpu_time_on_free_cores_stretched_where_runs_share_them(tmp_path) -> None:
    spec = _spec(tmp_path)
    busy = StepCosts(0.001, Spread(0.02, 0.02, 0.02), 0.5, wall_per_cpu=1.5, source="")
    two_threads = StepCosts(0.001, Spread(0.02, 0.02, 0.02), 0.5, wall_per_cpu=0.5, source="")
    arm = ("Pendulum-v1", "td3")

    def wall(costs: StepCosts, stretch: float = 1.0) -> float:
        return cost.estimate_grid([(spec, 0)], {arm: costs}, 1, stretch).wall_s.mid

    assert wall(busy) == pytest.approx(22.1)  # the machine's other load is not the grid's
    assert wall(two_threads) == pytest.approx(0.05 + 9 + 4)  # training wall halved
    assert wall(busy, stretch=2.0) == pytest.approx(44.2)
    assert cost.stretch_for(workers=4, threads=1, cores=2) == 2.0
    assert cost.stretch_for(workers=2, threads=1, cores=2) == 1.0


def test_a_grid_beyond_a_day_is_warned_of(tmp_path: Path) -> None:
    spec = _spec(tmp_path)
    slow = StepCosts(0.001, Spread(100.0, 100.0, 100.0), 0.5, 1.0, "")
    estimate = cost.estimate_grid([(spec, 0)], {("Pendulum-v1", "td3"): slow}, workers=1)
    assert estimate.wall_s.mid > cost.DAY_S
    assert cost.day_warning(estimate) == (
        "this grid is expected to take 1d01h of wall-clock on 1 worker(s), more than a day; "
        "fewer --steps or seeds, or more workers (--workers, --executor ray), shorten it"
    )


# -- recorded runs ------------------------------------------------------------------------------
def _record(spec, cpus: list[tuple[int, str]], lines: list[tuple[int, float, float]]) -> None:
    """Write ``spec``'s run folder as a run that recorded ``lines`` (step, cumulative training
    CPU seconds, cumulative evaluation seconds; wall = CPU), trained on ``cpus`` from their
    steps."""
    prepare_run_dir(spec)
    machines = tuple(Machine(step, cpu) for step, cpu in cpus)
    write_summary(spec.run_dir, RunSummary(spec.run_id, RunState.DONE, machines=machines,
                                           fingerprint={"cpu": cpus[-1][1]}))  # fmt: skip
    records = [
        {"step": step, "time_train_cpu_s": cpu_s, "time_train_s": cpu_s, "time_eval_s": eval_s}
        for step, cpu_s, eval_s in lines
    ]
    (spec.run_dir / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))


# Warm-up (0, 100]: 0.1 s, 1 ms a step; learning intervals at 20, 30 and 10 ms a step; each
# evaluation 0.4 s for its 2 episodes.
LINES = [(100, 0.1, 0.4), (200, 2.1, 0.8), (300, 5.1, 1.2), (400, 6.1, 1.6)]


def _never(*args) -> StepCosts:
    raise AssertionError("calibrated although recorded runs of the same config and CPU exist")


def test_recorded_runs_of_the_same_config_and_cpu_are_the_source(tmp_path: Path) -> None:
    _record(_spec(tmp_path / "rec", 0, steps=400, eval_every=100), [(0, "CPU-A")], LINES)
    spec = _spec(tmp_path)
    found = cost.step_costs([spec], tmp_path / "rec", measure=_never, cpu="CPU-A")
    costs = found[("Pendulum-v1", "td3")]
    assert isinstance(costs, StepCosts)
    assert costs.warmup_cpu_s == pytest.approx(0.001)
    # mid: 6 s over 300 steps; range: the 10th and 90th percentiles of 10, 20, 30 ms.
    assert _t(costs.learning_cpu_s) == pytest.approx((0.012, 0.02, 0.028))
    assert costs.eval_episode_s == pytest.approx(0.2)  # 1.6 s over 4 x 2 episodes
    assert costs.wall_per_cpu == pytest.approx(1.0)
    assert costs.source == "1 recorded run (default/Pendulum-v1/td3) on this CPU"


def test_a_warm_up_inside_an_interval_is_what_the_learning_steps_leave(tmp_path: Path) -> None:
    """learning_starts 50, evaluations every 100: the first interval holds 50 warm-up and 50
    learning steps (1.05 s at 20 ms a learning step: 1 ms a warm-up step)."""
    recorded = _spec(tmp_path / "rec", steps=300, eval_every=100, set={"learning_starts": 50})
    _record(recorded, [(0, "CPU-A")], [(100, 1.05, 0.4), (200, 3.05, 0.8), (300, 5.05, 1.2)])
    found = cost.recorded_runs(tmp_path / "rec", {("td3", "Pendulum-v1")})
    match = cost.closest_recorded(recorded, found, "CPU-A")
    costs = cost.costs_from_recorded(match, "CPU-A")
    assert costs.learning_cpu_s.mid == pytest.approx(0.02)
    assert costs.warmup_cpu_s == pytest.approx(0.001)


def test_only_the_intervals_trained_on_this_cpu_count(tmp_path: Path) -> None:
    """A run resumed at step 200 on another CPU: its intervals from 200 on are that CPU's."""
    _record(_spec(tmp_path / "rec", steps=400, eval_every=100), [(0, "CPU-A"), (200, "CPU-B")],
            LINES)  # fmt: skip
    spec = _spec(tmp_path)
    here = cost.step_costs([spec], tmp_path / "rec", measure=_never, cpu="CPU-A")
    assert here[("Pendulum-v1", "td3")].learning_cpu_s.mid == pytest.approx(0.02)  # (1, 2] only
    there = cost.step_costs([spec], tmp_path / "rec", measure=_never, cpu="CPU-B")
    assert there[("Pendulum-v1", "td3")].learning_cpu_s.mid == pytest.approx(0.02)  # 4 s / 200


def test_without_an_exact_match_it_calibrates_else_takes_the_closest_runs(tmp_path) -> None:
    """Runs of the same config on another CPU and of another batch size on this one: the
    calibration is asked; with it off (or failing) the same config on the other CPU is the
    closest, and the source says what differs."""
    rec = tmp_path / "rec"
    _record(_spec(rec, 0, steps=400, eval_every=100), [(0, "CPU-B")], LINES)
    other = _spec(rec, 1, steps=400, eval_every=100, experiment="other",
                  set={"learning_starts": 100, "batch_size": 64})  # fmt: skip
    _record(other, [(0, "CPU-A")], [(s, 10 * c, e) for s, c, e in LINES])
    spec = _spec(tmp_path)
    asked = []

    def stand_in(spec, threads, refresh, announce):
        asked.append((spec.algo, threads, refresh))
        return STAND_IN

    found = cost.step_costs([spec], rec, threads=1, measure=stand_in, cpu="CPU-A")
    assert found[("Pendulum-v1", "td3")] is STAND_IN and asked == [("td3", 1, False)]
    off = cost.step_costs([spec], rec, calibrate=False, measure=_never, cpu="CPU-A")
    closest = off[("Pendulum-v1", "td3")]
    assert closest.learning_cpu_s.mid == pytest.approx(0.02)
    assert closest.source == "1 recorded run (default/Pendulum-v1/td3) on another CPU (CPU-B)"

    def failing(*args):
        raise CalibrationError("no MuJoCo here")

    fell_back = cost.step_costs([spec], rec, measure=failing, cpu="CPU-A")
    assert fell_back[("Pendulum-v1", "td3")].learning_cpu_s.mid == pytest.approx(0.02)
    # Another batch size only: that config is the closest, and named.
    lone = cost.step_costs([spec], rec / "other", calibrate=False, measure=_never, cpu="CPU-A")
    assert lone[("Pendulum-v1", "td3")].source.endswith("; their config differs in batch_size")
    nothing = cost.step_costs([spec], tmp_path / "none", calibrate=False, cpu="CPU-A")
    assert nothing[("Pendulum-v1", "td3")] == (
        "no recorded run of td3 on Pendulum-v1; calibration off (--no-calibrate)"
    )


# -- the calibration's cache --------------------------------------------------------------------
MEASURED = {
    "warmup": {"steps": 500, "cpu_s": 0.5},
    "learning": [
        {"steps": 25, "cpu_s": 25.0, "wall_s": 25.0},
        {"steps": 25, "cpu_s": 50.0, "wall_s": 50.0},
        {"steps": 25, "cpu_s": 75.0, "wall_s": 75.0},
    ],
    "evaluation": {"steps": 200, "wall_s": 0.2, "episode_steps": [50, 50]},
}
"""A stand-in measurement: 1 ms a warm-up step, 1, 2 and 3 s a learning step (2 s on the
whole), 1 ms an evaluation step."""


def test_a_measurement_gives_the_step_costs() -> None:
    costs = calibration.costs_from_measurement(MEASURED, 200, "here")
    assert costs.warmup_cpu_s == pytest.approx(0.001)
    assert _t(costs.learning_cpu_s) == pytest.approx((1.2, 2.0, 2.8))
    assert costs.eval_episode_s == pytest.approx(0.2)  # 1 ms x 200 steps (max_episode_steps)
    assert calibration.costs_from_measurement(MEASURED, None, "").eval_episode_s == pytest.approx(
        0.05
    )  # without a limit: the measured episodes' mean length, 50
    with pytest.raises(CalibrationError, match="no learning step was timed"):
        calibration.costs_from_measurement({**MEASURED, "learning": []}, 200, "")


def test_a_calibration_is_cached_per_cpu_and_config_and_refreshed_on_request(
    tmp_path: Path, monkeypatch
) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    requests, lines = [], []

    def stand_in(request):
        requests.append(request)
        return MEASURED

    spec = _spec(tmp_path)

    def calibrate(spec, refresh=False, cpu="CPU-A"):
        return calibration.calibrated(spec, 1, refresh, lines.append, stand_in, cpu)

    first = calibrate(spec)
    assert first.learning_cpu_s.mid == pytest.approx(2.0)
    assert first.source == "calibration on this machine (CPU-A), 75 learning steps, measured now"
    assert lines == ["calibrating td3 on Pendulum-v1 (a few hundred learning steps) ..."]
    assert requests[0]["config"]["learning_starts"] == 100 and requests[0]["threads"] == 1
    (cached,) = (tmp_path / "cache" / "benchsuite" / "calibration").glob("*.json")
    assert json.loads(cached.read_text())["key"]["cpu"] == "CPU-A"
    again = calibrate(_spec(tmp_path / "elsewhere", seed=3))  # seed and folder: same key
    assert len(requests) == 1 and again.source.endswith("75 learning steps, cached")
    assert again.learning_cpu_s == first.learning_cpu_s
    calibrate(spec, refresh=True)
    calibrate(spec, cpu="CPU-B")
    calibrate(_spec(tmp_path, set={"learning_starts": 100, "batch_size": 64}))
    assert len(requests) == 4


@pytest.mark.slow
def test_the_calibration_subprocess_measures_a_real_run(tmp_path: Path, monkeypatch) -> None:
    """The real measurement (a subprocess training td3 on Pendulum with small networks):
    what it returns is checked, never how fast it was."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    spec = _spec(tmp_path, set={"net_arch": [16], "batch_size": 16})
    costs = calibration.calibrated(spec, threads=1)
    assert costs.learning_cpu_s.mid > 0 and costs.warmup_cpu_s > 0 and costs.eval_episode_s > 0
    assert costs.learning_cpu_s.low <= costs.learning_cpu_s.mid <= costs.learning_cpu_s.high
    assert "calibration on this machine" in costs.source


# -- through the CLI ------------------------------------------------------------------------------
def _stand_in_calibration(monkeypatch, tmp_path: Path) -> list:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(fingerprint, "cpu_kind", lambda: "CPU-T")
    calls: list = []

    def run(request):
        calls.append(request)
        return MEASURED

    monkeypatch.setattr(calibration, "run_subprocess", run)
    return calls


def _table_row(out: str, first: str) -> list[str]:
    (line,) = [line for line in out.splitlines() if line.startswith(f"│ {first} ")]
    return [cell.strip() for cell in line.strip("│").split("│")]


GRID = ["--algo", "td3", "--env", "Pendulum-v1", "--seeds", "3", "--steps", "1000",
        "--eval-every", "250", "--eval-episodes", "2", "--set", "learning_starts=100",
        "--workers", "1"]  # fmt: skip


def test_dry_run_prints_each_cells_cost_and_the_grids_wall_clock(
    bench, tmp_path: Path, monkeypatch
) -> None:
    calls = _stand_in_calibration(monkeypatch, tmp_path)
    result = bench("run", *GRID, "--out", str(tmp_path / "out"), "--dry-run", "--estimate")
    assert result.code == 0, result.err
    # A run: 0.1 s of warm-up, 900 steps at 1.2 / 2 / 2.8 s, 4 evaluations of 2 episodes of
    # 200 steps at 1 ms: 1,081.7 / 1,801.7 / 2,521.7 s. Three of them one after another.
    assert _table_row(result.out, "Pendulum-v1") == [
        "Pendulum-v1", "td3", "3", "0.50 (0.30 to 0.70)", "1.5 (0.90 to 2.1)", "2,000",
        "calibration on this machine (CPU-T), 75 learning steps, measured now",
    ]  # fmt: skip
    assert "grid: 3 runs on 1 worker(s): about 1h30m wall-clock (54m05s to 2h06m), 1.5 " \
        "CPU-hours (0.90 to 2.1)" in result.out  # fmt: skip
    assert "calibrating td3 on Pendulum-v1" in result.err and "more than a day" not in result.err
    assert len(calls) == 1 and not (tmp_path / "out").exists()
    again = bench("run", *GRID, "--out", str(tmp_path / "out"), "--dry-run", "--estimate")
    assert len(calls) == 1 and "75 learning steps, cached" in again.out
    assert "calibrating" not in again.err
    bench("run", *GRID, "--out", str(tmp_path / "out"), "--dry-run", "--estimate",
          "--recalibrate")  # fmt: skip
    assert len(calls) == 2


def test_dry_run_warns_of_a_grid_beyond_a_day_and_can_skip_the_estimate(
    bench, tmp_path: Path, monkeypatch
) -> None:
    calls = _stand_in_calibration(monkeypatch, tmp_path)
    out = ["--out", str(tmp_path / "out"), "--dry-run"]
    long = bench("run", *GRID, "--steps", "100000", *out, "--estimate")
    assert long.code == 0, long.err
    assert "warning: this grid is expected to take" in long.err
    assert "more than a day" in long.err
    skipped = bench("run", *GRID, *out, "--no-estimate")
    assert skipped.code == 0 and "estimated cost" not in skipped.out and len(calls) == 1
    recorded_only = bench("run", *GRID, *out, "--estimate", "--no-calibrate")
    assert recorded_only.code == 0 and len(calls) == 1
    assert "no estimate: no recorded run of td3 on Pendulum-v1; calibration off" in (
        recorded_only.out
    )


def test_dry_run_estimate_from_the_committed_reference_runs(bench, tmp_path: Path) -> None:
    """The three committed 50k AEAP runs (paper_study, aggressive preset, Walker2d) are the
    source of a new grid of the same arm (--no-calibrate): its learning step costs their
    learning intervals' CPU seconds over their learning steps, read here from their files."""
    arm = Path("paper_study", "Walker2d-v5", "aeap-aggressive")
    shutil.copytree(REFERENCE / arm, tmp_path / arm, ignore=shutil.ignore_patterns("log.txt"))
    result = bench(
        "run", str(REFERENCE / "paper_study.yaml"), "--algo", "aeap-aggressive", "--env",
        "Walker2d-v5", "--experiment", "fresh", "--out", str(tmp_path), "--workers", "1",
        "--dry-run", "--estimate", "--no-calibrate",
    )  # fmt: skip
    assert result.code == 0, result.err
    runs = [list(read_jsonl(tmp_path / arm / f"seed-{s}" / "metrics.jsonl")) for s in (0, 1, 2)]
    starts = yaml.safe_load((tmp_path / arm / "seed-0" / "config.yaml").read_text())["config"][
        "learning_starts"
    ]
    assert starts == 5000 and all(r[0]["step"] == 5000 and r[-1]["step"] == 50_000 for r in runs)
    learning = sum(r[-1]["time_train_cpu_s"] - r[0]["time_train_cpu_s"] for r in runs) / 135_000
    warmup = sum(r[0]["time_train_cpu_s"] for r in runs) / 15_000
    episode = sum(r[-1]["time_eval_s"] for r in runs) / (3 * 10 * 10)
    per_run = 5000 * warmup + 45_000 * learning + 10 * 10 * episode
    row = _table_row(result.out, "Walker2d-v5")
    assert row[:3] == ["Walker2d-v5", "aeap-aggressive", "3"]
    assert row[3].startswith(f"{cost.hours(per_run)} (") and row[5] == cost.milliseconds(learning)
    assert row[6].startswith("3 recorded runs (paper_study/Walker2d-v5/aeap-aggressive) on ")


def test_a_run_prints_the_estimate_first_and_its_eta_goes_by_it(
    bench, tmp_path: Path, monkeypatch
) -> None:
    """A real (tiny) grid: the estimate comes before the first run's progress, and the live
    view and the queue file get its phase costs."""
    from benchsuite.grid import eta

    _stand_in_calibration(monkeypatch, tmp_path)
    queued = []
    write_queue = eta.write_queue

    def record(specs, workers, since, plans=None):
        queued.append(plans)
        return write_queue(specs, workers, since, plans)

    monkeypatch.setattr(eta, "write_queue", record)
    result = bench("run", *TD3_PENDULUM, *TINY, "--out", str(tmp_path / "out"), "--estimate")
    assert result.code == 0, result.err
    lines = result.out.splitlines()
    first_row = next(i for i, line in enumerate(lines) if line.startswith("│ Pendulum-v1 "))
    assert lines[first_row].split("│")[3].strip() == "1"  # one run to do
    assert any(line.startswith("grid: 1 run on 1 worker(s): about ") for line in lines)
    assert first_row < next(i for i, line in enumerate(lines) if "done" in line and "step" in line)
    (plans,) = queued
    (plan,) = plans.values()
    assert plan.learning_s == pytest.approx(2.0)  # the stand-in measurement's 2 s a step


def test_a_model_name_alone_is_not_this_cpu_when_the_kinds_differ(tmp_path: Path) -> None:
    """Runs recorded on an "AMD EPYC" of another microarchitecture (its kind, family 26 model
    2, is recorded) are not taken for this "AMD EPYC" (family 23 model 1): calibration runs."""
    zen5, zen1 = cpu_kind("AMD EPYC", 26, 2, "AVX512"), cpu_kind("AMD EPYC", 23, 1, "AVX2")
    recorded = _spec(tmp_path / "rec", 0, steps=400, eval_every=100)
    prepare_run_dir(recorded)
    machines = (Machine(0, "AMD EPYC", cpu_kind=zen5),)
    write_summary(recorded.run_dir, RunSummary(recorded.run_id, RunState.DONE, machines=machines))
    records = [{"step": s, "time_train_cpu_s": c, "time_train_s": c, "time_eval_s": e}
               for s, c, e in LINES]  # fmt: skip
    (recorded.run_dir / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    measured = StepCosts(0.001, Spread(0.05, 0.05, 0.05), 0.5, wall_per_cpu=1.0, source="new")
    spec = _spec(tmp_path)
    found = cost.step_costs([spec], tmp_path / "rec", measure=lambda *a: measured, cpu=zen1)
    assert found[("Pendulum-v1", "td3")] is measured
    same = cost.step_costs([spec], tmp_path / "rec", measure=_never, cpu=zen5)
    source = same[("Pendulum-v1", "td3")].source
    assert source == "1 recorded run (default/Pendulum-v1/td3) on this CPU"


def test_summaries_before_machines_were_recorded_give_their_fingerprints_kind() -> None:
    facts = {"model_name": "AMD EPYC", "family": 23, "model": 1, "isa": "AVX2"}
    assert RunSummary("r", RunState.DONE, fingerprint={"cpu": "AMD EPYC", "cpu_facts": facts}
                      ).cpu_kinds() == ((0, "AMD EPYC (family 23 model 1, AVX2)"),)  # fmt: skip
    assert RunSummary("r", RunState.DONE, fingerprint={"cpu": "Intel Xeon"}).cpu_kinds() == (
        (0, "Intel Xeon"),
    )
    assert RunSummary("r", RunState.DONE).cpu_kinds() == ()
    resumed = (Machine(0, "Intel Xeon"), Machine(500, "AMD EPYC", cpu_kind="AMD EPYC (AVX2)"))
    assert RunSummary("r", RunState.DONE, machines=resumed).cpu_kinds() == (
        (0, "Intel Xeon"), (500, "AMD EPYC (AVX2)"),
    )
    assert cpu_kind("AMD EPYC", None, None, None) == "AMD EPYC"
    # machines recorded before cpu_kind: the last one wrote the summary, whose fingerprint says
    two = (Machine(0, "Intel Xeon"), Machine(9, "AMD EPYC"))
    last = RunSummary("r", RunState.DONE, machines=two,
                      fingerprint={"cpu": "AMD EPYC", "cpu_facts": facts})  # fmt: skip
    assert last.cpu_kinds() == ((0, "Intel Xeon"), (9, "AMD EPYC (family 23 model 1, AVX2)"))
    # resumed on the same machine (model name, hostname, CPU count): one kind throughout
    zen1 = "AMD EPYC (family 23 model 1, AVX2)"
    again = (Machine(0, "AMD EPYC", "vm", 2), Machine(9, "AMD EPYC", "other", 2),
             Machine(15, "AMD EPYC", "vm", 2), Machine(20, "AMD EPYC", "vm", 2))  # fmt: skip
    resumed_here = RunSummary("r", RunState.DONE, machines=again,
                              fingerprint={"cpu": "AMD EPYC", "cpu_facts": facts})  # fmt: skip
    assert resumed_here.cpu_kinds() == ((0, zen1), (9, "AMD EPYC"), (15, zen1), (20, zen1))


def test_finish_by_leaves_a_run_it_cannot_price_and_writes_nothing(bench, tmp_path):
    """`bench run --finish-by` with no recorded run and no calibration (--no-calibrate): no
    estimate says when the run would end, so it is not started, the reason printed, nothing
    written; --dry-run shows the same plan."""
    out = tmp_path / "results"
    args = ["run", "--algo", "td3", "--env", "Pendulum-v1", "--steps", "300", "--set",
            "learning_starts=100", "--estimate", "--no-calibrate", "--finish-by", "1h", "--out",
            str(out)]
    for extra in (["--dry-run"], []):
        result = bench(*args, *extra)
        assert result.code == 0, result.err
        assert "not starting Pendulum-v1/td3/seed-0: no cost estimate for its cell" in result.err
        assert "--finish-by 1h00m: 0 of 1 runs fit and start; 1 left for a later call" in result.out
        assert not (out / "default").exists()
