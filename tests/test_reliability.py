"""Reliability (issue 10): one process per run directory, resumes tied to their inputs, bad input
exits 2 with one line, damaged files are named, shutdowns are clean. One test (or more) per
numbered defect; the real-subprocess ones are in ``test_reliability_processes.py``."""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from unittest import mock

import numpy as np
import pytest

import sgim.memory as memory_module
from sgim.cli.app import main
from sgim.config import ConfigError
from sgim.experiment import RunConfig, run
from sgim.experiment.rundir import RUN_LOCK_FILE, complete_run_problem
from sgim.io import LockHeld, hold_lock
from sgim.memory import Memory
from sgim.sets.data import BenchmarkSet
from sgim.sweep import Preset, load_runs, run_sweep
from sgim.sweep.records import LOCK_FILE
from sgim.sweep.runner import _lock

#: ``cli(*args)`` -> (exit code, stdout, stderr)
Cli = Callable[..., tuple[int, str, str]]

SMALL = {"env": "arm3", "movements": 400, "eval_every": 100, "seed": 7}


class Interrupt(Exception):
    pass


def _stop_at(n: int) -> Callable[[int, int, object], None]:
    def progress(done: int, total: int, ev: object) -> None:
        if done >= n:
            raise Interrupt

    return progress


def _interrupted(out: Path, **overrides: object) -> RunConfig:
    """A run of ``SMALL`` (+ ``overrides``) stopped after its checkpoint at movement 200."""
    cfg = RunConfig.from_dict({**SMALL, **overrides})
    with pytest.raises(Interrupt):
        run(cfg, out, progress=_stop_at(201))
    assert (out / "checkpoint.npz").is_file()
    return cfg


@pytest.fixture
def cli(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> Iterator[Cli]:
    """``cli(*args)`` runs ``sgim.cli.main`` in this process in ``tmp_path``; returns
    ``(exit code, stdout, stderr)``."""
    import signal

    monkeypatch.chdir(tmp_path)
    before = signal.getsignal(signal.SIGTERM)

    def call(*args: str) -> tuple[int, str, str]:
        monkeypatch.setattr(sys, "argv", ["sgim", *args])
        capsys.readouterr()
        try:
            main()
            code = 0
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
        out, err = capsys.readouterr()
        return code, out, err

    yield call
    signal.signal(signal.SIGTERM, before)


def _exit2(res: tuple[int, str, str], *needles: str) -> str:
    code, out, err = res
    assert code == 2, (code, out, err)
    assert "Traceback" not in err and "internal error" not in err, err
    for n in needles:
        assert n in err, (n, err)
    return err


# ----------------------------------------------------------------------------------------------
# 1. one process per run directory


def test_1_a_held_run_directory_is_refused_naming_the_lock(tmp_path: Path) -> None:
    out = tmp_path / "r"
    out.mkdir()
    with hold_lock(out / RUN_LOCK_FILE, "a test"):
        with pytest.raises(ConfigError, match=r"out: .*\.run\.lock is held by another sgim run"):
            run(RunConfig.from_dict(SMALL), out)
        assert not (out / "config.json").exists()  # the loser wrote nothing
    run(RunConfig.from_dict(SMALL), out)  # free again
    assert not (out / RUN_LOCK_FILE).exists()


def test_1_a_lock_is_never_held_twice_even_when_its_file_is_replaced(tmp_path: Path) -> None:
    path = tmp_path / "x.lock"
    with hold_lock(path, "first"):
        path.write_text("")  # the window the old O_EXCL lock had: an empty file
        with pytest.raises(LockHeld, match="held by second"):
            with hold_lock(path, "second"):
                pass
        assert path.exists()  # the competitor did not delete it
    with hold_lock(path, "third"):  # released: free for the next holder
        assert json.loads(path.read_text())["pid"] == os.getpid()


# ----------------------------------------------------------------------------------------------
# 2, 3, 16. resumes tied to their inputs


def test_2_resume_refuses_a_changed_benchmark_file(tmp_path: Path) -> None:
    from sgim.envs import make_env
    from sgim.sets.data import default_benchmark

    bench = tmp_path / "bench.json"
    default_benchmark(make_env("arm3")).save(bench)
    cfg = _interrupted(tmp_path / "r", benchmark=str(bench))
    data = json.loads(bench.read_text())
    data["goals"] = data["goals"][: len(data["goals"]) // 2]  # another (valid) benchmark
    bench.write_text(json.dumps(data))
    with pytest.raises(ConfigError, match=r"^benchmark: the contents of .*bench.json changed"):
        run(cfg, tmp_path / "r", resume=True)


def test_2_resume_refuses_a_changed_teaching_set(tmp_path: Path) -> None:
    from sgim.envs import make_env
    from sgim.sets.data import default_teaching

    teaching = tmp_path / "teaching.json"
    default_teaching(make_env("arm3")).save(teaching)
    cfg = _interrupted(
        tmp_path / "r", learner="sgim-d", teacher={"teaching_set": str(teaching), "period": 50}
    )
    data = json.loads(teaching.read_text())
    data["demonstrations"] = data["demonstrations"][1:]
    teaching.write_text(json.dumps(data))
    with pytest.raises(ConfigError, match=r"^teacher.teaching_set: the contents of"):
        run(cfg, tmp_path / "r", resume=True)


def test_2_resume_refuses_another_sgim_version(tmp_path: Path) -> None:
    cfg = _interrupted(tmp_path / "r")
    with mock.patch("sgim.experiment.inputs.__version__", "99.0"):
        with pytest.raises(ConfigError, match=r"^sgim: .* made by sgim 0\..*, this is 99.0"):
            run(cfg, tmp_path / "r", resume=True)


def test_3_a_checkpoint_is_tied_to_its_config(tmp_path: Path) -> None:
    out = tmp_path / "r"
    _interrupted(out)
    path = out / "config.json"
    record = json.loads(path.read_text())
    record["config"]["seed"] = 8  # config.json edited, the command agrees with it
    path.write_text(json.dumps(record))
    with pytest.raises(ConfigError, match=r"^seed: the run being resumed has 7, .* asks for 8"):
        run(RunConfig.from_dict({**SMALL, "seed": 8}), out, resume=True)
    record["inputs"]["config"]["seed"] = 8  # ... even its record of the inputs
    path.write_text(json.dumps(record))
    with pytest.raises(ConfigError, match=r"^seed: .* has 7, .* asks for 8 \(.*checkpoint.npz"):
        run(RunConfig.from_dict({**SMALL, "seed": 8}), out, resume=True)
    record["config"]["seed"] = record["inputs"]["config"]["seed"] = 7
    record["config"]["movements"] = record["inputs"]["config"]["movements"] = 150
    path.write_text(json.dumps(record))  # fewer movements than the checkpoint holds
    with pytest.raises(ConfigError, match=r"^movements: .* has 400, .* asks for 150"):
        run(RunConfig.from_dict({**SMALL, "movements": 150}), out, resume=True)


def test_16_resume_accepts_an_equivalent_config(tmp_path: Path) -> None:
    whole = tmp_path / "whole"
    run(RunConfig.from_dict(SMALL), whole)
    _interrupted(tmp_path / "r")
    same = {
        **SMALL,
        "learner_params": {"explore_scale": 1.0},  # the default, spelled out
        "env_params": {"joints": 3},
        "task_space_scale": 1.0,
    }
    run(RunConfig.from_dict(same), tmp_path / "r", resume=True)
    for name in ("trace.npz", "evaluation.csv"):
        assert (tmp_path / "r" / name).read_bytes() == (whole / name).read_bytes()
    with pytest.raises(ConfigError, match=r"^learner_params.explore_scale: .* has 1.0"):
        other = {**SMALL, "learner_params": {"explore_scale": 2.0}}
        run(RunConfig.from_dict(other), tmp_path / "r", resume=True)


# ----------------------------------------------------------------------------------------------
# 4. the sweep lock


def test_4_the_sweep_lock_cannot_be_held_twice(tmp_path: Path) -> None:
    with _lock(tmp_path):
        (tmp_path / LOCK_FILE).write_text("")  # empty, as between O_EXCL and the old write
        with pytest.raises(ConfigError, match="in use by another sweep"):
            with _lock(tmp_path):
                pass
        assert (tmp_path / LOCK_FILE).exists()
    assert not (tmp_path / LOCK_FILE).exists()


# ----------------------------------------------------------------------------------------------
# 6. markup in user text


def test_6_user_text_is_printed_literally(cli: Cli, tmp_path: Path) -> None:
    call = cli
    _exit2(call("run", "--env", "[/x]", "--out", "o", "--quiet"), "'[/x]'")
    _exit2(call("run", "--env", "[test]", "--out", "o", "--quiet"), "'[test]'")
    _exit2(call("run", "--set", "movements=NaN", "--out", "o", "--quiet"), "got nan")
    code, out, err = call(
        "run", "--env", "arm3", "--movements", "20", "--eval-every", "10", "--out", "res[/]/x"
    )
    assert code == 0, err
    assert "res[/]/x: 20 movements" in out
    assert (tmp_path / "res[" / "]" / "x" / "result.json").is_file()
    _exit2(call("render", "--action-file", "a[b].json", "--out", "a[b].png"), "a[b].json")
    assert not list(tmp_path.glob("o*"))


def test_6_render_names_the_file_it_wrote(
    cli: Cli, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import sgim.envs.fishing.render as render

    def fake_render(action: object, out: Path, **kwargs: object) -> Path:
        Path(out).write_bytes(b"png")  # the CLI's printing is under test, not MuJoCo's GL
        return Path(out)

    monkeypatch.setattr(render, "render_cast", fake_render)
    (tmp_path / "a.json").write_text(json.dumps([0.0] * 24))
    code, out, err = cli("render", "--action-file", "a.json", "--out", "a[b].png")
    assert code == 0, err
    assert out.strip() == "wrote a[b].png" and (tmp_path / "a[b].png").is_file()


# ----------------------------------------------------------------------------------------------
# 7. squared distances that would overflow


def test_7_absurd_task_spaces_and_goals_are_refused(cli: Cli, tmp_path: Path) -> None:
    call = cli
    _exit2(call("run", "--task-space-scale", "1e200", "--out", "o"), "task_space_scale: 1e+200")
    bench = {
        "goals": [[1e200, 0.0]],
        "grid": {"box": {"low": [-1.0, -1.0], "high": [1.0, 1.0]}, "shape": [2, 2]},
    }
    (tmp_path / "b.json").write_text(json.dumps(bench))
    _exit2(call("run", "--env", "arm3", "--set", "benchmark=b.json", "--out", "o"), "1e+200")
    assert not (tmp_path / "o").exists()


def test_7_query_one_terminates_on_infinite_distances() -> None:
    with (
        mock.patch.object(memory_module._OutcomeIndex, "BLOCK", 3),
        mock.patch.object(memory_module._OutcomeIndex, "FACTOR", 2),
    ):
        mem = Memory(1, 2)
        ys = np.zeros((30, 2))
        ys[:, 0] = np.arange(30) * 1e160  # squared distances overflow to inf
        with np.errstate(over="ignore"):  # recursed without end before (RecursionError)
            mem.add(np.arange(30.0)[:, None], ys)
            assert mem._oindex.tree_end > 0
            dist, idx = mem.nearest_outcomes(np.array([-1e200, 0.0]), 5)
    assert idx.size == 5 and np.all((idx >= 0) & (idx < 30))
    assert np.all(np.isinf(dist))  # meaningless, hence refused at validation (test above)


# ----------------------------------------------------------------------------------------------
# 8, 17. damaged files are named; complete runs are verified


def test_8_an_empty_checkpoint_is_named(cli: Cli, tmp_path: Path) -> None:
    call = cli
    args = ["run", "--env", "arm3", "--movements", "400", "--eval-every", "100", "--seed", "7"]
    _interrupted(tmp_path / "r")
    (tmp_path / "r" / "checkpoint.npz").write_bytes(b"")
    _exit2(call(*args, "--out", "r", "--resume", "--quiet"), "checkpoint: ", "checkpoint.npz")


@pytest.mark.parametrize("damage", ["empty", "truncated", "deleted"])
def test_8_17_a_complete_run_with_a_damaged_trace_is_not_complete(
    cli: Cli, tmp_path: Path, damage: str
) -> None:
    call = cli
    whole = tmp_path / "whole"
    run(RunConfig.from_dict(SMALL), whole)
    good = (whole / "trace.npz").read_bytes()
    trace = whole / "trace.npz"
    if damage == "deleted":
        trace.unlink()
    else:
        trace.write_bytes(b"" if damage == "empty" else good[: len(good) // 2])
    assert complete_run_problem(whole) is not None
    code, out, err = call("show", str(whole))
    assert code == 0 and "damaged" in out, (out, err)
    run(RunConfig.from_dict(SMALL), whole, resume=True)  # repairs it: the same bytes again
    assert (whole / "trace.npz").read_bytes() == good
    assert complete_run_problem(whole) is None


def test_17_a_sweep_reruns_a_complete_run_whose_trace_is_gone(tmp_path: Path) -> None:
    from concurrent.futures import ThreadPoolExecutor

    p = Preset(env="arm3", learners=("random",), task_spaces=("small",), seeds=2, movements=100)
    p = p.replace(eval_every=50, demo_every=50)
    with ThreadPoolExecutor(1) as pool:
        run_sweep(p, tmp_path, pool)
        (tmp_path / "runs" / "random-small" / "seed-1" / "trace.npz").write_bytes(b"PK")
        assert [r.seed_index for r in load_runs(tmp_path)] == [0]
        with pytest.raises(ConfigError, match=r"run .*seed-1: .*trace.npz is damaged"):
            from sgim.analysis.report import build_report

            build_report(tmp_path, figures=False)
        again = run_sweep(p, tmp_path, pool)
    assert again.count("skipped") == 1 and again.count("done") == 1
    assert len(load_runs(tmp_path)) == 2


# ----------------------------------------------------------------------------------------------
# 9. everything validated before the directory is created


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--set", "env_params.noise=Infinity"], "env_params.noise: must be a finite number"),
        (["--task-space-scale", "inf"], "task_space_scale: must be a finite number"),
        (["--set", "bench_shape=[0,0]"], "cell counts must be >= 1"),
        (["--set", "bench_shape=[-3,16]"], "cell counts must be >= 1"),
        (["--set", "bench_shape=[2,2,2]"], "expected 2 cell counts"),
        (["--set", "bench_shape=[2.7,2]"], "expected an integer, got 2.7"),
        (["--set", 'bench_goals=[["1","0"]]'], "goals: expected numbers"),
        (["--set", 'bench_goals=[["\u0661", 0]]'], "goals: expected numbers"),
    ],
)
def test_9_13_bad_values_stop_before_the_directory_exists(
    cli: Cli, tmp_path: Path, args: list[str], message: str
) -> None:
    call = cli
    bench: dict[str, object] = {
        "goals": [[0.1, 0.2]],
        "grid": {"box": {"low": [-1.0, -1.0], "high": [1.0, 1.0]}, "shape": [4, 4]},
    }
    if args[1].startswith("bench_"):
        key, _, value = args[1].partition("=")
        if key == "bench_shape":
            bench["grid"]["shape"] = json.loads(value)  # type: ignore[index]
        else:
            bench["goals"] = json.loads(value)
        (tmp_path / "b.json").write_text(json.dumps(bench))
        args = ["--set", "benchmark=b.json"]
    _exit2(call("run", "--env", "arm3", "--out", "o", "--quiet", *args), message)
    assert not (tmp_path / "o").exists()


def test_9_the_same_benchmark_loads_when_valid(tmp_path: Path) -> None:
    bench = {
        "goals": [[0.1, 0.2]],
        "grid": {"box": {"low": [-1.0, -1.0], "high": [1.0, 1.0]}, "shape": [4, 4]},
    }
    (tmp_path / "b.json").write_text(json.dumps(bench))
    assert BenchmarkSet.load(tmp_path / "b.json").grid.shape == (4, 4)


# ----------------------------------------------------------------------------------------------
# 10. one-line exit 2 instead of "internal error"


def test_10_unreadable_inputs_exit_2(cli: Cli, tmp_path: Path) -> None:
    call = cli
    run_args = ["run", "--env", "arm3", "--movements", "50", "--eval-every", "50", "--quiet"]
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe\x00binary\x80")
    _exit2(call(*run_args, "-c", "bin.toml", "--out", "o"), "config: bin.toml")
    (tmp_path / "adir").mkdir()
    _exit2(call(*run_args, "-c", "adir", "--out", "o"), "config: adir is a directory")
    (tmp_path / "file").write_text("x")
    _exit2(call(*run_args, "--out", "file/sub"), "out: file/sub has", "which is a file")
    _exit2(call(*run_args, "--set", "benchmark=adir", "--out", "o"), "benchmark: adir is a dir")
    digits = "9" * 400
    _exit2(call(*run_args, "--set", f"seed={digits}", "--out", "o"), "seed: integer out of range")
    _exit2(call(*run_args, "--set", f"task_space_scale={digits}", "--out", "o"), "out of range")
    big = {"goals": [[int(digits), 0]], "grid": {"box": {"low": [0, 0], "high": [1, 1]}}}
    big["grid"]["shape"] = [2, 2]  # type: ignore[index]
    (tmp_path / "big.json").write_text(json.dumps(big))
    _exit2(call(*run_args, "--set", "benchmark=big.json", "--out", "o"), "benchmark: big.json")
    if os.geteuid() != 0:  # root writes anywhere
        ro = tmp_path / "ro"
        ro.mkdir(mode=0o555)
        _exit2(call(*run_args, "--out", "ro/run"), "out: ", "is not writable")
        _exit2(call(*run_args, "--out", "ro"), "out: ", "is not writable")
    assert not (tmp_path / "o").exists()
    # a config.json without its config key
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "config.json").write_text('{"versions": {}}')
    _exit2(call("show", "bad"), "run_dir: bad holds an unreadable run", "no 'config' table")
    _exit2(call(*run_args, "--out", "bad", "--resume"), "no 'config' table")
    # outputs that are files
    _exit2(call("reproduce", "--out", "file", "--env", "arm3", "--quiet"), "out: file is a file")
    _exit2(call("sets", "build", "--out", "file", "--env", "arm3"), "out: file is a file")
    _exit2(call("reproduce", "--scheduler", "not a url", "--out", "s"), "scheduler: expected")
    assert not (tmp_path / "s").exists()


def test_10_a_huge_csv_field_is_a_one_line_error(cli: Cli, tmp_path: Path) -> None:
    call = cli
    (tmp_path / "demos.csv").write_text("a0,a1,a2,y0,y1\n" + "1" * 200_000 + ",0,0,0,0\n")
    args = ["run", "--env", "arm3", "--learner", "sgim-d", "--out", "o", "--quiet"]
    _exit2(
        call(*args, "--set", "teacher.kind=file", "--set", "teacher.file=demos.csv"),
        "teacher.file: cannot read demos.csv",
    )
    # evaluation.csv of a run, damaged the same way: `show` names it
    run(RunConfig.from_dict({**SMALL, "movements": 100}), tmp_path / "r")
    (tmp_path / "r" / "evaluation.csv").write_text("movement,mean_error\n" + "1" * 200_000)
    _exit2(call("show", "r"), "evaluation.csv is damaged")


def test_10_every_damaged_run_in_a_report_is_named(cli: Cli, tmp_path: Path) -> None:
    from concurrent.futures import ThreadPoolExecutor

    call = cli
    p = Preset(env="arm3", learners=("random",), task_spaces=("small",), seeds=1, movements=50)
    with ThreadPoolExecutor(1) as pool:
        run_sweep(p.replace(eval_every=50, demo_every=50), tmp_path / "s", pool)
    run_dir = tmp_path / "s" / "runs" / "random-small" / "seed-0"
    originals = {f: (run_dir / f).read_bytes() for f in ("config.json", "evaluation.csv")}
    for name, content in [
        ("config.json", b"{"),
        ("config.json", b'{"config": {"env": 3}}'),
        ("evaluation.csv", b"movement\n1,2,3\n"),
        ("evaluation.csv", b"\xff\xfe"),
        ("result.json", b"[1"),
    ]:
        (run_dir / name).write_bytes(content)
        _exit2(call("report", "s"), "run ", "seed-0")
        (run_dir / name).write_bytes(originals.get(name, b"{}"))
    (tmp_path / "s" / "benchmark.json").write_text('{"goals": [["1", 0]]}')
    _exit2(call("report", "s"), "benchmark.json is damaged")
    (tmp_path / "s" / "sweep.json").write_text('{"runs": {"x": 1}}')
    _exit2(call("report", "s"), "sweep.json is damaged")


# ----------------------------------------------------------------------------------------------
# 11, 12, 14. messages that name the right thing


def test_11_the_interrupted_hint_fits_the_command(monkeypatch: pytest.MonkeyPatch) -> None:
    from sgim.cli.app import _interrupted_hint

    monkeypatch.setattr(sys, "argv", ["sgim", "reproduce", "--out", "x"])
    assert "--resume" not in _interrupted_hint() and "rerun" in _interrupted_hint()
    monkeypatch.setattr(sys, "argv", ["sgim", "run", "--out", "x"])
    assert "--resume" in _interrupted_hint()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--env", "nope"], "env: unknown environment 'nope'"),
        (["--learners", "random,../../x"], "learner: unknown learner '../../x'"),
        (["--set", "learner_params.random.bogus=1"], "learner_params.bogus: unknown parameter"),
    ],
)
def test_12_reproduce_validates_names_before_writing(
    cli: Cli, tmp_path: Path, args: list[str], message: str
) -> None:
    call = cli
    _exit2(call("reproduce", "--out", "s", "--quiet", "--seeds", "1", *args), message)
    assert not (tmp_path / "s").exists() and not list(tmp_path.glob("**/x"))


def test_14_messages_name_the_config_keys(cli: Cli, tmp_path: Path) -> None:
    call = cli
    _exit2(call("run", "--set", "learner_params.bogus=1", "--out", "o"), "learner_params.bogus")
    _exit2(call("run", "--set", "env_params.bogus=1", "--out", "o"), "env_params.bogus")
    (tmp_path / "a.json").write_text(json.dumps([0.0] * 24))
    err = _exit2(call("render", "--action-file", "a.json", "--out", "x.png", "--seed", "-1"))
    assert err.startswith("error: seed: must be >= 0") and "action_file" not in err


# ----------------------------------------------------------------------------------------------
# 13. no silent coercions in demonstration files


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("a0,a1,a2,y0,y1,y1\n0,0,0,0,0,0\n", "column(s) y1 twice"),
        ('[{"action": ["0", 0, 0], "outcome": [0, 0]}]', "field action[0]: not a number"),
        ('[{"action": ["\u0661", 0, 0], "outcome": [0, 0]}]', "field action[0]: not a number"),
        ("a0,a1,a2,y0,y1\n\u0661,0,0,0,0\n", "field action[0]: not a number"),
    ],
)
def test_13_demonstration_files_are_read_strictly(
    cli: Cli, tmp_path: Path, text: str, message: str
) -> None:
    call = cli
    name = "d.json" if text.startswith("[") else "d.csv"
    (tmp_path / name).write_text(text, encoding="utf-8")
    args = ["run", "--env", "arm3", "--learner", "sgim-d", "--out", "o", "--quiet"]
    _exit2(call(*args, "--set", "teacher.kind=file", "--set", f"teacher.file={name}"), message)


def test_13_a_bom_is_not_part_of_the_first_column(tmp_path: Path) -> None:
    from sgim.spaces import Box
    from sgim.teaching.files import load_demonstrations

    (tmp_path / "d.csv").write_text("\ufeffa0,a1,y0\n0.1,0.2,0.3\n", encoding="utf-8")
    a, y = load_demonstrations(tmp_path / "d.csv", Box.cube(2), Box.cube(1))
    assert a.tolist() == [[0.1, 0.2]] and y.tolist() == [[0.3]]


# ----------------------------------------------------------------------------------------------
# 15. temporaries of a killed writer


def test_15_temporaries_of_a_killed_writer_are_removed(tmp_path: Path) -> None:
    out = tmp_path / "r"
    cfg = _interrupted(out)
    junk = out / ".checkpoint.npz.abc123.tmp"
    junk.write_bytes(b"\0" * 1000)
    run(cfg, out, resume=True)
    assert not junk.exists()
    assert sorted(p.name for p in out.iterdir()) == [
        "config.json",
        "evaluation.csv",
        "result.json",
        "trace.npz",
    ]
