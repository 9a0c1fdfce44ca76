"""One run: a learner, an environment, the benchmark, on disk (SPEC §6, §8).

The run directory holds

- ``config.json``: the resolved configuration, seed, package versions and git revision;
- ``evaluation.csv``: one row per evaluation (every ``eval_every`` movements, and at 0);
- ``trace.npz``: per movement the action, outcome, goal, competence, strategy, goal mode and
  status, plus the demonstrations received (movement, action or NaN for an outcome-only
  teacher, outcome, source, teacher index and requested goal or NaN; written at the end);
- ``checkpoint.npz``: the whole state after the last evaluation; ``run(..., resume=True)``
  continues from it and ends byte-identical to an uninterrupted run;
- ``result.json``: written last; its presence marks the run complete.

Randomness: ``SeedSequence(seed).spawn(4)`` gives the learner's, the environment's, the
evaluation's and the teacher's generators, so evaluating never changes the run.
"""

from __future__ import annotations

import csv
import io
import json
import time
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np
from threadpoolctl import threadpool_limits

from sgim.config import ConfigError, build_dataclass, dataclass_to_dict
from sgim.envs import Environment, Status, make_env
from sgim.evaluation import EVALUATION_COLUMNS, Evaluation, evaluate
from sgim.io import atomic_savez, atomic_write_json, atomic_write_text, load_state, save_state
from sgim.learners import LearnerContext, make_learner
from sgim.learners.base import Learner, Proposal, rng_state, set_rng_state
from sgim.provenance import git_revision, versions
from sgim.sets import BenchmarkSet, default_benchmark
from sgim.spaces import Box, FloatArray

CONFIG_FILE = "config.json"
EVALUATION_FILE = "evaluation.csv"
TRACE_FILE = "trace.npz"
CHECKPOINT_FILE = "checkpoint.npz"
RESULT_FILE = "result.json"

#: default side multipliers of the task space around the outcome box (SPEC §8)
TASK_SPACE_SCALES = {"small": 1.0, "large": 20.0}


@dataclass(frozen=True)
class RunConfig:
    """Everything that determines a run."""

    env: str = "arm"
    env_params: dict[str, Any] = field(default_factory=dict)
    learner: str = "sagg-riac"
    learner_params: dict[str, Any] = field(default_factory=dict)
    #: teacher options for learners that take demonstrations (see ``sgim.teachers``)
    teacher: dict[str, Any] = field(default_factory=dict)
    movements: int = 5000
    eval_every: int = 250
    seed: int = 0
    #: ``small``: the environment's outcome box; ``large``: each side x20 (SPEC §8)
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
        if self.task_space_scale is not None and not self.task_space_scale > 0:
            raise ConfigError(f"task_space_scale: must be > 0, got {self.task_space_scale}")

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
    if config.benchmark is not None:
        try:
            benchmark = BenchmarkSet.load(config.benchmark)
        except FileNotFoundError:
            raise ConfigError(f"benchmark: file not found: {config.benchmark}") from None
        except (ValueError, json.JSONDecodeError) as exc:
            raise ConfigError(f"benchmark: {config.benchmark}: {exc}") from None
        if benchmark.goals.shape[1] != env.outcome_space.dim:
            raise ConfigError(
                f"benchmark: goals have {benchmark.goals.shape[1]} dimensions, "
                f"the environment's outcomes {env.outcome_space.dim}"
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


def _make_teacher(config: RunConfig, env: Environment, rng: np.random.Generator) -> Any:
    """The teacher of learners that take demonstrations (``sgim.teachers``), the named teachers
    of an active learner, else None."""
    from sgim.teachers import ACTIVE_LEARNERS, make_teacher, make_teachers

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
        empty = self.empty()
        return {
            k: np.concatenate([empty[k], *v]).astype(empty[k].dtype) for k, v in self.parts.items()
        }

    def own_outcomes(self) -> FloatArray:
        """Outcomes of the movements whose status is OK (demonstrations are not movements)."""
        if not self.parts["outcomes"]:
            return np.zeros((0, self.n_y))
        outcomes = np.concatenate(self.parts["outcomes"])
        status = np.concatenate(self.parts["status"])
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
    """Run ``config`` into directory ``out``; returns the content of ``result.json``."""
    out_dir = Path(out)
    setup = build(config)  # validates everything before any file is written
    prior = _existing_config(out_dir)
    if prior is not None:
        if not resume:
            raise ConfigError(
                f"out: {out_dir} already holds a run; pass --resume to continue it "
                "or choose another directory"
            )
        _check_same(prior, config)
        done = out_dir / RESULT_FILE
        if done.is_file():
            result: dict[str, Any] = json.loads(done.read_text())
            return result
    elif out_dir.exists() and not out_dir.is_dir():
        raise ConfigError(f"out: {out_dir} is a file, not a directory")
    elif out_dir.exists() and any(out_dir.iterdir()):
        raise ConfigError(f"out: {out_dir} exists and is not an sgim run directory")
    out_dir.mkdir(parents=True, exist_ok=True)
    if prior is None:
        atomic_write_json(out_dir / CONFIG_FILE, _config_record(config))
    # one BLAS thread: the memory's scans are bandwidth-bound, and extra threads only contend
    # (tens of times slower on a loaded 2-core machine, docs/inverse_model.md)
    with threadpool_limits(limits=1, user_api="blas"):
        return _loop(setup, out_dir, progress)


def _loop(setup: Setup, out_dir: Path, progress: ProgressCallback | None) -> dict[str, Any]:
    config, env, learner = setup.config, setup.env, setup.learner
    trace = Trace(env.motor_space.dim, env.outcome_space.dim)
    evaluations: list[Evaluation] = []
    timing = Timing()
    movement = 0
    checkpoint = out_dir / CHECKPOINT_FILE
    if checkpoint.is_file():
        try:
            snapshot = load_state(checkpoint)
        except (OSError, ValueError, KeyError, zipfile.BadZipFile) as exc:
            raise ConfigError(
                f"checkpoint: {checkpoint} is unreadable ({exc}); delete it to restart the run"
            ) from None
        movement = _restore(snapshot, setup, trace, evaluations, timing)
    started = time.perf_counter()

    def evaluate_now() -> None:
        t0 = time.perf_counter()
        ev = evaluate(learner, env, setup.benchmark, setup.eval_rng, movement, trace.own_outcomes())
        evaluations.append(ev)
        timing.evaluation += time.perf_counter() - t0
        t0 = time.perf_counter()
        atomic_write_text(out_dir / EVALUATION_FILE, _csv(evaluations))
        if movement < config.movements:
            save_state(checkpoint, _snapshot(movement, setup, trace, evaluations, timing))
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
    atomic_savez(out_dir / TRACE_FILE, trace.arrays())
    timing.io += time.perf_counter() - t0
    final = evaluations[-1]
    result_record: dict[str, Any] = {
        "movements": config.movements,
        "final": final.row(),
        "timing_s": vars(timing) | {"wall_this_session": wall},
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


def _config_record(config: RunConfig) -> dict[str, Any]:
    return {"config": config.to_dict(), "versions": versions(), "git_revision": git_revision()}


def _existing_config(out_dir: Path) -> RunConfig | None:
    path = out_dir / CONFIG_FILE
    if not path.is_file():
        return None
    try:
        return RunConfig.from_dict(json.loads(path.read_text())["config"])
    except (json.JSONDecodeError, UnicodeDecodeError, OSError, KeyError, ConfigError) as exc:
        raise ConfigError(f"out: {path} is not a valid sgim run config ({exc})") from None


def _check_same(prior: RunConfig, config: RunConfig) -> None:
    a, b = prior.to_dict(), config.to_dict()
    diff = [k for k in a if a[k] != b.get(k)]
    if diff:
        k = diff[0]
        raise ConfigError(f"{k}: the run being resumed has {a[k]!r}, the command asks for {b[k]!r}")


def load_run(out: str | Path) -> dict[str, Any]:
    """Config, evaluations and (if complete) result of a run directory."""
    out_dir = Path(out)
    record = json.loads((out_dir / CONFIG_FILE).read_text())
    rows: list[dict[str, Any]] = []
    ev_path = out_dir / EVALUATION_FILE
    if ev_path.is_file():
        with ev_path.open() as fh:
            rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(fh)]
    result_path = out_dir / RESULT_FILE
    result = json.loads(result_path.read_text()) if result_path.is_file() else None
    return {"record": record, "evaluations": rows, "result": result}


__all__ = ["RunConfig", "build", "load_run", "replace", "run"]
