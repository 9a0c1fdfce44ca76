"""One run: a learner, an environment, the benchmark, on disk (algorithms §6, §8).

The run directory holds

- ``config.json``: the resolved configuration, seed, package versions and git revision;
- ``evaluation.csv``: one row per evaluation (every ``eval_every`` movements, and at 0);
- ``trace.npz``: per movement the action, outcome, goal, competence, strategy, goal mode and
  status, plus the demonstrations received (movement, action or NaN for an outcome-only
  teacher, outcome, source, teacher index and requested goal or NaN; written at the end);
- ``checkpoint.npz``: the whole state after the last evaluation; ``run(..., resume=True)``
  continues from it and ends byte-identical to an uninterrupted run;
- ``result.json``: written last (final evaluation, timing, inputs, and ``budget``: the share of
  movements per strategy and of exact replays, ``sgim.budget``); its presence (with a readable
  ``trace.npz`` of the right length) marks the run complete.

One process at a time works in a run directory: ``run`` holds an exclusive lock on
``.run.lock`` inside it (``sgim.io.hold_lock``). ``config.json``, the checkpoint and
``result.json`` record the run's *inputs* (the resolved configuration, the SHA-256 of every file
it names, the sgim version); a resume whose inputs differ is refused, naming the input.

Randomness: ``SeedSequence(seed).spawn(4)`` gives the learner's, the environment's, the
evaluation's and the teacher's generators, so evaluating never changes the run.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np
from threadpoolctl import threadpool_limits

from sgim import __version__
from sgim.budget import budget
from sgim.config import ConfigError, build_dataclass, check_finite, dataclass_to_dict
from sgim.envs import Environment, Status, check_env_name, make_env
from sgim.experiment.evaluation import EVALUATION_COLUMNS, Evaluation, evaluate
from sgim.io import (
    LockHeld,
    atomic_savez,
    atomic_write_json,
    atomic_write_text,
    file_sha256,
    hold_lock,
    json_value,
    load_state,
    npz_shapes,
    remove_temporaries,
    save_state,
    writable_dir_problem,
)
from sgim.learners import LearnerContext, make_learner
from sgim.learners.base import Learner, Proposal, Teacher, rng_state, set_rng_state
from sgim.learners.registry import check_learner_name
from sgim.provenance import git_revision, versions
from sgim.sets.data import BenchmarkSet, default_benchmark
from sgim.spaces import Box, FloatArray
from sgim.types import SAGG_RIAC

CONFIG_FILE = "config.json"
EVALUATION_FILE = "evaluation.csv"
TRACE_FILE = "trace.npz"
CHECKPOINT_FILE = "checkpoint.npz"
RESULT_FILE = "result.json"
RUN_LOCK_FILE = ".run.lock"

#: largest coordinate of a task space or benchmark goal: squared distances between such points
#: stay far from float overflow (1e308), so nearest-neighbour search and errors stay finite
MAX_COORDINATE = 1e100

#: side multiplier of the large task space around the outcome box (algorithms §8); the one
#: source of the paper's 20x factor (``Preset.large_scale`` defaults to it)
LARGE_TASK_SPACE_SCALE = 20.0
#: default side multipliers of the task space around the outcome box (algorithms §8)
TASK_SPACE_SCALES = {"small": 1.0, "large": LARGE_TASK_SPACE_SCALE}


@dataclass(frozen=True)
class RunConfig:
    """Everything that determines a run."""

    env: str = "arm"
    env_params: dict[str, Any] = field(default_factory=dict)
    learner: str = SAGG_RIAC
    learner_params: dict[str, Any] = field(default_factory=dict)
    #: teacher options for learners that take demonstrations (see ``sgim.teaching.teachers``)
    teacher: dict[str, Any] = field(default_factory=dict)
    movements: int = 5000
    eval_every: int = 250
    seed: int = 0
    #: ``small``: the environment's outcome box; ``large``: each side x20 (algorithms §8)
    task_space: Literal["small", "large"] = "small"
    #: side multiplier overriding the one implied by ``task_space``
    task_space_scale: float | None = None
    #: a benchmark-set JSON file; None uses the environment's default set
    benchmark: str | None = None
    #: most movements executed together when a learner can batch them (random babbling)
    batch: int = 50

    def __post_init__(self) -> None:
        if self.movements < 0:
            raise ConfigError(f"movements: must be >= 0, got {self.movements}")
        if self.eval_every < 1:
            raise ConfigError(f"eval_every: must be >= 1, got {self.eval_every}")
        if self.seed < 0:
            raise ConfigError(f"seed: must be >= 0, got {self.seed}")
        if self.batch < 1:
            raise ConfigError(f"batch: must be >= 1, got {self.batch}")
        if self.task_space_scale is not None and not 0 < self.task_space_scale < np.inf:
            raise ConfigError(
                f"task_space_scale: must be a finite number > 0, got {self.task_space_scale}"
            )
        for name in ("env_params", "learner_params", "teacher"):
            check_finite(getattr(self, name), name)
        # names are checked here, where a configuration enters; parameter values when the run
        # is built (``build``: they need the environment's spaces)
        check_learner_name(self.learner)
        check_env_name(self.env)

    @property
    def scale(self) -> float:
        if self.task_space_scale is not None:
            return self.task_space_scale
        return TASK_SPACE_SCALES[self.task_space]

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> RunConfig:
        return build_dataclass(cls, d)

    def to_dict(self) -> dict[str, Any]:
        return dict(dataclass_to_dict(self))


@dataclass
class Setup:
    """The objects a configuration resolves to."""

    config: RunConfig
    env: Environment
    task_space: Box
    benchmark: BenchmarkSet
    learner: Learner
    env_rng: np.random.Generator
    eval_rng: np.random.Generator


def build(config: RunConfig) -> Setup:
    """Resolve a configuration into objects; every invalid field raises ``ConfigError``."""
    try:
        env = make_env(config.env, **config.env_params)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    task_space = env.outcome_space.scaled(config.scale)
    _check_coordinates(
        "task_space_scale",
        task_space.low,
        task_space.high,
        what=f"{config.scale:g} gives a task space that",
    )
    if config.benchmark is not None:
        benchmark = _load_benchmark(config.benchmark)
        if benchmark.goals.shape[1] != env.outcome_space.dim:
            raise ConfigError(
                f"benchmark: goals have {benchmark.goals.shape[1]} dimensions, "
                f"the environment's outcomes {env.outcome_space.dim}"
            )
        _check_coordinates(
            "benchmark",
            benchmark.goals,
            benchmark.grid.box.low,
            benchmark.grid.box.high,
            what=str(config.benchmark),
        )
    else:
        benchmark = default_benchmark(env)
    learner_ss, env_ss, eval_ss, teacher_ss = np.random.SeedSequence(config.seed).spawn(4)
    teacher = _make_teacher(config, env, np.random.default_rng(teacher_ss))
    context = LearnerContext(
        motor_space=env.motor_space,
        task_space=task_space,
        rest_outcome=env.rest_outcome,
        rng=np.random.default_rng(learner_ss),
        teacher=teacher,
    )
    learner = make_learner(config.learner, context, config.learner_params)
    return Setup(
        config=config,
        env=env,
        task_space=task_space,
        benchmark=benchmark,
        learner=learner,
        env_rng=np.random.default_rng(env_ss),
        eval_rng=np.random.default_rng(eval_ss),
    )


def _load_benchmark(path: str) -> BenchmarkSet:
    try:
        return BenchmarkSet.load(path)
    except FileNotFoundError:
        raise ConfigError(f"benchmark: file not found: {path}") from None
    except IsADirectoryError:
        raise ConfigError(f"benchmark: {path} is a directory, not a benchmark-set file") from None
    except OSError as exc:
        raise ConfigError(f"benchmark: cannot read {path} ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise ConfigError(f"benchmark: {path} is not a text (UTF-8 JSON) file") from None
    except (ValueError, RecursionError) as exc:  # JSONDecodeError is a ValueError
        raise ConfigError(f"benchmark: {path}: {exc}") from None


def _check_coordinates(name: str, *arrays: Any, what: str = "") -> None:
    """Refuse coordinates beyond ``MAX_COORDINATE`` (their squared distances would overflow)."""
    worst = max(float(np.max(np.abs(a))) if np.size(a) else 0.0 for a in arrays)
    if not worst <= MAX_COORDINATE:
        raise ConfigError(
            f"{name}: {what} has coordinates up to {worst:.3g}; at most {MAX_COORDINATE:g} is "
            "supported (squared distances would overflow)"
        )


def _make_teacher(
    config: RunConfig, env: Environment, rng: np.random.Generator
) -> Teacher | Mapping[str, Teacher] | None:
    """The teacher of learners that take demonstrations (``sgim.teaching``), the named
    teachers of an active learner, else None."""
    from sgim.teaching.teachers import ACTIVE_LEARNERS, make_teacher, make_teachers

    if config.learner in ACTIVE_LEARNERS:
        return make_teachers(config.teacher, env, rng)
    return make_teacher(config.learner, config.teacher, env, rng)


class Trace:
    """Per-movement records, appended batch by batch."""

    def __init__(self, n_a: int, n_y: int) -> None:
        self.n_a, self.n_y = n_a, n_y
        self.parts: dict[str, list[np.ndarray]] = {k: [] for k in self.empty()}

    def empty(self) -> dict[str, np.ndarray]:
        n_a, n_y = self.n_a, self.n_y
        return {
            "actions": np.zeros((0, n_a)),
            "outcomes": np.zeros((0, n_y)),
            "goals": np.zeros((0, n_y)),
            "competence": np.zeros(0),
            "strategy": np.zeros(0, dtype=np.int8),
            "goal_mode": np.zeros(0, dtype=np.int8),
            "status": np.zeros(0, dtype=np.int8),
            "demo_movement": np.zeros(0, dtype=np.int64),
            "demo_actions": np.zeros((0, n_a)),
            "demo_outcomes": np.zeros((0, n_y)),
            "demo_source": np.zeros(0, dtype=np.int64),
            "demo_teacher": np.zeros(0, dtype=np.int64),
            "demo_request": np.zeros((0, n_y)),
        }

    def append(
        self,
        movement: int,
        proposal: Proposal,
        outcomes: FloatArray,
        status: np.ndarray,
        competence: FloatArray,
    ) -> None:
        p = self.parts
        p["actions"].append(proposal.actions)
        p["outcomes"].append(outcomes)
        p["goals"].append(proposal.goals)
        p["competence"].append(np.asarray(competence, dtype=float))
        p["strategy"].append(proposal.strategy)
        p["goal_mode"].append(proposal.goal_mode)
        p["status"].append(np.asarray(status, dtype=np.int8))
        for demo in proposal.demonstrations:
            p["demo_movement"].append(np.array([movement], dtype=np.int64))
            no_action = np.full((1, self.n_a), np.nan)  # an outcome-only demonstration
            p["demo_actions"].append(no_action if demo.action is None else demo.action[None, :])
            p["demo_outcomes"].append(demo.outcome[None, :])
            p["demo_source"].append(np.array([demo.source], dtype=np.int64))
            p["demo_teacher"].append(np.array([demo.teacher], dtype=np.int64))
            request = np.full(self.n_y, np.nan) if demo.request is None else demo.request
            p["demo_request"].append(np.asarray(request, dtype=float)[None, :])

    def arrays(self) -> dict[str, np.ndarray]:
        """The whole trace; the parts are compacted into one array each (a long run appends
        millions of one-row arrays, whose per-object overhead would dominate its memory)."""
        empty = self.empty()
        whole = {
            k: np.concatenate([empty[k], *v]).astype(empty[k].dtype) for k, v in self.parts.items()
        }
        self.parts = {k: [v] for k, v in whole.items()}
        return {k: v.copy() for k, v in whole.items()}

    def own_outcomes(self) -> FloatArray:
        """Outcomes of the movements whose status is OK (demonstrations are not movements)."""
        if not self.parts["outcomes"]:
            return np.zeros((0, self.n_y))
        for k in ("outcomes", "status"):
            if len(self.parts[k]) > 1:
                self.parts[k] = [np.concatenate(self.parts[k])]
        outcomes, status = self.parts["outcomes"][0], self.parts["status"][0]
        return outcomes[status == Status.OK]

    def load(self, arrays: dict[str, np.ndarray]) -> None:
        self.parts = {k: [np.asarray(arrays[k])] for k in self.empty()}


@dataclass
class Timing:
    """Wall time spent per part of the loop, in seconds."""

    environment: float = 0.0
    learner: float = 0.0
    evaluation: float = 0.0
    io: float = 0.0


ProgressCallback = Callable[[int, int, Evaluation | None], None]


def run(
    config: RunConfig,
    out: str | Path,
    *,
    resume: bool = False,
    progress: ProgressCallback | None = None,
) -> dict[str, Any]:
    """Run ``config`` into directory ``out``; returns the content of ``result.json``.

    Everything is validated before the directory is created; the directory is locked for the
    whole run (a second process gets ``ConfigError`` naming the lock).
    """
    out_dir = Path(out)
    problem = writable_dir_problem(out_dir)
    if problem is not None:
        raise ConfigError(f"out: {problem}")
    setup = build(config)  # validates everything before any file is written
    inputs = run_inputs(setup)
    created = _make_dir(out_dir)
    try:
        with hold_lock(out_dir / RUN_LOCK_FILE, "another sgim run"):
            return _locked_run(setup, inputs, out_dir, resume, progress)
    except LockHeld as exc:
        raise ConfigError(
            f"out: {exc}; wait for it to finish, or choose another directory"
        ) from None
    except PermissionError as exc:
        raise ConfigError(f"out: cannot write in {out_dir} ({exc.strerror or exc})") from None
    except ConfigError:
        if created:
            _remove_if_empty(out_dir)
        raise


def _make_dir(out_dir: Path) -> bool:
    """Create ``out_dir`` (and its parents); True if this call created it."""
    try:
        out_dir.parent.mkdir(parents=True, exist_ok=True)
        out_dir.mkdir()
    except FileExistsError:
        if not out_dir.is_dir():
            raise ConfigError(f"out: {out_dir} is a file, not a directory") from None
        return False
    except OSError as exc:
        raise ConfigError(f"out: cannot create {out_dir} ({exc.strerror or exc})") from None
    return True


def _remove_if_empty(path: Path) -> None:
    try:
        path.rmdir()
    except OSError:
        pass


def _locked_run(
    setup: Setup,
    inputs: dict[str, Any],
    out_dir: Path,
    resume: bool,
    progress: ProgressCallback | None,
) -> dict[str, Any]:
    config = setup.config
    remove_temporaries(out_dir)  # left by a killed writer; nobody else writes here now
    record = _existing_record(out_dir)
    if record is None:
        foreign = [p.name for p in out_dir.iterdir() if p.name != RUN_LOCK_FILE]
        if foreign:
            raise ConfigError(
                f"out: {out_dir} exists and is not an sgim run directory (it holds {foreign[0]})"
            )
        atomic_write_json(out_dir / CONFIG_FILE, _config_record(config, inputs))
    else:
        if not resume:
            raise ConfigError(
                f"out: {out_dir} already holds a run; pass --resume to continue it "
                "or choose another directory"
            )
        prior = _record_config(out_dir, record)
        if "inputs" in record:
            check_inputs(record["inputs"], inputs, f"the run in {out_dir}")
        else:  # written by an sgim without input records
            _check_same(prior, config)
        if (out_dir / RESULT_FILE).is_file():
            if complete_run_problem(out_dir) is None:
                result: dict[str, Any] = json.loads((out_dir / RESULT_FILE).read_text())
                if "inputs" in result:
                    check_inputs(result["inputs"], inputs, f"{out_dir / RESULT_FILE}")
                return result
            # damaged after completion: run it again from the start (same seed, same files)
            for name in (RESULT_FILE, TRACE_FILE, EVALUATION_FILE, CHECKPOINT_FILE):
                (out_dir / name).unlink(missing_ok=True)
    # one BLAS thread: the memory's scans are bandwidth-bound, and extra threads only contend
    # (tens of times slower on a loaded 2-core machine, docs/inverse_model.md)
    with threadpool_limits(limits=1, user_api="blas"):
        return _loop(setup, inputs, out_dir, progress)


def run_inputs(setup: Setup) -> dict[str, Any]:
    """What a run's results depend on: the resolved configuration (every parameter, defaults
    filled in, so equivalent configurations compare equal), the SHA-256 of each file it names,
    and the sgim version."""
    config = setup.config
    d = config.to_dict()
    d["task_space_scale"] = config.scale
    params = getattr(setup.learner, "params", None)
    if dataclasses.is_dataclass(params) and not isinstance(params, type):
        d["learner_params"] = dataclass_to_dict(params)
    env = setup.env
    if dataclasses.is_dataclass(env) and not isinstance(env, type):
        fields = [
            f.name
            for f in dataclasses.fields(env)
            if f.init and f.name != "name" and not f.name.startswith("_")
        ]
        try:
            d["env_params"] = json_value({k: getattr(env, k) for k in fields})
        except TypeError:
            pass  # not JSON-able: compare the parameters as given
    from sgim.teaching.teachers import TEACHING_LEARNERS, TeacherParams

    if config.learner in TEACHING_LEARNERS:
        d["teacher"] = dataclass_to_dict(build_dataclass(TeacherParams, config.teacher, "teacher"))
    files = {}
    for name, path in (
        ("benchmark", config.benchmark),
        ("teacher.teaching_set", config.teacher.get("teaching_set")),
        ("teacher.file", config.teacher.get("file")),
    ):
        if isinstance(path, str):
            try:
                files[name] = {"path": path, "sha256": file_sha256(path)}
            except OSError as exc:
                raise ConfigError(f"{name}: cannot read {path} ({exc.strerror or exc})") from None
    return {"config": json_value(d), "files": files, "sgim": __version__}


def check_inputs(stored: Any, current: dict[str, Any], where: str) -> None:
    """Refuse to continue a run whose recorded inputs differ from ``current``, naming the input."""
    if not isinstance(stored, dict):
        raise ConfigError(f"out: {where} has no valid record of its inputs")
    diff = _first_diff(stored.get("config"), current["config"], "")
    if diff is not None:
        key, old, new = diff
        raise ConfigError(
            f"{key}: the run being resumed has {old!r}, the command asks for {new!r} ({where})"
        )
    old_files, new_files = stored.get("files") or {}, current["files"]
    for name in sorted(set(old_files) | set(new_files)):
        old_f, new_f = old_files.get(name) or {}, new_files.get(name) or {}
        if old_f.get("sha256") != new_f.get("sha256"):
            raise ConfigError(
                f"{name}: the contents of {new_f.get('path', old_f.get('path'))} changed since "
                f"the run started (sha256 {str(old_f.get('sha256'))[:12]} then, "
                f"{str(new_f.get('sha256'))[:12]} now); restore the file or start a new run"
            )
    if stored.get("sgim") != current["sgim"]:
        raise ConfigError(
            f"sgim: the run being resumed was made by sgim {stored.get('sgim')}, this is "
            f"{current['sgim']}; finish it with that version or start a new run"
        )


def _first_diff(a: Any, b: Any, prefix: str) -> tuple[str, Any, Any] | None:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            diff = _first_diff(a.get(k), b.get(k), f"{prefix}.{k}" if prefix else k)
            if diff is not None:
                return diff
        return None
    return None if a == b else (prefix or "config", a, b)


def _loop(
    setup: Setup, inputs: dict[str, Any], out_dir: Path, progress: ProgressCallback | None
) -> dict[str, Any]:
    config, env, learner = setup.config, setup.env, setup.learner
    trace = Trace(env.motor_space.dim, env.outcome_space.dim)
    evaluations: list[Evaluation] = []
    timing = Timing()
    movement = 0
    checkpoint = out_dir / CHECKPOINT_FILE
    if checkpoint.is_file():
        try:
            snapshot = load_state(checkpoint)
        except ValueError as exc:
            raise ConfigError(
                f"checkpoint: {checkpoint} is unreadable ({exc}); delete it to restart the run"
            ) from None
        if "inputs" in snapshot:
            check_inputs(snapshot["inputs"], inputs, str(checkpoint))
        try:
            movement = _restore(snapshot, setup, trace, evaluations, timing)
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(
                f"checkpoint: {checkpoint} does not fit this run ({type(exc).__name__}: {exc}); "
                "delete it to restart the run"
            ) from None
    started = time.perf_counter()

    def evaluate_now() -> None:
        t0 = time.perf_counter()
        ev = evaluate(learner, env, setup.benchmark, setup.eval_rng, movement, trace.own_outcomes())
        evaluations.append(ev)
        timing.evaluation += time.perf_counter() - t0
        t0 = time.perf_counter()
        atomic_write_text(out_dir / EVALUATION_FILE, _csv(evaluations))
        if movement < config.movements:
            state = _snapshot(movement, setup, trace, evaluations, timing)
            save_state(checkpoint, {**state, "inputs": inputs})
        timing.io += time.perf_counter() - t0
        if progress is not None:
            progress(movement, config.movements, ev)

    if not evaluations or evaluations[-1].movement != movement:
        evaluate_now()
    while movement < config.movements:
        next_eval = min(config.movements, (movement // config.eval_every + 1) * config.eval_every)
        while movement < next_eval:
            t0 = time.perf_counter()
            proposal = learner.ask(min(config.batch, next_eval - movement))
            t1 = time.perf_counter()
            if not 1 <= len(proposal) <= next_eval - movement:
                raise RuntimeError(f"learner {learner.name} proposed {len(proposal)} movements")
            result = env.execute(proposal.actions, setup.env_rng)
            t2 = time.perf_counter()
            gamma = learner.tell(proposal, result)
            t3 = time.perf_counter()
            trace.append(movement, proposal, result.outcomes, result.status, gamma)
            timing.learner += (t1 - t0) + (t3 - t2)
            timing.environment += t2 - t1
            movement += len(proposal)
            if progress is not None:
                progress(movement, config.movements, None)
        evaluate_now()
    wall = time.perf_counter() - started
    t0 = time.perf_counter()
    arrays = trace.arrays()
    atomic_savez(out_dir / TRACE_FILE, arrays)
    timing.io += time.perf_counter() - t0
    final = evaluations[-1]
    result_record: dict[str, Any] = {
        "movements": config.movements,
        "final": final.row(),
        "budget": budget(arrays),
        "timing_s": vars(timing) | {"wall_this_session": wall},
        "inputs": inputs,
    }
    atomic_write_json(out_dir / RESULT_FILE, result_record)
    checkpoint.unlink(missing_ok=True)
    return result_record


def _snapshot(
    movement: int, setup: Setup, trace: Trace, evaluations: list[Evaluation], timing: Timing
) -> dict[str, Any]:
    return {
        "movement": movement,
        "learner": setup.learner.state(),
        "env_rng": rng_state(setup.env_rng),
        "eval_rng": rng_state(setup.eval_rng),
        "trace": trace.arrays(),
        "evaluations": [e.row() for e in evaluations],
        "timing": vars(timing),
    }


def _restore(
    state: dict[str, Any],
    setup: Setup,
    trace: Trace,
    evaluations: list[Evaluation],
    timing: Timing,
) -> int:
    setup.learner.load_state(state["learner"])
    set_rng_state(setup.env_rng, state["env_rng"])
    set_rng_state(setup.eval_rng, state["eval_rng"])
    trace.load(state["trace"])
    evaluations.extend(Evaluation(**row) for row in state["evaluations"])
    for k, v in state["timing"].items():
        setattr(timing, k, float(v))
    return int(state["movement"])


def _csv(evaluations: list[Evaluation]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(EVALUATION_COLUMNS), lineterminator="\n")
    writer.writeheader()
    for ev in evaluations:
        writer.writerow(
            {k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in ev.row().items()}
        )
    return buf.getvalue()


def _config_record(config: RunConfig, inputs: dict[str, Any]) -> dict[str, Any]:
    return {
        "config": config.to_dict(),
        "inputs": inputs,
        "versions": versions(),
        "git_revision": git_revision(),
    }


def _existing_record(out_dir: Path) -> dict[str, Any] | None:
    """The parsed ``config.json`` of ``out_dir`` (None if absent); ``ConfigError`` if damaged."""
    path = out_dir / CONFIG_FILE
    if not path.exists():
        return None
    try:
        record = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise ConfigError(f"out: {path} is not a valid sgim run config ({exc})") from None
    if not isinstance(record, dict) or not isinstance(record.get("config"), dict):
        raise ConfigError(f"out: {path} is not a valid sgim run config (no 'config' table)")
    return record


def _record_config(out_dir: Path, record: dict[str, Any]) -> RunConfig:
    try:
        return RunConfig.from_dict(record["config"])
    except ConfigError as exc:
        raise ConfigError(
            f"out: {out_dir / CONFIG_FILE} is not a valid sgim run config ({exc})"
        ) from None


def _check_same(prior: RunConfig, config: RunConfig) -> None:
    a, b = prior.to_dict(), config.to_dict()
    diff = [k for k in a if a[k] != b.get(k)]
    if diff:
        k = diff[0]
        raise ConfigError(f"{k}: the run being resumed has {a[k]!r}, the command asks for {b[k]!r}")


#: arrays of ``trace.npz`` with one row per movement
MOVEMENT_ARRAYS = ("actions", "outcomes", "goals", "competence", "strategy", "goal_mode", "status")


def complete_run_problem(out_dir: str | Path) -> str | None:
    """Why the run in ``out_dir`` is not complete and intact, or None if it is.

    Complete: ``result.json`` parses, and ``trace.npz`` is a readable npz whose per-movement
    arrays (``outcomes`` at least) have ``config.movements`` rows (headers only; cheap).
    """
    d = Path(out_dir)
    try:
        record = _existing_record(d)
        if record is None:
            return f"no {CONFIG_FILE}"
        movements = int(record["config"]["movements"])
    except (ConfigError, KeyError, TypeError, ValueError) as exc:
        return str(exc)
    try:
        json.loads((d / RESULT_FILE).read_text())
    except FileNotFoundError:
        return f"no {RESULT_FILE}"
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        return f"{d / RESULT_FILE} is damaged ({type(exc).__name__}: {exc})"
    if not (d / TRACE_FILE).is_file():
        return f"{d / TRACE_FILE} is missing"
    try:
        shapes = npz_shapes(d / TRACE_FILE)
    except ValueError as exc:
        return str(exc)
    if "outcomes" not in shapes:
        return f"{d / TRACE_FILE} is damaged (no 'outcomes' array)"
    for key in MOVEMENT_ARRAYS:
        shape = shapes.get(key)
        if shape is not None and (not shape or shape[0] != movements):
            return f"{d / TRACE_FILE} is damaged ({key!r} has shape {shape}, not {movements} rows)"
    return None


def load_run(out: str | Path) -> dict[str, Any]:
    """Config, evaluations and (if complete) result of a run directory.

    ``complete`` is None for an intact complete run, else why it is not (``complete_run_problem``).
    A damaged ``config.json``, ``evaluation.csv`` or ``result.json`` raises ``ValueError`` naming
    the file.
    """
    out_dir = Path(out)
    record = _existing_record(out_dir)
    if record is None:
        raise ValueError(f"{out_dir} is not an sgim run directory (no {CONFIG_FILE})")
    rows: list[dict[str, Any]] = []
    ev_path = out_dir / EVALUATION_FILE
    if ev_path.is_file():
        rows = _read_evaluations(ev_path)
    result_path = out_dir / RESULT_FILE
    result = None
    if result_path.is_file():
        try:
            result = json.loads(result_path.read_text())
        except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
            raise ValueError(f"{result_path} is damaged ({exc})") from None
        if not isinstance(result, dict):
            raise ValueError(f"{result_path} is damaged (not a JSON object)")
    problem = complete_run_problem(out_dir) if result is not None else "no result.json"
    return {"record": record, "evaluations": rows, "result": result, "problem": problem}


def _read_evaluations(path: Path) -> list[dict[str, float]]:
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            header = reader.fieldnames or []
            missing = [c for c in EVALUATION_COLUMNS if c not in header]
            if missing or len(set(header)) != len(header):
                raise ValueError(f"header {header} (expected {list(EVALUATION_COLUMNS)})")
            rows = []
            for r in reader:
                if None in r or any(v is None for v in r.values()):
                    raise ValueError(f"line {reader.line_num} has the wrong number of fields")
                rows.append({k: float(v) for k, v in r.items()})
            return rows
    except (OSError, UnicodeDecodeError, ValueError, csv.Error) as exc:
        raise ValueError(f"{path} is damaged ({exc})") from None


__all__ = ["RunConfig", "build", "load_run", "replace", "run"]
