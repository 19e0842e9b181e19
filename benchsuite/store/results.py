"""The results layout and schema, in one place.

``<out>/<experiment>/<env>/<algo>/seed-<n>/`` holds ``config.yaml``, ``metrics.jsonl``,
``events.jsonl``, ``status.json``, ``summary.json``, ``checkpoint/`` and ``log.txt`` (and
``tb/`` with ``--tensorboard``).
docs/results.md documents the same contract for users and other tools.

The run states (:class:`RunState`) and the two records a run rewrites, ``summary.json``
(:class:`RunSummary`) and ``status.json`` (:class:`LiveStatus`), are defined here and nowhere
else: the harness writes them, the executors, the ledger, ``bench status``, the progress view
and the report read them, all through the readers below. Which state a run is in is decided
here too, once (:func:`current_state`), and so is the refusal of a folder that holds another
run (:class:`ForeignRunError`).
"""

from __future__ import annotations

import copy
import dataclasses
import enum
import hashlib
import json
import math
import os
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from benchsuite.errors import UserError
from benchsuite.store.lock import LOCK_FILE, is_locked

CONFIG_FILE = "config.yaml"
METRICS_FILE = "metrics.jsonl"
EVENTS_FILE = "events.jsonl"
STATUS_FILE = "status.json"
SUMMARY_FILE = "summary.json"
LOG_FILE = "log.txt"
CHECKPOINT_DIR = "checkpoint"
POLICY_DIR = "policy"
TENSORBOARD_DIR = "tb"
"""TensorBoard event files of the run's metrics (``--tensorboard``;
``benchsuite.run.tensorboard_log``)."""
ASIDE_PREFIX = "discarded-"
"""``discarded-<k>/``: an earlier attempt's files, moved aside when a run restarts from 0."""


class Metric(str, enum.Enum):
    """The keys of a ``metrics.jsonl`` line that the harness writes and the report reads.

    A line holds one evaluation: these keys, then the algorithm's and the task's diagnostics
    under their own names. A member is a ``str`` equal to its value, so ``record[Metric.STEP]``
    and ``record["step"]`` are the same lookup and the files read and write as plain JSON.
    """

    STEP = "step"
    """Environment steps trained when the evaluation ran."""
    TIME_TRAIN_S = "time_train_s"
    """Cumulative wall seconds spent training, across resumes (evaluation excluded)."""
    TIME_EVAL_S = "time_eval_s"
    """Cumulative wall seconds spent evaluating."""
    TIME_WALL_S = "time_wall_s"
    """Wall seconds of the run so far: earlier attempts plus this one (set-up included)."""
    SPS = "sps"
    """Training steps per wall second over the interval since the last evaluation."""
    EVAL_RETURN_MEAN = "eval_return_mean"
    EVAL_RETURN_STD = "eval_return_std"
    ACTIVE_ACTORS = "active_actors"
    """Actors the policy still holds (1 for a single-actor algorithm)."""
    EVAL_SUCCESS_RATE = "eval_success_rate"
    """Goal tasks only: the share of evaluation episodes that ended in success."""
    TIME_TRAIN_CPU_S = "time_train_cpu_s"
    """Cumulative process CPU seconds while training (all threads; across resumes)."""
    CPU_SHARE = "cpu_share"
    LOAD_AVG = "load_avg"
    CO_RUNNERS = "co_runners"

    __str__ = str.__str__
    __format__ = str.__format__


METRIC_KEYS = (
    Metric.STEP,
    Metric.TIME_TRAIN_S,
    Metric.TIME_EVAL_S,
    Metric.TIME_WALL_S,
    Metric.SPS,
    Metric.EVAL_RETURN_MEAN,
    Metric.EVAL_RETURN_STD,
    Metric.ACTIVE_ACTORS,
)
"""The metric keys every evaluation line carries."""
GOAL_METRIC_KEYS = (Metric.EVAL_SUCCESS_RATE,)
"""What a goal task's evaluation lines carry besides."""
CONDITION_KEYS = (Metric.TIME_TRAIN_CPU_S, Metric.CPU_SHARE, Metric.LOAD_AVG, Metric.CO_RUNNERS)
"""The conditions each evaluation line records (``benchsuite.run.conditions``): cumulative training
CPU seconds, CPU share, load average and co-runners over the interval."""


def seed_determined(record: Mapping[str, Any]) -> dict[str, Any]:
    """A metrics record without what depends on the machine rather than the seed (timings,
    steps/s, conditions): what two runs with the same seed must agree on."""
    return {
        k: v
        for k, v in record.items()
        if not k.startswith("time_") and k not in (Metric.SPS, *CONDITION_KEYS)
    }


IDENTITY_KEYS = (
    "algo",
    "plugin",
    "env",
    "env_options",
    "seed",
    "steps",
    "eval_every",
    "eval_episodes",
    "config",
)
"""What a run's id hashes: what it computes. Not the experiment name, checkpoint period or
output folder, which change where and how it is stored, not its numbers."""

def identity_config(config: Mapping[str, Any], neutral: Mapping[str, Any]) -> dict[str, Any]:
    """``config`` without the dotted keys of ``neutral`` that hold their neutral value: keys
    added after runs were recorded (``param(neutral=...)``), left out of the run id so that a
    results folder written before them keeps its run ids (it resumes, is skipped when done,
    reports). Any other value is part of the id."""
    out = copy.deepcopy(dict(config))
    for dotted, value in neutral.items():
        *sections, key = dotted.split(".")
        node: Any = out
        for name in sections:
            node = node.get(name) if isinstance(node, dict) else None
        if isinstance(node, dict) and key in node and node[key] == value:
            del node[key]
    return out


# -- run states --------------------------------------------------------------------------------
class RunState(str, enum.Enum):
    """Where a run stands: the one set of run states that every module uses; which one a
    run's folder is in, :func:`current_state` says.

    The values are the strings the files hold (``status.json: state``, ``summary.json:
    status``); a state is a ``str``, equal to its value, so files read and write exactly as
    before these types existed.
    """

    NEW = "new"
    """Nothing of the run written yet: no ``config.yaml``."""
    QUEUED = "queued"
    """Waiting in a live ``bench run``'s queue (the progress view, ``bench status``)."""
    RUNNING = "running"
    """A live process holds its lock (``status.json`` says so while it trains)."""
    DONE = "done"
    """Trained its whole budget; ``bench run`` skips it."""
    FAILED = "failed"
    """Ended with a failure (``summary.json: failure``); rerun with ``--retry-failed``."""
    INTERRUPTED = "interrupted"
    """Stopped before its budget (a stop request, a full disk, a process that died without a
    summary); the next ``bench run`` resumes it."""

    # The plain string in f-strings and str() (an Enum would print "RunState.DONE").
    __str__ = str.__str__
    __format__ = str.__format__


ENDED = frozenset({RunState.DONE, RunState.FAILED, RunState.INTERRUPTED})
"""The states a run's process ends in: what ``summary.json: status`` may say. A run in one of
them does not advance until another ``bench run`` takes it up."""
STATUS_FILE_STATES = ENDED | {RunState.RUNNING}
"""What ``status.json: state`` may say: running, then the state the run ended in."""
TO_RUN = frozenset({RunState.NEW, RunState.INTERRUPTED})
"""What ``bench run`` starts or resumes unasked (a failed run only with ``--retry-failed``)."""


class FailureKind(str, enum.Enum):
    """Why a run failed (``summary.json: failure.kind``)."""

    EXCEPTION = "exception"
    """The run raised; the traceback is in its ``log.txt``."""
    NONFINITE = "nonfinite"
    """A training loss became NaN or infinite."""
    KILLED = "killed"
    """Its process died without writing a summary (a signal, the OOM killer, a crash)."""
    TIMEOUT = "timeout"
    """Killed by the executor after ``--run-timeout`` seconds."""
    CHECKPOINT_DAMAGED = "checkpoint_damaged"
    """Every checkpoint failed verification or loading (``--retry-failed`` restarts it from 0)."""

    __str__ = str.__str__
    __format__ = str.__format__


class ResultsFileError(UserError):
    """A results file that exists but does not hold what the schema says (names the file).

    A :class:`~benchsuite.errors.UserError`: ``bench run`` and ``bench status`` stop with the
    message (exit status 2) rather than guess; ``bench report`` turns it into a warning.
    """

    def __init__(self, path: Path | str, problem: str) -> None:
        super().__init__(f"{path} is malformed: {problem}")
        self.path = Path(path)
        self.problem = problem


# -- parsing the records: one parser per annotation the records use --------------------------
def _text(value: Any) -> str:
    if not isinstance(value, str):
        raise ValueError(f"expected a string, got {value!r}")
    return value


def _integer(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"expected an integer, got {value!r}")
    return value


def _number(value: Any) -> int | float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"expected a number, got {value!r}")
    return value


def _flag(value: Any) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"expected true or false, got {value!r}")
    return value


def _mapping(value: Any) -> dict[str, Any]:
    if not isinstance(value, Mapping):
        raise ValueError(f"expected an object, got {value!r}")
    return dict(value)


def _texts(value: Any) -> tuple[str, ...]:
    if not isinstance(value, list | tuple):
        raise ValueError(f"expected a list of strings, got {value!r}")
    return tuple(_text(v) for v in value)


def _optional(parse: Callable[[Any], Any]) -> Callable[[Any], Any]:
    return lambda value: None if value is None else parse(value)


def _state_in(allowed: frozenset[RunState]) -> Callable[[Any], RunState]:
    names = ", ".join(sorted(s.value for s in allowed))

    def parse(value: Any) -> RunState:
        if value not in {s.value for s in allowed}:
            raise ValueError(f"expected one of {names}, got {value!r}")
        return RunState(value)

    return parse


_PARSERS: dict[str, Callable[[Any], Any]] = {
    "str": _text,
    "str | None": _optional(_text),
    "int": _integer,
    "int | None": _optional(_integer),
    "float | None": _optional(_number),
    "bool | None": _optional(_flag),
    "dict[str, Any] | None": _optional(_mapping),
    "tuple[str, ...]": _texts,
}
"""How a field is read, by its annotation (``from __future__ import annotations`` keeps
annotations as these strings); a field needing more names its parser in its metadata."""

PARSE = "parse"
"""Field metadata: the parser of a field that ``_PARSERS`` does not cover."""
OMITTED_WHEN_NONE = "omitted_when_none"
"""Field metadata: the key is left out of the file when the value is None."""


def _from_json(cls: Any, data: Any, source: Path | str) -> Any:
    """An instance of the record dataclass ``cls`` from parsed JSON ``data``.

    Unknown keys are ignored and missing optional fields take their defaults (files written
    before a field existed); a missing required field or a value of the wrong type raises
    :class:`ResultsFileError` naming ``source`` and the field.
    """
    if not isinstance(data, Mapping):
        raise ResultsFileError(source, f"expected a JSON object, got {type(data).__name__}")
    values: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        if f.name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ResultsFileError(source, f"'{f.name}' is missing")
            continue
        parse = f.metadata.get(PARSE) or _PARSERS[str(f.type)]
        try:
            values[f.name] = parse(data[f.name])
        except ValueError as exc:
            raise ResultsFileError(source, f"'{f.name}': {exc}") from None
    return cls(**values)


def _to_json(record: Any) -> dict[str, Any]:
    """``record``'s fields in declaration order as JSON values (states as their strings)."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(record):
        value = getattr(record, f.name)
        if value is None and f.metadata.get(OMITTED_WHEN_NONE):
            continue
        if isinstance(value, enum.Enum):
            value = value.value
        elif dataclasses.is_dataclass(value):
            value = value.to_json()
        elif isinstance(value, tuple) and all(dataclasses.is_dataclass(v) for v in value):
            value = [v.to_json() for v in value]
        out[f.name] = jsonable(value)
    return out


# -- summary.json -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Failure:
    """Why a run failed: ``summary.json: failure``."""

    kind: FailureKind
    message: str = ""

    def __str__(self) -> str:
        return f"{self.kind}: {self.message}" if self.message else str(self.kind)

    def to_json(self) -> dict[str, Any]:
        return _to_json(self)


def _failure(value: Any) -> Failure:
    data = _mapping(value)
    if "kind" not in data:
        raise ValueError(f"expected an object with a 'kind', got {value!r}")
    try:
        kind = FailureKind(data["kind"])
    except ValueError:
        known = ", ".join(k.value for k in FailureKind)
        raise ValueError(f"kind: expected one of {known}, got {data['kind']!r}") from None
    return Failure(kind, _text(data.get("message", "")))


@dataclass(frozen=True)
class Machine:
    """Where a run trained from ``step`` on: ``summary.json: machines`` holds one per process
    start that trained it (its first start and each resume), in order. The harness keeps them
    with its checkpoint, so an attempt that died before its next checkpoint (whose steps were
    discarded) leaves none."""

    step: int
    cpu: str
    """The CPU's model name (``benchsuite.run.fingerprint.cpu_model``)."""
    hostname: str | None = None
    cpu_count: int | None = None
    torch_threads: int | None = None
    cpu_kind: str | None = field(default=None, metadata={OMITTED_WHEN_NONE: True})
    """The CPU's kind (:func:`cpu_kind`: model name, family, model, vector ISA); None in records
    written before it was recorded."""

    @property
    def kind(self) -> str:
        """What tells this CPU from others: :attr:`cpu_kind`, else the model name alone."""
        return self.cpu_kind or self.cpu

    def to_json(self) -> dict[str, Any]:
        return _to_json(self)

    @classmethod
    def from_json(cls, data: Any, source: Path | str = SUMMARY_FILE) -> Machine:
        return _from_json(cls, data, source)


def cpu_kind(model_name: str, family: int | None, model: int | None, isa: str | None) -> str:
    """The name under which timings are compared: CPU-seconds of two CPUs of one kind are one
    unit. A model name alone does not tell CPUs apart (virtual machines report ``AMD EPYC``
    for a Zen 1 and a Zen 5, whose steps differ 2x), so the vendor's family and model (the
    microarchitecture) and torch's vector ISA (``AVX2``, ``AVX512``: which kernels run) are
    added where known: ``AMD EPYC (family 23 model 1, AVX2)``."""
    details = [f"family {family} model {model}"] if family is not None and model is not None else []
    details += [isa] if isa else []
    return f"{model_name} ({', '.join(details)})" if details else model_name


def fingerprint_cpu_kind(fingerprint: Mapping[str, Any] | None) -> str | None:
    """The CPU kind of a summary's ``fingerprint`` (the process that wrote it): its
    ``cpu_kind``, else one made from its ``cpu_facts``, else its ``cpu`` model name alone
    (fingerprints written before either); None without a CPU."""
    if not fingerprint:
        return None
    recorded = fingerprint.get("cpu_kind")
    if isinstance(recorded, str):
        return recorded
    facts = fingerprint.get("cpu_facts")
    name = fingerprint.get("cpu")
    if isinstance(facts, Mapping) and isinstance(facts.get("model_name"), str):
        family, model, isa = facts.get("family"), facts.get("model"), facts.get("isa")
        return cpu_kind(facts["model_name"], family, model, isa)
    return name if isinstance(name, str) else None


def _machines(value: Any) -> tuple[Machine, ...]:
    if not isinstance(value, list | tuple):
        raise ValueError(f"expected a list of machines, got {value!r}")
    try:
        return tuple(Machine.from_json(v) for v in value)
    except ResultsFileError as exc:
        raise ValueError(exc.problem) from None


@dataclass(frozen=True)
class RunSummary:
    """``summary.json``: how a run ended and what it measured (docs/results.md).

    The harness writes every field when its run ends. A run whose process died first gets a
    summary from its executor (:func:`benchsuite.grid.executors.base.record_dead_run`) that knows
    only the first fields: its measurements are None (null). Files written before a field
    existed read with that field None (``notes`` empty).
    """

    run_id: str
    status: RunState = field(metadata={PARSE: _state_in(ENDED)})
    """One of :data:`ENDED`."""
    failure: Failure | None = field(default=None, metadata={PARSE: _optional(_failure)})
    """None unless ``status`` is failed."""
    steps_done: int | None = None
    """The furthest step the run recorded."""
    final_eval_return_mean: float | None = None
    best_eval_return_mean: float | None = None
    time_train_s: float | None = None
    time_eval_s: float | None = None
    time_total_s: float | None = None
    """Wall-clock seconds at the last evaluation, across resumes (None without one)."""
    peak_rss_mb: float | None = None
    checkpoints_written: int | None = None
    checkpoint_bytes_written: int | None = None
    checkpoint_time_s: float | None = None
    time_train_cpu_s: float | None = None
    cpu_share_mean: float | None = None
    cpu_share_std: float | None = None
    load_avg_mean: float | None = None
    co_runners_mean: float | None = None
    exclusive: bool | None = None
    """Whether the ``bench run`` that finished it was ``--exclusive`` (None: not recorded)."""
    notes: tuple[str, ...] = ()
    """What the user must hear about (a fallback to an older checkpoint, ...)."""
    fingerprint: dict[str, Any] | None = None
    """Package versions, CPU, threads, pinning, git commit (``benchsuite.run.fingerprint``) of the
    process that wrote the summary."""
    machines: tuple[Machine, ...] | None = field(
        default=None, metadata={PARSE: _optional(_machines), OMITTED_WHEN_NONE: True}
    )
    """Every machine that trained the run, from which step (None, left out of the file: written
    before they were recorded, or by an executor for a run that died)."""
    final_eval_success_rate: float | None = field(default=None, metadata={OMITTED_WHEN_NONE: True})
    """Goal tasks only (left out of the file otherwise)."""
    message: str | None = field(default=None, metadata={OMITTED_WHEN_NONE: True})
    """Why an interrupted run stopped, or how a dead run died (left out of the file if None)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "notes", tuple(self.notes))  # a list given: kept immutable
        if self.machines is not None:
            object.__setattr__(self, "machines", tuple(self.machines))

    def to_json(self) -> dict[str, Any]:
        """The content of ``summary.json``."""
        return _to_json(self)

    def cpu_kinds(self) -> tuple[tuple[int, str], ...]:
        """``(from step, CPU kind)`` of each machine that trained the run, in order
        (:attr:`Machine.kind`); for a run whose summary names no machines, the kind of the
        process that wrote it from step 0 (:func:`fingerprint_cpu_kind`); empty if neither.
        The last machine is the process that wrote the summary: where it predates
        ``cpu_kind`` and its model name is the fingerprint's, the fingerprint's kind is its, and
        so is that of each earlier machine without ``cpu_kind`` with the same model name,
        hostname and CPU count (the same machine, resumed)."""
        written_by = fingerprint_cpu_kind(self.fingerprint)
        if not self.machines:
            return ((0, written_by),) if written_by else ()
        last = self.machines[-1]
        known = last.cpu_kind or (
            written_by if written_by and last.cpu == (self.fingerprint or {}).get("cpu") else None
        )

        def same_as_last(m: Machine) -> bool:
            return (m.cpu, m.hostname, m.cpu_count) == (last.cpu, last.hostname, last.cpu_count)

        return tuple(
            (m.step, known if m.cpu_kind is None and known and same_as_last(m) else m.kind)
            for m in self.machines
        )

    @classmethod
    def from_json(cls, data: Any, source: Path | str = SUMMARY_FILE) -> RunSummary:
        """Read parsed ``summary.json`` content; :class:`ResultsFileError` naming ``source``
        if it is not a summary."""
        return _from_json(cls, data, source)


def ended_state(summary: RunSummary | None) -> RunState:
    """The state a run's files record, leaving its lock aside: what the summary says; with
    none, interrupted (it started and never finished: resumable).

    For the process that holds the run's lock (the harness asks whether the run it is about
    to train was finished meanwhile); every other reader asks :func:`current_state`."""
    return RunState.INTERRUPTED if summary is None else summary.status


class _Unread(enum.Enum):
    UNREAD = "unread"


UNREAD = _Unread.UNREAD
""":func:`current_state`'s default: read the run's ``summary.json`` itself."""


def current_state(
    run_dir: Path, summary: RunSummary | None | _Unread = UNREAD
) -> RunState:
    """Where the run in ``run_dir`` stands now: the one answer every reader uses (``bench
    run``'s plan and dry run, ``bench status``, ``bench stop``, ``bench report``, ``bench
    evaluate``).

    - new: it has no ``config.yaml`` (nothing of it written yet; ``prepare_run_dir`` writes
      it first);
    - running: a live process holds its lock, whatever its files say (the harness removes
      the old summary only once it holds the lock);
    - else what its ``summary.json`` says (done, failed or interrupted), and interrupted
      without one (it started and never finished: a process that died, or one that is
      building its run and has not taken the lock yet; either way resumable).

    ``summary``: the run's summary when the caller has read it already (None: it has none,
    or the caller counts an unreadable one as none); by default it is read here, and a
    malformed file raises :class:`ResultsFileError`. Whether the folder holds the run the
    caller means is not checked here (:func:`check_holds`).
    """
    if not (run_dir / CONFIG_FILE).is_file():
        return RunState.NEW
    if is_locked(run_dir):
        return RunState.RUNNING
    if summary is UNREAD:
        summary = read_summary(run_dir)
    return ended_state(summary)


# -- status.json ------------------------------------------------------------------------------
@dataclass(frozen=True)
class LiveStatus:
    """``status.json``: where a run stands, rewritten by the harness after every chunk.

    Every field but ``state`` may be missing from a file (None, ``step`` 0): readers are views
    that show what they find.
    """

    state: RunState = field(metadata={PARSE: _state_in(STATUS_FILE_STATES)})
    """One of :data:`STATUS_FILE_STATES`."""
    run_id: str | None = None
    pid: int | None = None
    host: str | None = None
    step: int = 0
    steps: int | None = None
    sps: float | None = None
    """Training steps per second over the last interval."""
    rate_sps: float | None = None
    """Environment steps per wall second between the last two evaluations (training and
    evaluation together): what ETAs extrapolate. None before the second evaluation."""
    eval_return_mean: float | None = None
    updated: float | None = None
    """Unix time of the write."""
    notes: tuple[str, ...] = ()
    """This attempt's notes so far (``RunSummary.notes`` once it ends): the live view prints
    each as it appears, so a warning given when the run is built is not held back for hours."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "notes", tuple(self.notes))

    def to_json(self) -> dict[str, Any]:
        """The content of ``status.json``."""
        return _to_json(self)

    @classmethod
    def from_json(cls, data: Any, source: Path | str = STATUS_FILE) -> LiveStatus:
        """Read parsed ``status.json`` content; :class:`ResultsFileError` naming ``source``
        if it is not a status."""
        return _from_json(cls, data, source)


@dataclass(frozen=True)
class RunSpec:
    """One run: (algorithm, resolved config, environment, seed, budget) and where it writes."""

    experiment: str
    algo: str
    env_id: str
    seed: int
    steps: int
    eval_every: int
    eval_episodes: int
    checkpoint_every: int
    config: Mapping[str, Any]
    preset: str | None
    out: Path
    env_info: Mapping[str, Any] = field(default_factory=dict)
    plugin: str = ""
    """The algorithm plugin; ``algo`` may be a named variant of it (default: same as algo)."""
    env_options: Mapping[str, Any] = field(default_factory=dict)
    capabilities: Mapping[str, Any] = field(default_factory=dict)
    """The plugin's declared capabilities (``ensemble``, ``goal_conditioned``, ...), recorded
    so the report knows an ensemble by its declaration, not by its data."""
    keep_checkpoints: bool = False
    """Keep the training checkpoint of a finished run (default: only its final policy)."""
    tensorboard: bool = False
    """Also write the metrics as TensorBoard event files in ``tb/``. How the numbers are shown,
    not what they are: outside the run id and ``config.yaml``, and may change between resumes."""
    neutral: Mapping[str, Any] = field(default_factory=dict)
    """Config keys (dotted) left out of the run id while they hold these values: keys added
    after runs were recorded (``config.neutral_values`` of the plugin's config class)."""

    @property
    def plugin_name(self) -> str:
        return self.plugin or self.algo

    @property
    def run_id(self) -> str:
        """Stable id: a hash of everything that changes what the run computes."""
        described = self._described()
        identity = {key: described[key] for key in IDENTITY_KEYS}
        identity["config"] = identity_config(identity["config"], self.neutral)
        blob = json.dumps(identity, sort_keys=True).encode()
        return hashlib.sha256(blob).hexdigest()[:16]

    @property
    def run_dir(self) -> Path:
        return self.out / self.experiment / self.env_id / self.algo / f"seed-{self.seed}"

    @property
    def label(self) -> str:
        return f"{self.env_id}/{self.algo}/seed-{self.seed}"

    def to_config_file(self) -> dict[str, Any]:
        """The content of ``config.yaml`` (fully resolved)."""
        return {"run_id": self.run_id, **self._described()}

    def _described(self) -> dict[str, Any]:
        return {
            "experiment": self.experiment,
            "algo": self.algo,
            "env": self.env_id,
            "seed": self.seed,
            "steps": self.steps,
            "eval_every": self.eval_every,
            "eval_episodes": self.eval_episodes,
            "checkpoint_every": self.checkpoint_every,
            "keep_checkpoints": self.keep_checkpoints,
            "preset": self.preset,
            "plugin": self.plugin_name,
            "env_options": jsonable(dict(self.env_options)),
            "config": jsonable(dict(self.config)),
            "env_info": jsonable(dict(self.env_info)),
            "capabilities": jsonable(dict(self.capabilities)),
        }


class ForeignRunError(UserError):
    """A run's folder holds another run (another config, budget or evaluation protocol: its
    ``config.yaml`` names another run id), or files without a ``config.yaml``.

    A :class:`~benchsuite.errors.UserError` (exit status 2), raised with the same message
    wherever it is found: by ``bench run``'s plan before anything is written, and by
    :func:`prepare_run_dir` when a run or an executor is about to write there.
    """

    def __init__(self, run_dir: Path, expected: str, found: str | None) -> None:
        self.run_dir, self.expected, self.found = Path(run_dir), expected, found
        held = "files without config.yaml" if found is None else f"run {found}"
        super().__init__(
            f"{run_dir} already holds {held}, not run {expected} (a different config, "
            "budget or evaluation protocol). Refusing to overwrite it: choose another "
            "--experiment or --out, or move that folder away."
        )


def check_holds(spec: RunSpec, config: Mapping[str, Any] | None) -> None:
    """:class:`ForeignRunError` unless ``config`` (``spec.run_dir``'s ``config.yaml`` as read;
    None: the folder has files but no ``config.yaml``) is ``spec``'s run."""
    found = None if config is None else str(config.get("run_id"))
    if found != spec.run_id:
        raise ForeignRunError(spec.run_dir, spec.run_id, found)


def prepare_run_dir(spec: RunSpec) -> None:
    """Create the run directory and its ``config.yaml``; :class:`ForeignRunError` if the
    folder's ``config.yaml`` is another run's."""
    spec.run_dir.mkdir(parents=True, exist_ok=True)
    existing = read_config(spec.run_dir)
    if existing is None:
        write_config(spec.run_dir, spec)
    else:
        check_holds(spec, existing)


def last_recorded_step(run_dir: Path) -> int:
    """The step of the last complete line of ``metrics.jsonl`` (0 if none)."""
    last = 0
    for record in read_jsonl(run_dir / METRICS_FILE):
        if isinstance(record.get(Metric.STEP), int):
            last = record[Metric.STEP]
    return last


def move_aside(run_dir: Path) -> Path:
    """Move everything of an earlier attempt but ``config.yaml``, the log and the lock into a
    new ``discarded-<k>/`` inside ``run_dir`` (never deleting); return that folder."""
    k = 1
    while (aside := run_dir / f"{ASIDE_PREFIX}{k}").exists():
        k += 1
    aside.mkdir()
    staying = {CONFIG_FILE, LOG_FILE, LOCK_FILE}
    for path in sorted(run_dir.iterdir()):
        if path.name not in staying and not path.name.startswith(ASIDE_PREFIX):
            os.replace(path, aside / path.name)
    return aside


def find_run_dirs(root: Path) -> list[Path]:
    """Every run directory (one holding ``config.yaml``) under ``root``, inclusive, sorted."""
    if (root / CONFIG_FILE).is_file():
        return [root]
    return sorted(p.parent for p in root.rglob(CONFIG_FILE) if p.is_file())


def jsonable(value: Any) -> Any:
    """Numpy scalars/arrays and non-finite floats made JSON-safe (NaN/inf -> null)."""
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    return value


def atomic_write_text(path: Path, text: str) -> None:
    """Write via a temp file and rename: a reader sees the old or the new file, never half."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with open(tmp, "w") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def write_json(path: Path, data: Mapping[str, Any]) -> None:
    atomic_write_text(path, json.dumps(jsonable(data), indent=2, sort_keys=False) + "\n")


def write_config(run_dir: Path, spec: RunSpec) -> None:
    atomic_write_text(run_dir / CONFIG_FILE, yaml.safe_dump(spec.to_config_file(), sort_keys=False))


_YamlLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml is ~10x faster


def read_config(run_dir: Path) -> dict[str, Any] | None:
    """``config.yaml`` of ``run_dir`` (None if absent); ResultsFileError if it is not YAML
    or not a mapping."""
    path = run_dir / CONFIG_FILE
    try:
        config = yaml.load(path.read_text(), Loader=_YamlLoader)
    except FileNotFoundError:
        return None
    except yaml.YAMLError as exc:
        raise ResultsFileError(path, f"not YAML ({exc})") from None
    if not isinstance(config, dict):
        raise ResultsFileError(path, f"not a mapping (a {type(config).__name__})")
    return config


def read_json(path: Path) -> dict[str, Any] | None:
    """A JSON file's content, None if it is absent or not JSON (for the queue files)."""
    try:
        return json.loads(path.read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None


def _read_record(path: Path, record: Any) -> Any:
    """``record.from_json`` of the JSON file at ``path``: None if absent, ResultsFileError
    if it is not JSON or not such a record."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        return None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ResultsFileError(path, f"not JSON ({exc})") from None
    return record.from_json(data, path)


def read_summary(run_dir: Path) -> RunSummary | None:
    """The run's ``summary.json`` (None if it has none); ResultsFileError if malformed."""
    return _read_record(run_dir / SUMMARY_FILE, RunSummary)


def write_summary(run_dir: Path, summary: RunSummary) -> None:
    write_json(run_dir / SUMMARY_FILE, summary.to_json())


def read_status(run_dir: Path) -> LiveStatus | None:
    """The run's ``status.json`` (None if it has none); ResultsFileError if malformed."""
    return _read_record(run_dir / STATUS_FILE, LiveStatus)


def peek_status(run_dir: Path) -> LiveStatus | None:
    """The run's ``status.json`` for views that must not stop what they watch (the live
    progress view, co-runner counting inside a run): a malformed file counts as none."""
    try:
        return read_status(run_dir)
    except ResultsFileError:
        return None


def write_status(run_dir: Path, status: LiveStatus) -> None:
    write_json(run_dir / STATUS_FILE, status.to_json())


def _jsonl_lines(records: Iterable[Mapping[str, Any]]) -> str:
    """Records as JSON lines, each JSON-safe (:func:`jsonable`) and newline-terminated."""
    return "".join(json.dumps(jsonable(record)) + "\n" for record in records)


class JsonlSink:
    """Append-only JSON-lines file, one flushed line per record."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def append(self, record: Mapping[str, Any]) -> None:
        self.extend([record])

    def extend(self, records: Iterable[Mapping[str, Any]]) -> None:
        """Append ``records`` with one flush and fsync (creates the file, even for none)."""
        with open(self.path, "a") as fh:
            fh.write(_jsonl_lines(records))
            fh.flush()
            os.fsync(fh.fileno())

    def truncate_to(self, n_records: int) -> None:
        """Keep the first ``n_records`` complete lines (drops lines written after a checkpoint
        and a torn last line from a crash)."""
        records = list(read_jsonl(self.path))[:n_records]
        atomic_write_text(self.path, _jsonl_lines(records))


def read_jsonl(path: Path, problems: list[str] | None = None) -> Iterator[dict[str, Any]]:
    """The records (JSON objects, one a line) of a JSON-lines file, in order; none if the
    file is absent.

    A torn last line (a crash mid-write leaves it without its newline) is skipped, and so is
    a complete line that is not a JSON object (blank lines quietly); each skip is described
    in ``problems`` when a list is given (``bench report`` shows them as warnings).
    """
    if not path.exists():
        return
    with open(path) as fh:
        for number, line in enumerate(fh, start=1):
            if not line.endswith("\n"):
                if problems is not None:
                    problems.append(f"{path}: truncated last line skipped")
                return
            if not line.strip():
                continue
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                record = None
            if isinstance(record, dict):
                yield record
            elif problems is not None:
                problems.append(f"{path}: bad line {number} skipped")
