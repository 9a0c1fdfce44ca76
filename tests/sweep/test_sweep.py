"""Sweeps: seeds, presets, executors (process pool and dask give the same bytes), resume after a
kill, failing runs isolated and reported, the CLI."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import zlib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from sgim.config import ConfigError
from sgim.sweep import PRESETS, Preset, load_runs, run_one, run_seed, run_sweep
from sgim.sweep.records import LOCK_FILE, SWEEP_FILE
from sgim.types import RANDOM, SGIM_D

#: a sweep of 6 runs on the arm, a few seconds in all
TINY = Preset(
    name="tiny",
    env="arm3",
    learners=("random", "sagg-riac", "sgim-d"),
    seeds=1,
    movements=1500,
    eval_every=250,
    demo_every=100,
)
RUN_FILES = ("config.json", "evaluation.csv", "trace.npz")


def _files(out: Path) -> dict[str, bytes]:
    """Bytes of every run's deterministic files, by path relative to the sweep directory."""
    found = {}
    for name in RUN_FILES:
        for p in sorted((out / "runs").glob(f"*/seed-*/{name}")):
            found[str(p.relative_to(out))] = p.read_bytes()
    return found


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """TINY through the default local process pool, uninterrupted."""
    out = tmp_path_factory.mktemp("reference")
    result = run_sweep(TINY, out, workers=2)
    assert result.ok and result.count("done") == 6
    return out


# ----------------------------------------------------------------------------------------------
# seeds and presets


def test_run_seed_is_the_spawned_child_and_recorded(reference: Path) -> None:
    root = 2011
    key = zlib.crc32(b"sagg-riac-small")
    child = np.random.SeedSequence(root, spawn_key=(key,)).spawn(3)[2]
    assert run_seed(root, "sagg-riac-small", 2) == int(child.generate_state(1, np.uint32)[0])
    seeds = {
        run_seed(root, f"{lr}-{ts}", k) for lr in ("a", "b") for ts in ("x", "y") for k in range(5)
    }
    assert len(seeds) == 20  # distinct per (condition, repetition)
    assert run_seed(root + 1, "sagg-riac-small", 2) != run_seed(root, "sagg-riac-small", 2)
    record = json.loads((reference / "runs/sagg-riac-small/seed-0/config.json").read_text())
    assert record["config"]["seed"] == run_seed(2011, "sagg-riac-small", 0)


def test_seeds_do_not_depend_on_the_other_conditions() -> None:
    full = {s.key: s.config.seed for s in TINY.run_specs()}
    part = {s.key: s.config.seed for s in TINY.replace(learners=["sagg-riac"]).run_specs()}
    assert part and all(full[k] == v for k, v in part.items())


def test_run_specs_layout_and_teacher_period() -> None:
    specs = TINY.replace(seeds=2).run_specs()
    assert [s.key for s in specs][:4] == [
        "random-small/seed-0",
        "random-small/seed-1",
        "random-large/seed-0",
        "random-large/seed-1",
    ]
    assert len(specs) == 12
    by = {s.key: s.config for s in specs}
    assert by["sgim-d-small/seed-0"].teacher == {"period": 100}
    assert by["sagg-riac-small/seed-0"].teacher == {}
    assert by["sagg-riac-large/seed-0"].scale == 20.0
    assert by["sagg-riac-small/seed-0"].scale == 1.0


def test_skip_leaves_conditions_out() -> None:
    p = TINY.replace(skip=["random-large", "sgim-d-small"])
    assert [f"{lr}-{ts}" for lr, ts in p.conditions] == [
        "random-small",
        "sagg-riac-small",
        "sagg-riac-large",
        "sgim-d-large",
    ]
    assert {s.key: s.config.seed for s in p.run_specs()}.items() <= {
        s.key: s.config.seed for s in TINY.run_specs()
    }.items()


def test_presets_are_data() -> None:
    paper = PRESETS["paper"]
    assert (paper.movements, paper.eval_every, paper.demo_every, paper.seeds) == (
        5000,
        250,
        150,
        10,
    )
    assert len(paper.conditions) == 10 and paper.env == "fishing"  # 5 learners x 2 task spaces
    as_written = PRESETS["paper-as-written"]
    assert as_written.conditions == paper.conditions
    assert as_written.learner_params["sagg-riac"]["low_level"] == "paper"
    assert as_written.learner_params["random"] == {
        "inverse": {"kind": "reliability", "distinct": False}
    }
    quick = PRESETS["quick"]
    assert quick.conditions == paper.conditions and quick.movements < paper.movements
    assert Preset.from_dict(paper.to_dict()) == paper


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"seeds": 0}, "seeds"),
        ({"movements": -1}, "movements"),
        ({"learners": []}, "learners"),
        ({"learners": ["random", "random"]}, "learners"),
        ({"task_spaces": ["medium"]}, "task_spaces"),
        ({"teacher": {"period": 7}}, "teacher.period"),
        ({"learner_params": {"sagg-riac": 3}}, "learner_params.sagg-riac"),
        ({"learner_params": {"sagg_riac": {"explore_scale": 3}}}, "learner_params.sagg_riac"),
        ({"no_such_field": 1}, "no_such_field"),
        ({"skip": ["random-medium"]}, "skip"),
    ],
)
def test_bad_presets_name_the_field(change: dict[str, object], field: str) -> None:
    with pytest.raises(ConfigError, match=field):
        Preset.from_dict({**TINY.to_dict(), **change})


def test_learner_params_keys_are_learners_or_variants() -> None:
    with pytest.raises(ConfigError, match=r"learner_params\.sagg_riac: .*known: .*sagg-riac"):
        TINY.replace(learner_params={"sagg_riac": {"explore_scale": 3.0}})
    # a learner the preset does not run keeps its table (``--learners`` subsets a preset)
    assert PRESETS["paper-as-written"].replace(learners=[RANDOM]).conditions[0][0] == RANDOM
    p = PRESETS["teachers"].replace(
        learner_params={SGIM_D: {"epsilon": 0.1}, "sgim-d-A": {"imitations": 3}}
    )
    params = {s.learner: s.config.learner_params for s in p.run_specs()}
    assert params[SGIM_D] == {"epsilon": 0.1}
    assert params["sgim-d-A"] == {"epsilon": 0.1, "imitations": 3}
    assert params["sgim-d-B"] == {"epsilon": 0.1}


# ----------------------------------------------------------------------------------------------
# executors


def test_dask_local_cluster_gives_the_same_bytes(reference: Path, tmp_path: Path) -> None:
    from sgim.sweep import dask_executor

    with dask_executor(local_cluster=True, workers=2) as (executor, label):
        result = run_sweep(TINY, tmp_path, executor, executor_label=label)
    assert result.ok and result.count("done") == 6
    ref, got = _files(reference), _files(tmp_path)
    assert len(ref) == 18 and ref == got
    record = json.loads((tmp_path / SWEEP_FILE).read_text())
    assert record["sessions"][-1]["executor"] == "dask LocalCluster (2 workers)"


def test_any_executor_and_rerun_skips_finished_runs(reference: Path, tmp_path: Path) -> None:
    small = TINY.replace(learners=["random"], task_spaces=["small"])
    with ThreadPoolExecutor(1) as pool:
        first = run_sweep(small, tmp_path, pool)
    assert first.count("done") == 1
    assert _files(tmp_path) == {k: v for k, v in _files(reference).items() if "random-small" in k}
    mtime = (tmp_path / "runs/random-small/seed-0/trace.npz").stat().st_mtime_ns
    with ThreadPoolExecutor(1) as pool:
        again = run_sweep(small, tmp_path, pool)
    assert again.count("skipped") == 1 and again.count("done") == 0
    assert (tmp_path / "runs/random-small/seed-0/trace.npz").stat().st_mtime_ns == mtime
    assert len(json.loads((tmp_path / SWEEP_FILE).read_text())["sessions"]) == 2


def test_a_complete_run_made_with_other_defaults_is_refused_not_skipped(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """After an upgrade that changes a default (here: the arm naming its own inverse model, as
    the fishing rod does), a rerun into the old folder must not report the old runs as the new
    default's: the sweep refuses, naming the run and the parameter."""
    from sgim.envs.arm import PlanarArm

    small = TINY.replace(learners=["sagg-riac"], task_spaces=["small"], movements=100)
    with ThreadPoolExecutor(1) as pool:
        assert run_sweep(small, tmp_path, pool).count("done") == 1
        assert run_sweep(small, tmp_path, pool).count("skipped") == 1  # same sgim: skipped
        monkeypatch.setattr(PlanarArm, "inverse_defaults", {"kind": "nearest"}, raising=False)
        with pytest.raises(
            ConfigError,
            match=r"learner_params.inverse.kind: the run being resumed has 'local-linear', the "
            r"command asks for 'nearest'.*complete run sagg-riac-small/seed-0",
        ):
            run_sweep(small, tmp_path, pool)
    assert (tmp_path / "runs/sagg-riac-small/seed-0/result.json").is_file()  # nothing lost


def test_more_seeds_extend_a_sweep_another_protocol_is_refused(tmp_path: Path) -> None:
    small = TINY.replace(learners=["random"], task_spaces=["small"], movements=100)
    with ThreadPoolExecutor(1) as pool:
        run_sweep(small, tmp_path, pool)
        with pytest.raises(ConfigError, match="movements: the sweep .* has 100"):
            run_sweep(small.replace(movements=200), tmp_path, pool)
        more = run_sweep(small.replace(seeds=2, task_spaces=["small", "large"]), tmp_path, pool)
    assert more.count("skipped") == 1 and more.count("done") == 3


def test_a_live_lock_refuses_a_dead_one_is_taken(tmp_path: Path) -> None:
    small = TINY.replace(learners=["random"], task_spaces=["small"], movements=100)
    import socket

    from sgim.io import hold_lock

    lock = tmp_path / LOCK_FILE
    with ThreadPoolExecutor(1) as pool:
        with hold_lock(lock, "a test"), pytest.raises(ConfigError, match="in use by another"):
            run_sweep(small, tmp_path, pool)
        dead = subprocess.Popen([sys.executable, "-c", "pass"])
        dead.wait()
        lock.write_text(json.dumps({"host": socket.gethostname(), "pid": dead.pid}))
        assert run_sweep(small, tmp_path, pool).ok
    assert not lock.exists()


# ----------------------------------------------------------------------------------------------
# failures


def test_run_one_never_raises(tmp_path: Path) -> None:
    res = run_one({"key": "x", "dir": str(tmp_path / "x"), "config": {"env": "nowhere"}})
    assert res["status"] == "failed" and "nowhere" in res["error"]
    assert "Traceback" in res["traceback"]
    json.dumps(res)  # small and JSON-able


def test_a_failing_condition_is_isolated_and_reported(tmp_path: Path) -> None:
    wrong = TINY.replace(learners=["random", "sagg-riac"], movements=200)
    with pytest.raises(ConfigError, match="no_such_param.*condition sagg-riac-small"):
        run_sweep(wrong.replace(learner_params={"sagg-riac": {"no_such_param": 1}}), tmp_path)
    assert not any(tmp_path.iterdir())  # refused before anything was written
    bad = wrong
    for cond in ("sagg-riac-small", "sagg-riac-large"):  # fails inside run(), in the worker
        (tmp_path / "runs" / cond / "seed-0").mkdir(parents=True)
        (tmp_path / "runs" / cond / "seed-0" / "notes.txt").write_text("not a run")
    with ThreadPoolExecutor(2) as pool:
        result = run_sweep(bad, tmp_path, pool)
    assert result.count("done") == 2 and result.count("failed") == 2 and not result.ok
    record = json.loads((tmp_path / SWEEP_FILE).read_text())
    for key in ("sagg-riac-small/seed-0", "sagg-riac-large/seed-0"):
        assert record["runs"][key]["status"] == "failed"
        assert "not an sgim run directory" in record["runs"][key]["error"]
    assert record["runs"]["random-small/seed-0"]["status"] == "done"
    assert record["sessions"][0]["counts"] == {"done": 2, "skipped": 0, "failed": 2}
    assert [r.condition for r in load_runs(tmp_path)] == ["random-large", "random-small"]
    with ThreadPoolExecutor(2) as pool:  # a rerun retries the failed runs only
        again = run_sweep(bad, tmp_path, pool)
    assert again.count("skipped") == 2 and again.count("failed") == 2
    runs = json.loads((tmp_path / SWEEP_FILE).read_text())["runs"]
    assert runs["sagg-riac-small/seed-0"]["attempts"] == 2
    assert runs["random-small/seed-0"]["attempts"] == 1


class _DyingExecutor(ThreadPoolExecutor):
    """Every second task dies outside ``run_one`` (as a killed worker would)."""

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[no-untyped-def]
        self.n = getattr(self, "n", 0) + 1
        if self.n % 2 == 0:
            return super().submit(_die)
        return super().submit(fn, *args, **kwargs)


def _die() -> None:
    raise RuntimeError("worker lost")


def test_a_dying_worker_is_recorded_and_the_rest_goes_on(tmp_path: Path) -> None:
    p = TINY.replace(learners=["random"], movements=100)
    with _DyingExecutor(1) as pool:
        result = run_sweep(p, tmp_path, pool)
    assert [r.status for r in result.runs] == ["done", "failed"]
    assert result.runs[1].error == "RuntimeError: worker lost"
    assert run_sweep(p, tmp_path, workers=1).count("done") == 1  # a rerun completes it


# ----------------------------------------------------------------------------------------------
# resume after a kill


def _progress_of(out: Path) -> tuple[int, int]:
    """(complete runs, incomplete runs with an evaluation past movement 0)."""
    complete = partial = 0
    for run_dir in (out / "runs").glob("*/seed-*"):
        if (run_dir / "result.json").is_file():
            complete += 1
        elif (run_dir / "evaluation.csv").is_file():
            rows = (run_dir / "evaluation.csv").read_text().splitlines()
            partial += len(rows) > 3
    return complete, partial


def test_resume_after_killing_a_sweep(reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "cut"
    cmd = [
        sys.executable,
        "-m",
        "sgim.cli",
        "reproduce",
        "--out",
        str(out),
        "--quiet",
        "--no-report",
        "--workers",
        "1",
        "--env",
        "arm3",
        "--seeds",
        "1",
        "--movements",
        "1500",
        "--eval-every",
        "250",
        "--demo-every",
        "100",
        "--learners",
        "random,sagg-riac,sgim-d",
        "--set",
        "name=tiny",
    ]
    proc = subprocess.Popen(
        cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
    deadline = time.monotonic() + 60
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            complete, partial = _progress_of(out) if (out / "runs").is_dir() else (0, 0)
            if complete >= 1 and partial >= 1:
                break
            time.sleep(0.02)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its worker processes
        proc.wait()
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read() if proc.stderr else ""
    complete, partial = _progress_of(out)
    assert complete >= 1 and partial >= 1 and complete < 6
    assert (out / LOCK_FILE).exists()  # left by the killed sweep; stale now
    result = run_sweep(TINY, out, workers=2)
    assert result.ok and result.count("skipped") == complete
    assert _files(out) == _files(reference)
    assert not list((out / "runs").glob("*/seed-*/checkpoint.npz"))


# ----------------------------------------------------------------------------------------------
# the CLI


def _app() -> object:
    import typer

    from sgim.cli.sweep import register

    app = typer.Typer()
    register(app)
    return app


def test_cli_reproduce_then_report(tmp_path: Path) -> None:
    runner = CliRunner()
    args = [
        "reproduce",
        "--out",
        str(tmp_path),
        "--env",
        "arm3",
        "--seeds",
        "2",
        "--movements",
        "100",
        "--eval-every",
        "50",
        "--learners",
        "random",
        "--task-spaces",
        "small",
        "--workers",
        "1",
        "--quiet",
    ]
    res = runner.invoke(_app(), args)  # type: ignore[arg-type]
    assert res.exit_code == 0, res.output
    assert "2 runs done" in res.output and "report:" in res.output
    assert (tmp_path / "report.html").is_file() and (tmp_path / "summary.csv").is_file()
    (tmp_path / "report.html").unlink()
    res = runner.invoke(_app(), ["report", str(tmp_path)])  # type: ignore[arg-type]
    assert res.exit_code == 0, res.output
    assert (tmp_path / "report.html").is_file()


def test_cli_exit_codes(tmp_path: Path) -> None:
    runner = CliRunner()
    res = runner.invoke(_app(), ["reproduce", "--preset", "huge", "--out", str(tmp_path)])  # type: ignore[arg-type]
    assert isinstance(res.exception, ConfigError) and "huge" in str(res.exception)
    args = [
        "reproduce",
        "--out",
        str(tmp_path / "f"),
        "--env",
        "arm3",
        "--seeds",
        "1",
        "--movements",
        "50",
        "--eval-every",
        "50",
        "--learners",
        "random,sagg-riac",
        "--task-spaces",
        "small",
        "--workers",
        "1",
        "--quiet",
        "--no-report",
    ]
    res = runner.invoke(_app(), [*args, "--set", "learner_params.sagg-riac.bogus=1"])  # type: ignore[arg-type]
    assert isinstance(res.exception, ConfigError) and "bogus" in str(res.exception)
    typo = ["--set", "learner_params.sagg_riac.explore_scale=3"]
    res = runner.invoke(_app(), [*args, *typo])  # type: ignore[arg-type]
    assert isinstance(res.exception, ConfigError)
    assert "learner_params.sagg_riac" in str(res.exception)
    assert not (tmp_path / "f").exists()  # checked before anything is written
    junk = tmp_path / "f" / "runs" / "sagg-riac-small" / "seed-0"
    junk.mkdir(parents=True)
    (junk / "notes.txt").write_text("not a run")
    res = runner.invoke(_app(), args)  # type: ignore[arg-type]
    assert res.exit_code == 1
    assert "1 runs failed" in res.output and "not an sgim run directory" in res.output
