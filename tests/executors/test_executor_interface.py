"""The executor interface: the settings and reports every executor shares are declared once,
on ``Executor``, and ``bench run`` drives any executor through it alone."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import pytest

from benchsuite import cli
from benchsuite.grid.cost import EstimateOptions
from benchsuite.grid.executors.base import Executor, GridOutcome
from benchsuite.grid.executors.local import LocalExecutor
from benchsuite.grid.executors.ray_executor import RayExecutor
from benchsuite.grid.experiment import build_experiment, expand
from benchsuite.store.results import RunSpec, RunState, RunSummary

SHARED = ("max_retries", "exclusive", "stop_after_s", "notes", "poll_s", "stopping", "halted",
          "deadline_reached")


@pytest.mark.parametrize("cls", [LocalExecutor, RayExecutor])
def test_the_shared_fields_are_declared_once_on_the_base(cls):
    assert issubclass(cls, Executor)
    assert {f.name for f in dataclasses.fields(Executor)} == set(SHARED)
    assert not set(SHARED) & set(vars(cls).get("__annotations__", {}))  # none redeclared
    own = {"workers": 3} if cls is LocalExecutor else {"address": "fake"}
    made = cls(**own, max_retries=2, exclusive=False, stop_after_s=5.0, notes={"id": ["n"]})
    assert (made.max_retries, made.stop_after_s, made.notes) == (2, 5.0, {"id": ["n"]})
    assert (made.stopping, made.halted, made.deadline_reached) == (0, False, False)
    with pytest.raises(TypeError):  # what the executor reports is not a setting
        cls(**own, stopping=1)


def test_concurrency_is_the_executors_own():
    assert LocalExecutor(workers=3).concurrency(10) == 3
    assert LocalExecutor(workers=3).concurrency(2) == 2
    assert LocalExecutor(workers=3, exclusive=True).concurrency(10) == 1
    assert RayExecutor(address="fake").concurrency(10) == 10
    assert RayExecutor(address="fake", exclusive=True).concurrency(10) == 1


def test_an_executor_must_write_run_and_concurrency():
    with pytest.raises(TypeError):
        Executor()  # type: ignore[abstract]

    @dataclasses.dataclass
    class Half(Executor):
        def concurrency(self, n_runs: int) -> int:
            return n_runs

    with pytest.raises(TypeError, match="abstract"):
        Half()  # type: ignore[abstract]


@dataclasses.dataclass
class Recording(Executor):
    """Finishes every run it is handed at once, without training; says its deadline passed."""

    handed: list[RunSpec] = dataclasses.field(default_factory=list)

    def concurrency(self, n_runs: int) -> int:
        return 1

    def run(self, specs: list[RunSpec], on_tick: Callable[[], None] = lambda: None) -> GridOutcome:
        outcome = GridOutcome()
        for spec in specs:
            self.handed.append(spec)
            outcome.add(spec, RunSummary(spec.run_id, RunState.DONE, steps_done=spec.steps))
            on_tick()
        self.deadline_reached = True
        return outcome


def test_bench_run_drives_any_executor_through_the_interface(tmp_path, capsys):
    fields = dict(out=str(tmp_path), algo=["td3"], env=["Pendulum-v1"], seeds=2, steps=300,
                  eval_every=150, set={"learning_starts": 100})
    specs = expand(build_experiment({}, fields))
    runner = Recording(stop_after_s=60.0, notes={specs[0].run_id: ["a set-up warning"]})
    code = cli._run_grid(specs, runner, retry_failed=False, costing=EstimateOptions(False))
    out = capsys.readouterr().out
    assert code == 0
    assert [s.run_id for s in runner.handed] == [s.run_id for s in specs]
    assert "2 of 2 runs finished" in out
    assert "--stop-after: the grid was stopped after 1m" in out


def _estimate(specs: list[RunSpec], seconds: list[float | None]):
    """A grid estimate that prices each of ``specs`` at its ``seconds`` (None: no estimate)."""
    from benchsuite.grid.cost import GridEstimate

    high = {s.run_id: t for s, t in zip(specs, seconds, strict=True) if t is not None}
    return GridEstimate(cells=[], workers=1, runs=len(specs), cpu_s=None, wall_s=None,
                        high_wall_s=high)


def _specs(tmp_path, seeds: int) -> list[RunSpec]:
    fields = dict(out=str(tmp_path), algo=["td3"], env=["Pendulum-v1"], seeds=seeds, steps=300,
                  eval_every=150, set={"learning_starts": 100})
    return expand(build_experiment({}, fields))


def test_finish_plan_starts_what_ends_in_time_on_the_freed_slots(tmp_path):
    """Two workers, 100 s: runs of 40, 70, 50, 30 and 90 s (x 1.25 = 50, 87.5, 62.5, 37.5,
    112.5) in that order: the first two start at 0; the third would end at 112.5 on the slot
    freed at 50 and is left; the fourth takes that slot (50 + 37.5 = 87.5); the fifth fits no
    slot; a run without an estimate never starts."""
    from benchsuite.grid.cost import FINISH_BY_MARGIN, finish_plan

    assert FINISH_BY_MARGIN == 1.25
    specs = _specs(tmp_path, 6)
    estimate = _estimate(specs, [40.0, 70.0, 50.0, 30.0, 90.0, None])
    plan = finish_plan(specs, estimate, workers=2, within_s=100.0)
    assert plan.start == [specs[0], specs[1], specs[3]]
    assert [s for s, _ in plan.left] == [specs[2], specs[4], specs[5]]
    why = {s.run_id: w for s, w in plan.left}
    assert why[specs[2].run_id] == (
        "would end 1m52s after the start (its high estimate x 1.25, from 50s)")
    assert why[specs[5].run_id] == "no cost estimate for its cell"
    assert finish_plan(specs, estimate, workers=1, within_s=10.0).start == []


def test_bench_run_finish_by_hands_the_executor_only_the_runs_that_fit(
    tmp_path, capsys, monkeypatch
):
    specs = _specs(tmp_path, 3)
    monkeypatch.setattr(cli, "_print_estimate",
                        lambda planned, concurrent, costing: _estimate(specs, [10.0, 1e6, 20.0]))
    runner = Recording()
    code = cli._run_grid(specs, runner, retry_failed=False, costing=EstimateOptions(),
                         finish_by_s=60.0)
    captured = capsys.readouterr()
    assert code == 0
    assert [s.run_id for s in runner.handed] == [specs[0].run_id, specs[2].run_id]
    assert f"not starting {specs[1].label}: would end" in captured.err
    assert "--finish-by 1m00s: 2 of 3 runs fit and start; 1 left for a later call" in captured.out
