"""One run: a learner, an environment and the benchmark, in a run directory (algorithms §6,
§8; the files are described in ``sgim.experiment.rundir``).

``run(config, out)`` validates everything, creates and locks the directory, then alternates
``learner.ask`` / ``env.execute`` / ``learner.tell`` and evaluates every ``eval_every``
movements, saving a checkpoint after each evaluation; ``run(..., resume=True)`` continues from it
and ends byte-identical to an uninterrupted run.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from threadpoolctl import threadpool_limits

from sgim.budget import budget
from sgim.config import ConfigError
from sgim.experiment.evaluation import Evaluation, evaluate
from sgim.experiment.inputs import check_inputs, check_same_config, run_inputs
from sgim.experiment.run_config import RunConfig, Setup, build
from sgim.experiment.rundir import (
    CHECKPOINT_FILE,
    CONFIG_FILE,
    EVALUATION_FILE,
    RESULT_FILE,
    RUN_LOCK_FILE,
    TRACE_FILE,
    complete_run_problem,
    config_record,
    evaluation_csv,
    make_run_dir,
    read_config_record,
    record_config,
    remove_if_empty,
)
from sgim.experiment.trace import Trace
from sgim.io import (
    LockHeld,
    atomic_savez,
    atomic_write_json,
    atomic_write_text,
    hold_lock,
    load_state,
    remove_temporaries,
    save_state,
    writable_dir_problem,
)
from sgim.learners.base import rng_state, set_rng_state

__all__ = ["ProgressCallback", "Timing", "run"]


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
    created = make_run_dir(out_dir)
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
            remove_if_empty(out_dir)
        raise


def _locked_run(
    setup: Setup,
    inputs: dict[str, Any],
    out_dir: Path,
    resume: bool,
    progress: ProgressCallback | None,
) -> dict[str, Any]:
    config = setup.config
    remove_temporaries(out_dir)  # left by a killed writer; nobody else writes here now
    record = read_config_record(out_dir)
    if record is None:
        foreign = [p.name for p in out_dir.iterdir() if p.name != RUN_LOCK_FILE]
        if foreign:
            raise ConfigError(
                f"out: {out_dir} exists and is not an sgim run directory (it holds {foreign[0]})"
            )
        atomic_write_json(out_dir / CONFIG_FILE, config_record(config, inputs))
    else:
        if not resume:
            raise ConfigError(
                f"out: {out_dir} already holds a run; pass --resume to continue it "
                "or choose another directory"
            )
        prior = record_config(out_dir, record)
        if "inputs" in record:
            check_inputs(record["inputs"], inputs, f"the run in {out_dir}")
        else:  # written by an sgim without input records
            check_same_config(prior, config)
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
        atomic_write_text(out_dir / EVALUATION_FILE, evaluation_csv(evaluations))
        if movement < config.movements:
            state = _snapshot(movement, setup, trace, evaluations, timing)
            # not deflated: a checkpoint lives until the next one, and deflating floats (which
            # hardly shrink) was most of the io time of long runs (4 s per checkpoint at 1M)
            save_state(checkpoint, {**state, "inputs": inputs}, compress=False)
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
    summary = getattr(learner, "summary", None)
    if callable(summary):
        result_record["learner"] = summary()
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
