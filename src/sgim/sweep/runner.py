"""Many runs over conditions x seeds on any ``concurrent.futures.Executor`` (algorithms §8).

A *sweep* is a :class:`~sgim.sweep.preset.Preset` (the protocol: environment, learners, task
spaces, seeds, budget) expanded into one ``RunSpec`` per (condition, repetition). Each run goes to
its own directory ``<out>/runs/<condition>/seed-<k>/`` through :func:`sgim.experiment.run` with
``resume=True``, so rerunning a sweep skips finished runs (``result.json`` present) and continues
interrupted ones from their last checkpoint, byte-identically. Seeds: ``sgim.sweep.preset``.

The work unit is :func:`run_one`, a top-level function of a JSON-able dict that returns a small
dict and never raises for a failing run: it pickles for process pools and ``dask.distributed``
alike, and one failing run does not stop the others. The sweep's state (every run's status,
error, timing; each session's wall time) is in ``<out>/sweep.json``, rewritten atomically after
each completed run.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import time
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, Future, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from sgim.config import ConfigError
from sgim.envs import Environment, make_env
from sgim.experiment.inputs import check_inputs, run_inputs
from sgim.experiment.run_config import RunConfig, build
from sgim.experiment.rundir import RESULT_FILE, complete_run_problem, read_config_record
from sgim.io import LockHeld, atomic_write_json, hold_lock, writable_dir_problem
from sgim.sweep.executors import local_executor, stop_pool, thread_env
from sgim.sweep.preset import Preset, RunSpec
from sgim.sweep.records import (
    BENCHMARK_FILE,
    LOCK_FILE,
    SWEEP_FILE,
    TEACHING_FILE,
    RunState,
    RunStatus,
)
from sgim.teaching.factory import TEACHING_LEARNERS


def run_one(task: Mapping[str, Any]) -> dict[str, Any]:
    """Run one sweep task (``RunSpec.task``); returns a small JSON-able dict, never raises.

    ``status`` is ``done`` (the run is complete, possibly from an earlier session) or ``failed``
    with ``error`` (one line) and ``traceback``.
    """
    from sgim.experiment.loop import run

    t0 = time.perf_counter()
    out: dict[str, Any] = {
        "key": task.get("key"),
        "host": socket.gethostname(),
        "pid": os.getpid(),
    }
    try:
        config = RunConfig.from_dict(task["config"])
        result = run(config, task["dir"], resume=True)
    except Exception as exc:  # noqa: BLE001 - a failing run is reported, never propagated
        out.update(
            status="failed",
            error=f"{type(exc).__name__}: {exc}",
            traceback=traceback.format_exc(limit=20)[-4000:],
            wall_s=time.perf_counter() - t0,
        )
        return out
    out.update(
        status="done",
        error=None,
        final=result.get("final"),
        timing_s=result.get("timing_s"),
        wall_s=time.perf_counter() - t0,
    )
    return out


@dataclass
class SweepResult:
    """The outcome of :func:`run_sweep`: one :class:`RunState` per run and the session's time."""

    out: Path
    runs: list[RunState]
    wall_s: float

    def count(self, status: RunStatus) -> int:
        return sum(r.status == status for r in self.runs)

    @property
    def failed(self) -> list[RunState]:
        return [r for r in self.runs if r.status == "failed"]

    @property
    def ok(self) -> bool:
        return all(r.status in ("done", "skipped") for r in self.runs)


#: ``(event, state, result)``: ``event`` is ``start`` (once, state None), ``skipped``, ``done``
#: or ``failed`` for a run
EventCallback = Callable[[str, RunState | None, "SweepResult"], None]


def run_sweep(
    preset: Preset,
    out: str | Path,
    executor: Executor | None = None,
    *,
    workers: int | None = None,
    executor_label: str | None = None,
    on_event: EventCallback | None = None,
) -> SweepResult:
    """Run every run of ``preset`` into ``out`` on ``executor`` (default: :func:`local_executor`).

    Finished runs are skipped, interrupted ones resumed, failing ones recorded in
    ``out/sweep.json`` without stopping the others. A sweep directory holds one protocol: more
    seeds or conditions extend it (``GRID_FIELDS``), any other change raises ``ConfigError``.
    """
    out_dir = Path(out).resolve()
    problem = writable_dir_problem(out_dir)
    if problem is not None:
        raise ConfigError(f"out: {problem}")
    specs = preset.run_specs()
    validate_runs(specs)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"out: cannot create {out_dir} ({exc.strerror or exc})") from None
    with _lock(out_dir):
        record = _open_record(out_dir, preset)
        prior_runs = record.get("runs") or {}
        envs: dict[str, Environment] = {}
        states = [_initial_state(out_dir, s, prior_runs.get(s.key), envs) for s in specs]
        result = SweepResult(out_dir, states, 0.0)
        own_executor = executor is None
        label = executor_label or (
            f"process pool ({workers or os.cpu_count()} workers)"
            if own_executor
            else type(executor).__name__
        )
        session: dict[str, Any] = {
            "started": _now(),
            "executor": label,
            "finished": None,
            "wall_s": None,
        }
        record["sessions"].append(session)
        started = time.perf_counter()

        def save() -> None:
            result.wall_s = time.perf_counter() - started
            session["wall_s"] = result.wall_s
            session["counts"] = {s: result.count(s) for s in ("done", "skipped", "failed")}
            record["runs"] = {r.key: r.to_dict() for r in states}
            atomic_write_json(out_dir / SWEEP_FILE, record)

        _save_sets(out_dir, preset)
        save()
        if on_event is not None:
            on_event("start", None, result)
        todo = [(st, sp) for st, sp in zip(states, specs, strict=True) if st.status != "skipped"]
        for st in states:
            if st.status == "skipped" and on_event is not None:
                on_event("skipped", st, result)
        ctx: contextlib.AbstractContextManager[Any] = (
            thread_env() if own_executor else contextlib.nullcontext()
        )
        pool = local_executor(workers) if own_executor else executor
        assert pool is not None
        futures: dict[Future[dict[str, Any]], RunState] = {}
        try:
            with ctx:
                for st, sp in todo:
                    st.attempts += 1
                    futures[pool.submit(run_one, sp.task(out_dir))] = st
            for fut in as_completed(futures):
                st = futures[fut]
                _absorb(st, fut)
                save()
                if on_event is not None:
                    on_event(st.status, st, result)
        except BaseException:
            for st in states:
                if st.status == "pending":
                    st.status = "cancelled"
            if own_executor:
                stop_pool(pool)
            else:  # not ours to shut down; do not leave its workers busy with our runs
                for fut in futures:
                    fut.cancel()
            session["finished"] = _now()
            save()
            raise
        if own_executor:
            pool.shutdown(wait=True)
        session["finished"] = _now()
        save()
    return result


def validate_runs(specs: Sequence[RunSpec]) -> None:
    """Build the first run of every condition (``sgim.experiment.build``): names, parameters
    and files are checked before anything is written or submitted (``ConfigError``)."""
    from sgim.experiment.run_config import build

    seen: set[str] = set()
    for spec in specs:
        if spec.condition in seen:
            continue
        seen.add(spec.condition)
        try:
            build(spec.config)
        except ConfigError as exc:
            raise ConfigError(f"{exc} (condition {spec.condition})") from None


def _absorb(st: RunState, fut: Future[dict[str, Any]]) -> None:
    try:
        res = fut.result()
    except BrokenProcessPool as exc:
        res = {"status": "failed", "error": f"worker process died ({exc}); rerun to resume"}
    except Exception as exc:  # noqa: BLE001 - e.g. a dask KilledWorker
        res = {
            "status": "failed",
            "error": f"{type(exc).__name__}: {exc}",
            "traceback": traceback.format_exc(limit=20)[-4000:],
        }
    st.status = res["status"]
    st.error = res.get("error")
    st.traceback = res.get("traceback")
    st.wall_s = res.get("wall_s")
    st.final = res.get("final")
    st.timing_s = res.get("timing_s")
    st.host = res.get("host")


def _initial_state(
    out_dir: Path, spec: RunSpec, prior: dict[str, Any] | None, envs: dict[str, Environment]
) -> RunState:
    """A run's state at the start of a session: ``skipped`` if complete (and made with the
    inputs this sgim would run it with: ``_check_complete_run``); attempts carried over."""
    st = RunState(
        key=spec.key,
        condition=spec.condition,
        learner=spec.learner,
        task_space=spec.task_space,
        seed_index=spec.seed_index,
        seed=spec.config.seed,
        dir=spec.rel_dir,
        attempts=int((prior or {}).get("attempts", 0)),
    )
    run_dir = out_dir / spec.rel_dir
    if (run_dir / RESULT_FILE).is_file() and complete_run_problem(run_dir) is None:
        _check_complete_run(run_dir, spec, envs)
        res = json.loads((run_dir / RESULT_FILE).read_text())
        st.status = "skipped"
        st.final = res.get("final")
        st.timing_s = res.get("timing_s")
        st.wall_s = (prior or {}).get("wall_s")
        st.host = (prior or {}).get("host")
    return st


def _check_complete_run(run_dir: Path, spec: RunSpec, envs: dict[str, Environment]) -> None:
    """Refuse a complete run whose recorded inputs (every resolved parameter, file hashes, the
    sgim version: ``sgim.experiment.inputs``) differ from what this sgim would run for ``spec``
    (e.g. a default changed since), naming the run and the input: skipping it would report old
    results as this sgim's. ``envs`` caches one environment per (name, parameters)."""
    record = read_config_record(run_dir)
    if record is None or "inputs" not in record:  # an sgim without input records: as before
        return
    config = spec.config
    key = json.dumps([config.env, config.env_params], sort_keys=True)
    if key not in envs:
        envs[key] = make_env(config.env, **config.env_params)
    try:
        check_inputs(record["inputs"], run_inputs(build(config, envs[key])), str(run_dir))
    except ConfigError as exc:
        raise ConfigError(
            f"{exc}: the complete run {spec.key} was made with other inputs than this sgim "
            "would use; rerun into a new --out (or delete that run)"
        ) from None


#: preset fields that only choose which runs a sweep holds: changing them extends (or narrows)
#: a sweep without invalidating its runs, since a run's seed depends on its condition and index
GRID_FIELDS = frozenset({"name", "seeds", "learners", "task_spaces", "skip"})


def _open_record(out_dir: Path, preset: Preset) -> dict[str, Any]:
    """``sweep.json`` of ``out_dir`` (new if absent); refuses a preset whose runs would differ."""
    path = out_dir / SWEEP_FILE
    if not path.is_file():
        return {"preset": preset.to_dict(), "sessions": [], "runs": {}}
    try:
        record: dict[str, Any] = json.loads(path.read_text())
        prior = Preset.from_dict(record["preset"]).to_dict()
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError, ConfigError) as exc:
        raise ConfigError(f"out: {path} is not a valid sgim sweep file ({exc})") from None
    asked = preset.to_dict()
    diff = [k for k in asked if k not in GRID_FIELDS and prior.get(k) != asked[k]]
    if diff:
        k = diff[0]
        raise ConfigError(
            f"{k}: the sweep in {out_dir} has {prior.get(k)!r}, the command asks for "
            f"{asked[k]!r}; choose another --out (or delete the old results)"
        )
    record["preset"] = asked
    record.setdefault("sessions", [])
    return record


def _save_sets(out_dir: Path, preset: Preset) -> None:
    """Keep the benchmark set the runs are evaluated on, and the teaching set of the scripted
    teacher, next to the runs (the report reads them; it never needs the environment)."""
    from sgim.envs import make_env
    from sgim.sets.data import BenchmarkSet, TeachingSet, default_benchmark, default_teaching

    try:
        env = make_env(preset.env, **preset.env_params)
        if not (out_dir / BENCHMARK_FILE).is_file():
            if preset.benchmark is not None:
                benchmark = BenchmarkSet.load(preset.benchmark)
            else:
                benchmark = default_benchmark(env)
            benchmark.save(out_dir / BENCHMARK_FILE)
        teaching_used = set(preset.learners) & set(TEACHING_LEARNERS)
        if teaching_used and preset.teacher.get("kind", "scripted") == "scripted":
            if not (out_dir / TEACHING_FILE).is_file():
                path = preset.teacher.get("teaching_set")
                teaching = TeachingSet.load(path) if path else default_teaching(env)
                teaching.save(out_dir / TEACHING_FILE)
    except Exception:  # noqa: BLE001 - the runs report the same error, one by one
        return


@contextlib.contextmanager
def _lock(out_dir: Path) -> Iterator[None]:
    """One sweep at a time per directory (a second one would write the same runs).

    An exclusive ``flock`` (``sgim.io.hold_lock``): released by the kernel when its holder dies,
    so a lock is never stale and can never be held twice.
    """
    path = out_dir / LOCK_FILE
    try:
        with hold_lock(path, "another sweep"):
            yield
    except LockHeld as exc:
        raise ConfigError(
            f"out: {out_dir} is in use by another sweep ({exc}); wait for it to finish"
        ) from None
    except PermissionError as exc:
        raise ConfigError(f"out: cannot write in {out_dir} ({exc.strerror or exc})") from None


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


__all__ = ["SweepResult", "run_one", "run_sweep", "validate_runs"]
