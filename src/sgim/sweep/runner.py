"""Many runs over conditions x seeds on any ``concurrent.futures.Executor`` (algorithms §8).

A *sweep* is a :class:`Preset` (the protocol: environment, learners, task spaces, seeds, budget)
expanded into one :class:`RunSpec` per (condition, repetition), where a condition is a
``(learner, task space)`` pair named ``<learner>-<task space>``. Each run goes to its own
directory ``<out>/runs/<condition>/seed-<k>/`` through :func:`sgim.experiment.run` with
``resume=True``, so rerunning a sweep skips finished runs (``result.json`` present) and continues
interrupted ones from their last checkpoint, byte-identically.

Seeds (``SeedSequence.spawn``, never ad-hoc integers): the run ``k`` of condition ``c``
uses ``SeedSequence(root_seed, spawn_key=(crc32(c), k))``, which is the ``k``-th child of the
condition's child ``SeedSequence(root_seed, spawn_key=(crc32(c),))`` — what ``.spawn`` yields
for that spawn key. Keying by the condition's name instead of its position makes a run's seed
independent of which other conditions the sweep holds (``--learners random`` gives the same random
runs as the full sweep). The run's integer seed is ``generate_state(1, uint32)[0]`` of that
sequence and is recorded in its ``config.json``.

The work unit is :func:`run_one`, a top-level function of a JSON-able dict that returns a small
dict and never raises for a failing run: it pickles for process pools and ``dask.distributed``
alike, and one failing run does not stop the others. The sweep's state (every run's status,
error, timing; each session's wall time) is in ``<out>/sweep.json``, rewritten atomically after
each completed run.
"""

from __future__ import annotations

import contextlib
import json
import multiprocessing
import os
import re
import socket
import time
import traceback
import zlib
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from datetime import UTC, datetime
from functools import cached_property
from pathlib import Path
from typing import Any, Literal

import numpy as np

from sgim.config import ConfigError, build_dataclass, dataclass_to_dict
from sgim.experiment.loop import (
    CONFIG_FILE,
    RESULT_FILE,
    TRACE_FILE,
    RunConfig,
    complete_run_problem,
    load_run,
)
from sgim.io import LockHeld, atomic_write_json, hold_lock, load_arrays, writable_dir_problem
from sgim.learners.sagg_riac import PAPER_INVERSE, PAPER_LOW_LEVEL
from sgim.teaching.teachers import (  # teaching learners' teacher.period is the preset's demo_every
    ACTIVE_LEARNERS,
    TEACHING_LEARNERS,
)

#: the paper's four algorithms (algorithms §8) and the goal-random ablation, in figure order
ALL_LEARNERS: tuple[str, ...] = ("random", "goal-random", "sagg-riac", "sgim-d", "demos-only")
#: learners that generate goals and so take SAGG-RIAC's low-level parameters
GOAL_LEARNERS: frozenset[str] = frozenset({"goal-random", "sagg-riac", "sgim-d", "sgim-acts"})
TASK_SPACES: tuple[str, ...] = ("small", "large")

SWEEP_FILE = "sweep.json"
RUNS_DIR = "runs"
BENCHMARK_FILE = "benchmark.json"
TEACHING_FILE = "teaching.json"
LOCK_FILE = ".sweep.lock"

#: environment variables that cap the threads of BLAS/OpenMP libraries in worker processes
THREAD_ENV_VARS = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
    "BLIS_NUM_THREADS",
)

RunStatus = Literal["pending", "done", "skipped", "failed", "cancelled"]


def condition_name(learner: str, task_space: str) -> str:
    return f"{learner}-{task_space}"


def run_seed(root_seed: int, condition: str, k: int) -> int:
    """The integer seed of run ``k`` of ``condition`` (module docstring)."""
    key = zlib.crc32(condition.encode("utf-8"))
    ss = np.random.SeedSequence(root_seed, spawn_key=(key, k))
    return int(ss.generate_state(1, np.uint32)[0])


@dataclass(frozen=True)
class Preset:
    """The protocol of a sweep (algorithms §8), as data; load/override it with :meth:`from_dict`.

    ``learner_params`` maps a learner name to its hyperparameters; ``teacher`` (see
    ``sgim.teaching.teachers.TeacherParams``) goes to the learners that take demonstrations, with
    ``period = demo_every`` (the paper's ``P = 150``).
    """

    name: str = "custom"
    env: str = "fishing"
    env_params: dict[str, Any] = field(default_factory=dict)
    learners: tuple[str, ...] = ALL_LEARNERS
    task_spaces: tuple[Literal["small", "large"], ...] = ("small", "large")
    #: repetitions per condition
    seeds: int = 10
    movements: int = 5000
    eval_every: int = 250
    #: movements between demonstrations for teaching learners (paper: 150)
    demo_every: int = 150
    root_seed: int = 2011
    #: side multiplier of the large task space (algorithms §8 default 20)
    large_scale: float = 20.0
    learner_params: dict[str, Any] = field(default_factory=dict)
    teacher: dict[str, Any] = field(default_factory=dict)
    benchmark: str | None = None
    batch: int = 50
    #: conditions (``<learner>-<task space>``) of the grid to leave out, e.g. the large-space
    #: runs of the learners that ignore the task space (random, demos-only)
    skip: tuple[str, ...] = ()
    #: named variants usable in ``learners``: ``label -> {"learner": name, "teacher": {...},
    #: "learner_params": {...}}`` (e.g. SGIM-D with a specialist teacher); a variant's teacher
    #: replaces the preset's, its learner_params update the learner's
    variants: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name, value in (
            ("seeds", self.seeds),
            ("movements", self.movements),
            ("eval_every", self.eval_every),
            ("demo_every", self.demo_every),
        ):
            if value < 1:
                raise ConfigError(f"{name}: must be >= 1, got {value}")
        if self.root_seed < 0:
            raise ConfigError(f"root_seed: must be >= 0, got {self.root_seed}")
        if not self.learners:
            raise ConfigError("learners: need at least one learner")
        if len(set(self.learners)) != len(self.learners):
            raise ConfigError(f"learners: repeated names in {list(self.learners)}")
        if not self.task_spaces or len(set(self.task_spaces)) != len(self.task_spaces):
            raise ConfigError(f"task_spaces: need distinct values, got {list(self.task_spaces)}")
        if not self.large_scale > 0:
            raise ConfigError(f"large_scale: must be > 0, got {self.large_scale}")
        grid = {condition_name(lr, ts) for lr in self.learners for ts in self.task_spaces}
        unknown = [c for c in self.skip if c not in grid]
        if unknown:
            raise ConfigError(f"skip: {unknown[0]!r} is not a condition of {sorted(grid)}")
        if grid <= set(self.skip):
            raise ConfigError("skip: leaves no condition to run")
        period = self.teacher.get("period", self.demo_every)
        if period != self.demo_every:
            raise ConfigError(
                f"teacher.period: {period!r} contradicts demo_every = {self.demo_every}; "
                "set demo_every only"
            )
        for label, v in self.variants.items():
            if not isinstance(v, dict) or "learner" not in v:
                raise ConfigError(f"variants.{label}: expected a table with a 'learner' name")
            unknown_keys = set(v) - {"learner", "teacher", "learner_params"}
            if unknown_keys:
                raise ConfigError(f"variants.{label}: unknown key(s) {sorted(unknown_keys)}")
        for key, value in self.learner_params.items():
            if not isinstance(value, dict):
                raise ConfigError(
                    f"learner_params.{key}: expected a table of parameters for learner {key!r}, "
                    f"got {value!r}"
                )

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Preset:
        return build_dataclass(cls, dict(d))

    def to_dict(self) -> dict[str, Any]:
        return dict(dataclass_to_dict(self))

    def replace(self, **overrides: Any) -> Preset:
        """A copy with fields overridden (``None`` values are ignored), validated again."""
        d = self.to_dict()
        d.update({k: v for k, v in overrides.items() if v is not None})
        return Preset.from_dict(d)

    @property
    def conditions(self) -> list[tuple[str, str]]:
        """``(learner, task_space)`` pairs, learners outermost, less ``skip``."""
        return [
            (lr, ts)
            for lr in self.learners
            for ts in self.task_spaces
            if condition_name(lr, ts) not in self.skip
        ]

    def run_specs(self) -> list[RunSpec]:
        """Every run of the sweep, conditions outermost, repetitions innermost."""
        specs = []
        for learner, task_space in self.conditions:
            condition = condition_name(learner, task_space)
            for k in range(self.seeds):
                specs.append(
                    RunSpec(
                        condition=condition,
                        learner=learner,
                        task_space=task_space,
                        seed_index=k,
                        config=self.run_config(
                            learner, task_space, run_seed(self.root_seed, condition, k)
                        ),
                    )
                )
        return specs

    def run_config(self, label: str, task_space: str, seed: int) -> RunConfig:
        """The run of ``label`` (a learner or a variant's name) in ``task_space``."""
        variant = self.variants.get(label, {})
        learner = str(variant.get("learner", label))
        params = {**self.learner_params.get(learner, {}), **variant.get("learner_params", {})}
        teacher: dict[str, Any] = dict(variant.get("teacher", self.teacher))
        if learner in TEACHING_LEARNERS:
            teacher = {**teacher, "period": self.demo_every}
        elif learner not in ACTIVE_LEARNERS:
            teacher = {}
        return RunConfig.from_dict(
            {
                "env": self.env,
                "env_params": dict(self.env_params),
                "learner": learner,
                "learner_params": params,
                "teacher": teacher,
                "movements": self.movements,
                "eval_every": self.eval_every,
                "seed": seed,
                "task_space": task_space,
                "task_space_scale": self.large_scale if task_space == "large" else None,
                "benchmark": self.benchmark,
                "batch": self.batch,
            }
        )


#: ``paper``: the paper's protocol (algorithms §8). ``quick``: the same conditions, 4 seeds and 1250
#: movements, evaluated every 250 movements with a demonstration every 150 (9 of them), sized
#: to finish in under 10 minutes on 2 cores (docs/reproduce.md gives the measured time).
def as_written(preset: Preset) -> Preset:
    """``preset`` with the paper's §5.2 low level read literally for the goal learners
    (``sgim.learners.sagg_riac.PAPER_LOW_LEVEL``) and the paper's inverse model for the others,
    named ``<name>-as-written``."""
    params = {
        lr: dict(PAPER_LOW_LEVEL) if lr in GOAL_LEARNERS else {"inverse": dict(PAPER_INVERSE)}
        for lr in preset.learners
    }
    return preset.replace(name=f"{preset.name}-as-written", learner_params=params)


_PAPER = Preset(name="paper", seeds=10, movements=5000, eval_every=250, demo_every=150)
_QUICK = Preset(name="quick", seeds=4, movements=1250, eval_every=250, demo_every=150)
#: ``<name>-as-written``: the same protocol with the paper's low level (:func:`as_written`).
PRESETS: dict[str, Preset] = {
    p.name: p for base in (_PAPER, _QUICK) for p in (base, as_written(base))
}

#: ``teachers`` (docs/sgim_acts.md): the outcome space's first coordinate splits the teaching set
#: in two halves at its median (rounded): specialist A knows ``y0 <= split``, B (noisy, sd 0.1)
#: the rest, C shows outcomes only; one demonstration costs ``TEACHER_COST`` movements for all
TEACHER_SPLIT = {"rare": 0.33, "fishing": 0.05}
TEACHER_COST = 500.0
TEACHER_NOISE = 0.1


def teacher_set(split: float, cost: float = TEACHER_COST) -> dict[str, dict[str, Any]]:
    """Specialists A (``y0 <= split``), B (``y0 >= split``, noisy) and outcome-only C."""
    return {
        "A": {"region": [[[-1e9, -1e9], [split, 1e9]]], "cost": cost},
        "B": {"region": [[[split, -1e9], [1e9, 1e9]]], "noise_sd": TEACHER_NOISE, "cost": cost},
        "C": {"outcome_only": True, "cost": cost},
    }


def teachers_preset(env: str) -> Preset:
    """SAGG-RIAC, SGIM-D with the omniscient teacher and with A and B alone (SGIM-D cannot use
    outcome-only C), and SGIM-ACTS with {A, B, C} on ``env``."""
    ts = teacher_set(TEACHER_SPLIT[env])
    return Preset(
        name=f"teachers-{env}" if env != "rare" else "teachers",
        env=env,
        learners=("sagg-riac", "sgim-d", "sgim-d-A", "sgim-d-B", "sgim-acts"),
        seeds=10,
        movements=5000,
        eval_every=250,
        demo_every=150,
        variants={
            "sgim-d-A": {"learner": "sgim-d", "teacher": dict(ts["A"])},
            "sgim-d-B": {"learner": "sgim-d", "teacher": dict(ts["B"])},
            "sgim-acts": {"learner": "sgim-acts", "teacher": ts},
        },
    )


PRESETS["teachers"] = teachers_preset("rare")
PRESETS["teachers-fishing"] = teachers_preset("fishing")


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: where it goes and what it runs."""

    condition: str
    learner: str
    task_space: str
    seed_index: int
    config: RunConfig

    @property
    def key(self) -> str:
        return f"{self.condition}/seed-{self.seed_index}"

    @property
    def rel_dir(self) -> str:
        return f"{RUNS_DIR}/{self.condition}/seed-{self.seed_index}"

    def task(self, out: Path) -> dict[str, Any]:
        """The JSON-able argument of :func:`run_one`."""
        return {
            "key": self.key,
            "dir": str((out / self.rel_dir).resolve()),
            "config": self.config.to_dict(),
        }


# ----------------------------------------------------------------------------------------------
# the work unit


def pin_threads() -> None:
    """Cap BLAS/OpenMP threads to 1 in this process (process-pool initializer).

    Sets the usual environment variables (read by libraries loaded later and by subprocesses) and,
    if ``threadpoolctl`` is installed, limits the pools of libraries already loaded. The process
    pool also starts its workers with these variables set (``local_executor``), so that BLAS reads
    them when numpy is first imported.
    """
    for var in THREAD_ENV_VARS:
        os.environ[var] = "1"
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return
    threadpool_limits(1)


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


# ----------------------------------------------------------------------------------------------
# executors


@contextlib.contextmanager
def _thread_env() -> Iterator[None]:
    """Set ``THREAD_ENV_VARS`` to 1 (unless the user set them) while worker processes start."""
    saved = {v: os.environ.get(v) for v in THREAD_ENV_VARS}
    for var in THREAD_ENV_VARS:
        os.environ.setdefault(var, "1")
    try:
        yield
    finally:
        for var, value in saved.items():
            if value is None:
                os.environ.pop(var, None)
            else:
                os.environ[var] = value


def local_executor(workers: int | None = None) -> ProcessPoolExecutor:
    """A process pool of ``workers`` (default: CPU count) spawned processes, BLAS pinned to 1.

    ``spawn`` (not ``fork``) so that workers import numpy afresh, with the thread variables set,
    and inherit no threads or locks from the parent (rich's progress thread, dask's loop).
    """
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise ConfigError(f"workers: must be >= 1, got {n}")
    return ProcessPoolExecutor(
        max_workers=n, mp_context=multiprocessing.get_context("spawn"), initializer=pin_threads
    )


_SCHEDULER_ADDRESS = re.compile(
    r"(?:(?P<protocol>tcp|tls|ucx|ws|wss)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+)"
    r"(?::(?P<port>[0-9]{1,5}))?"
)


def check_scheduler_address(address: str) -> str:
    """``address`` if it is a dask scheduler address (``tcp://host:port``, ``tls://host:port``,
    ``host:port``), else ``ConfigError``."""
    m = _SCHEDULER_ADDRESS.fullmatch(address)
    if m is None or (m["port"] is not None and not 0 < int(m["port"]) < 65536):
        raise ConfigError(
            f"scheduler: expected an address like tcp://host:8786 or tls://host:8786, "
            f"got {address!r}"
        )
    return address


def tls_security(ca_file: str | None, cert: str | None, key: str | None) -> Any:
    """A ``distributed.Security`` requiring TLS with the given client files (all three or
    none; None: dask's configuration, ``distributed.comm.tls.*``, decides)."""
    given = [f for f in (ca_file, cert, key) if f is not None]
    if not given:
        return None
    if len(given) != 3:
        raise ConfigError("tls: give --tls-ca-file, --tls-cert and --tls-key together")
    for name, f in (("tls_ca_file", ca_file), ("tls_cert", cert), ("tls_key", key)):
        if not Path(str(f)).is_file():
            raise ConfigError(f"{name}: file not found: {f}")
    from distributed.security import Security

    return Security(
        tls_ca_file=ca_file, tls_client_cert=cert, tls_client_key=key, require_encryption=True
    )


@contextlib.contextmanager
def dask_executor(
    scheduler: str | None = None,
    *,
    local_cluster: bool = False,
    workers: int | None = None,
    security: Any = None,
) -> Iterator[tuple[Executor, str]]:
    """A ``dask.distributed`` executor: on the cluster at ``scheduler`` (``tcp://host:port`` or
    ``tls://host:port`` with ``security``, a ``distributed.Security``), or on a ``LocalCluster``
    of ``workers`` single-threaded worker processes (``local_cluster``).

    Workers must import the same ``sgim`` and see the sweep's output directory (a shared file
    system on a cluster). Dask's nannies start workers with ``OMP_NUM_THREADS=1`` and friends;
    :func:`pin_threads` is also run on every worker. Closes what it opened.
    """
    if (scheduler is None) == (not local_cluster):
        raise ConfigError("scheduler: give either a scheduler address or local_cluster, not both")
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ConfigError(
            "scheduler: dask.distributed is not installed (pip install 'sgim[dask]')"
        ) from None
    with contextlib.ExitStack() as stack:
        if local_cluster:
            n = workers if workers is not None else (os.cpu_count() or 1)
            if n < 1:
                raise ConfigError(f"workers: must be >= 1, got {n}")
            cluster = stack.enter_context(
                LocalCluster(
                    n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None
                )
            )
            client = stack.enter_context(Client(cluster))
            label = f"dask LocalCluster ({n} workers)"
        else:
            assert scheduler is not None
            check_scheduler_address(scheduler)
            if scheduler.startswith("tls://") and security is None:
                from distributed.security import Security

                if Security().get_connection_args("client").get("ssl_context") is None:
                    raise ConfigError(
                        f"scheduler: {scheduler} needs TLS certificates: give --tls-ca-file, "
                        "--tls-cert and --tls-key, or dask's distributed.comm.tls settings"
                    )
            try:
                client = stack.enter_context(Client(scheduler, timeout="30s", security=security))
            except (OSError, ValueError, TypeError) as exc:  # TimeoutError is an OSError
                raise ConfigError(f"scheduler: cannot reach {scheduler}: {exc}") from None
            label = f"dask {scheduler}"
        client.run(pin_threads)
        yield client.get_executor(pure=False), label


# ----------------------------------------------------------------------------------------------
# the sweep


@dataclass
class RunState:
    """What the sweep knows of one run (a row of ``sweep.json``)."""

    key: str
    condition: str
    learner: str
    task_space: str
    seed_index: int
    seed: int
    dir: str
    status: RunStatus = "pending"
    error: str | None = None
    traceback: str | None = None
    wall_s: float | None = None
    final: dict[str, Any] | None = None
    timing_s: dict[str, float] | None = None
    host: str | None = None
    attempts: int = 0

    def to_dict(self) -> dict[str, Any]:
        return dict(vars(self))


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
        states = [_initial_state(out_dir, s, prior_runs.get(s.key)) for s in specs]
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
            _thread_env() if own_executor else contextlib.nullcontext()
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
                _stop_pool(pool)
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
    from sgim.experiment.loop import build

    seen: set[str] = set()
    for spec in specs:
        if spec.condition in seen:
            continue
        seen.add(spec.condition)
        try:
            build(spec.config)
        except ConfigError as exc:
            raise ConfigError(f"{exc} (condition {spec.condition})") from None


def _stop_pool(pool: Executor) -> None:
    """Cancel what has not started and end the pool's workers now (their runs resume later)."""
    procs = dict(getattr(pool, "_processes", None) or {})  # ProcessPoolExecutor's workers
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs.values():
        if proc.is_alive():
            proc.terminate()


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


def _initial_state(out_dir: Path, spec: RunSpec, prior: dict[str, Any] | None) -> RunState:
    """A run's state at the start of a session: ``skipped`` if complete; attempts carried over."""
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
        res = json.loads((run_dir / RESULT_FILE).read_text())
        st.status = "skipped"
        st.final = res.get("final")
        st.timing_s = res.get("timing_s")
        st.wall_s = (prior or {}).get("wall_s")
        st.host = (prior or {}).get("host")
    return st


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


# ----------------------------------------------------------------------------------------------
# reading a sweep back


@dataclass
class RunRecord:
    """A run directory of a sweep, as saved: config, evaluations, result, trace (lazily)."""

    condition: str
    seed_index: int
    path: Path
    record: dict[str, Any]
    evaluations: dict[str, np.ndarray]
    result: dict[str, Any] | None

    @property
    def config(self) -> dict[str, Any]:
        cfg: dict[str, Any] = self.record["config"]
        return cfg

    @property
    def learner(self) -> str:
        return str(self.config["learner"])

    @property
    def label(self) -> str:
        """The condition's learner label: the learner, or a preset variant's name."""
        suffix = f"-{self.task_space}"
        c = self.condition
        return c[: -len(suffix)] if c.endswith(suffix) else self.learner

    @property
    def task_space(self) -> str:
        return str(self.config["task_space"])

    @property
    def seed(self) -> int:
        return int(self.config["seed"])

    #: why the run is not complete and intact (``complete_run_problem``), None if it is
    problem: str | None = None

    @property
    def complete(self) -> bool:
        return self.result is not None and self.problem is None

    @cached_property
    def trace(self) -> dict[str, np.ndarray]:
        """The arrays of ``trace.npz`` (complete runs); ``ConfigError`` naming a damaged one."""
        try:
            return load_arrays(self.path / TRACE_FILE)
        except ValueError as exc:
            raise ConfigError(f"run {self.path}: {exc}; rerun the sweep to repair it") from None

    @property
    def final_error(self) -> float:
        return float(self.evaluations["mean_error"][-1])

    @property
    def final_coverage(self) -> float:
        return float(self.evaluations["coverage"][-1])


def load_runs(out: str | Path, *, complete_only: bool = True) -> list[RunRecord]:
    """Every run under ``out/runs/<condition>/seed-<k>/``, sorted by condition then seed."""
    root = Path(out) / RUNS_DIR
    records = []
    for cfg_path in sorted(root.glob(f"*/seed-*/{CONFIG_FILE}")):
        run_dir = cfg_path.parent
        try:
            k = int(run_dir.name.removeprefix("seed-"))
        except ValueError:
            continue
        try:
            data = load_run(run_dir)
            RunConfig.from_dict(data["record"]["config"])
        except (ValueError, ConfigError) as exc:
            raise ConfigError(f"run {run_dir}: {exc}") from None
        rows = data["evaluations"]
        cols = {c: np.array([r[c] for r in rows], dtype=float) for c in (rows[0] if rows else {})}
        rec = RunRecord(
            run_dir.parent.name,
            k,
            run_dir,
            data["record"],
            cols,
            data["result"],
            data["problem"],
        )
        if rec.complete or not complete_only:
            records.append(rec)
    records.sort(key=lambda r: (r.condition, r.seed_index))
    return records


def group_runs(runs: Sequence[RunRecord]) -> dict[tuple[str, str], list[RunRecord]]:
    """Runs by ``(label, task_space)`` (the label is the learner unless a preset variant)."""
    groups: dict[tuple[str, str], list[RunRecord]] = {}
    for r in runs:
        groups.setdefault((r.label, r.task_space), []).append(r)
    return groups


def read_sweep_file(out: str | Path) -> dict[str, Any] | None:
    path = Path(out) / SWEEP_FILE
    if not path.is_file():
        return None
    try:
        record = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise ConfigError(f"results: {path} is damaged ({exc})") from None
    if not isinstance(record, dict) or not isinstance(record.get("runs", {}), dict):
        raise ConfigError(f"results: {path} is damaged (not an sgim sweep file)")
    fields = ("condition", "learner", "task_space", "seed_index", "seed", "status")
    for key, st in (record.get("runs") or {}).items():
        if not isinstance(st, dict) or any(f not in st for f in fields):
            raise ConfigError(f"results: {path} is damaged (run {key!r} lacks {fields})")
    return dict(record)


__all__ = [
    "ALL_LEARNERS",
    "PRESETS",
    "Preset",
    "as_written",
    "RunRecord",
    "RunSpec",
    "RunState",
    "SweepResult",
    "group_runs",
    "dask_executor",
    "load_runs",
    "local_executor",
    "pin_threads",
    "read_sweep_file",
    "run_one",
    "run_seed",
    "run_sweep",
]
