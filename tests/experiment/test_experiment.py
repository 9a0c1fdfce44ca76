"""One run end to end: files on disk, determinism, resume, bad input, and learning works."""

from __future__ import annotations

import csv
import json
import platform
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sgim.budget import exact_replays, replay_share
from sgim.config import ConfigError
from sgim.experiment import RunConfig, run
from sgim.io import atomic_write_json
from sgim.learners.sagg_riac import PAPER_LOW_LEVEL

SMALL = {"env": "arm3", "movements": 600, "eval_every": 200, "seed": 3}


def _run(tmp: Path, name: str, **overrides: object) -> Path:
    out = tmp / name
    run(RunConfig.from_dict({**SMALL, **overrides}), out)
    return out


def test_run_directory_contents(tmp_path: Path) -> None:
    out = _run(tmp_path, "a")
    assert sorted(p.name for p in out.iterdir()) == [
        "config.json",
        "evaluation.csv",
        "result.json",
        "trace.npz",
    ]
    record = json.loads((out / "config.json").read_text())
    assert record["config"]["seed"] == 3 and "numpy" in record["versions"]
    assert record["machine"]["arch"] == platform.machine()  # what the bits depend on
    assert isinstance(record["machine"]["numpy_simd"], list) and record["machine"]["blas"]
    assert record["git_source_changed"] in (True, False, None)  # None outside a checkout
    with (out / "evaluation.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [int(r["movement"]) for r in rows] == [0, 200, 400, 600]
    assert {"movement", "mean_error", "median_error", "coverage"} <= set(rows[0])
    errors = [float(r["mean_error"]) for r in rows]
    assert errors[-1] < errors[0]  # it learns something
    with np.load(out / "trace.npz") as t:
        assert t["actions"].shape == (600, 3) and t["outcomes"].shape == (600, 2)
        assert t["goals"].shape == (600, 2) and t["competence"].shape == (600,)
        assert set(np.unique(t["strategy"])) == {1, 4}  # random or local exploration
        assert set(np.unique(t["goal_mode"])) == {1, 2, 3}
        assert np.all(t["competence"] <= 0) and np.all(t["competence"] >= -1)


def test_same_seed_same_bytes_other_seed_differs(tmp_path: Path) -> None:
    a = (_run(tmp_path, "a") / "trace.npz").read_bytes()
    b = (_run(tmp_path, "b") / "trace.npz").read_bytes()
    c = (_run(tmp_path, "c", seed=4) / "trace.npz").read_bytes()
    assert a == b
    assert a != c


class Interrupt(Exception):
    pass


@pytest.mark.parametrize(
    ("learner", "params"),
    [
        ("sagg-riac", {}),
        ("sagg-riac", PAPER_LOW_LEVEL),
        ("sagg-riac", {"inverse": {"kind": "nearest"}}),
        ("sagg-riac", {"inverse": {"kind": "reliability"}}),
        ("sagg-riac", {"goals_per_ask": 50}),
        ("goal-random", {}),
        ("random", {}),
    ],
)
def test_resume_equals_uninterrupted(tmp_path: Path, learner: str, params: dict[str, Any]) -> None:
    whole = _run(tmp_path, "whole", learner=learner, learner_params=params)
    cfg = RunConfig.from_dict({**SMALL, "learner": learner, "learner_params": params})

    def stop_after_300(done: int, total: int, ev: object) -> None:
        if done >= 300:
            raise Interrupt

    with pytest.raises(Interrupt):
        run(cfg, tmp_path / "cut", progress=stop_after_300)
    assert (tmp_path / "cut" / "checkpoint.npz").is_file()
    assert not (tmp_path / "cut" / "result.json").exists()
    with pytest.raises(ConfigError, match="--resume"):
        run(cfg, tmp_path / "cut")
    run(cfg, tmp_path / "cut", resume=True)
    for name in ("trace.npz", "evaluation.csv"):
        assert (tmp_path / "cut" / name).read_bytes() == (whole / name).read_bytes()
    assert not (tmp_path / "cut" / "checkpoint.npz").exists()


def _cut(tmp_path: Path, cfg: RunConfig) -> Path:
    """``cfg`` run into ``tmp_path / "cut"`` and interrupted at movement 300."""

    def stop(done: int, total: int, ev: object) -> None:
        if done >= 300:
            raise Interrupt

    with pytest.raises(Interrupt):
        run(cfg, tmp_path / "cut", progress=stop)
    return tmp_path / "cut"


def _cut_without(tmp_path: Path, cfg: RunConfig, key: str) -> Path:
    """A run interrupted at movement 300 whose ``config.json`` does not record
    ``learner_params.<key>``, as if written before that parameter existed."""
    cut = _cut(tmp_path, cfg)
    record = json.loads((cut / "config.json").read_text())
    del record["inputs"]["config"]["learner_params"][key]
    atomic_write_json(cut / "config.json", record)
    return cut


def test_resume_refuses_a_run_recorded_before_a_parameter_existed(tmp_path: Path) -> None:
    """A parameter missing from the run's records (added to sgim later) is refused whatever its
    value (its default need not be what that sgim did), with a message that says why."""
    cfg = RunConfig.from_dict(SMALL)
    cut = _cut_without(tmp_path, cfg, "low_level")
    with pytest.raises(ConfigError, match="^learner_params.low_level: .* without this parameter"):
        run(cfg, cut, resume=True)


def test_a_run_recorded_before_a_compatible_parameter_resumes(tmp_path: Path) -> None:
    """``goals_per_ask`` was added with a default (1) that does what sgim did before it
    (``COMPATIBLE_ADDITIONS``): a record without it resumes at 1, and refuses any other value."""
    cfg = RunConfig.from_dict(SMALL)
    whole = _run(tmp_path, "whole")
    cut = _cut_without(tmp_path, cfg, "goals_per_ask")
    other = RunConfig.from_dict({**SMALL, "learner_params": {"goals_per_ask": 2}})
    with pytest.raises(ConfigError, match="^learner_params.goals_per_ask: .* without this"):
        run(other, cut, resume=True)
    run(cfg, cut, resume=True)
    assert (cut / "trace.npz").read_bytes() == (whole / "trace.npz").read_bytes()


def test_the_rods_runs_record_the_mujoco_release_and_the_arms_none() -> None:
    """``engine`` names the package whose release changes the physics: its installed version
    is an input of the rod's runs; the analytic arms have none."""
    from importlib import metadata

    from sgim.experiment.inputs import run_inputs
    from sgim.experiment.run_config import build

    rod = run_inputs(build(RunConfig.from_dict({"env": "fishing", "movements": 10})))
    assert rod["engine"] == {"mujoco": metadata.version("mujoco")}
    assert "engine" not in run_inputs(build(RunConfig.from_dict(SMALL)))


def test_resume_refuses_a_run_made_with_another_engine_release(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A run recorded under another release of its engine is refused, naming the release; a
    record made before sgim recorded engines (no ``engine``) is not compared and resumes."""
    from importlib import metadata

    from sgim.envs.arm import PlanarArm

    monkeypatch.setattr(PlanarArm, "engine", "mujoco", raising=False)  # arm3 as if on MuJoCo
    cfg = RunConfig.from_dict(SMALL)
    whole = _run(tmp_path, "whole")
    cut = _cut(tmp_path, cfg)
    record = json.loads((cut / "config.json").read_text())
    assert record["inputs"]["engine"] == {"mujoco": metadata.version("mujoco")}
    record["inputs"]["engine"] = {"mujoco": "3.0.0"}
    atomic_write_json(cut / "config.json", record)
    with pytest.raises(ConfigError, match=r"^engine\.mujoco: the run was made with mujoco 3\.0\.0"):
        run(cfg, cut, resume=True)
    record["inputs"]["engine"] = "3.0.0"  # a damaged record: refused, not a traceback
    atomic_write_json(cut / "config.json", record)
    with pytest.raises(ConfigError, match="has no valid record of its engine"):
        run(cfg, cut, resume=True)
    del record["inputs"]["engine"]  # as written before sgim recorded engines: not compared
    atomic_write_json(cut / "config.json", record)
    run(cfg, cut, resume=True)  # the checkpoint's record names this release
    assert (cut / "trace.npz").read_bytes() == (whole / "trace.npz").read_bytes()


def test_a_refusal_shows_a_table_set_on_one_side_briefly() -> None:
    """A whole model set in the record and unset in the command: named, shown cut to 100
    characters of JSON, not as a 600-character dict repr."""
    from sgim.experiment.inputs import check_inputs

    model = {f"field_{i}": 0.5 for i in range(20)}
    stored = {"config": {"learner_params": {"evaluation_inverse": model}}, "files": {}}
    current = {"config": {"learner_params": {"evaluation_inverse": None}}, "files": {}}
    with pytest.raises(ConfigError) as err:
        check_inputs({**stored, "sgim": "x"}, {**current, "sgim": "x"}, "here")
    text = str(err.value)
    head = 'learner_params.evaluation_inverse: the run being resumed has {"field_0"'
    assert text.startswith(head)
    assert text.endswith("..., the command asks for None (here)") and len(text) < 220


def test_resume_refuses_a_different_config(tmp_path: Path) -> None:
    _run(tmp_path, "a")
    with pytest.raises(ConfigError, match="^seed: the run being resumed has 3"):
        run(RunConfig.from_dict({**SMALL, "seed": 9}), tmp_path / "a", resume=True)


@pytest.mark.parametrize(
    ("learner", "teacher"),
    [
        ("sagg-riac", {}),
        ("random", {}),
        ("sgim-d", {"period": 40}),
        ("demos-only", {"period": 40}),
        ("sgim-d", {"period": 7}),  # demonstrations interrupt the 10-movement imitation blocks
        ("demos-only", {"period": 7}),
    ],
)
def test_evaluation_and_batching_do_not_change_the_run(
    tmp_path: Path, learner: str, teacher: dict[str, int]
) -> None:
    runs = [
        _run(tmp_path, name, learner=learner, teacher=teacher, eval_every=every, batch=batch)
        for name, every, batch in (("often", 35, 3), ("rarely", 600, 50))
    ]
    with np.load(runs[0] / "trace.npz") as a, np.load(runs[1] / "trace.npz") as b:
        assert len(a["demo_movement"]) == len(b["demo_movement"])
        for key in a.files:
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    if teacher:
        with np.load(runs[0] / "trace.npz") as t:
            assert t["demo_movement"].tolist() == list(range(0, 600, teacher["period"]))


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "sgim.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=120,
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--learner", "nope"], "learner: unknown learner 'nope'"),
        (["--movements", "-5"], "movements: must be >= 0, got -5"),
        (["--set", "learner_params.eps_sim=3"], "eps_sim must be in [-1, 0], got 3.0"),
        (
            ["--learner", "sgim-d", "--set", "learner_params.goals_per_ask=4"],
            "goals_per_ask must be 1 for sgim-d (its episodes choose one goal at a time), got 4",
        ),
        (
            ["--set", "learner_params.goals_per_ask=60"],
            "learner_params.goals_per_ask: 60 exceeds the run's batch (50)",
        ),
        (
            ["--set", "learner_params.evaluation_inverse.noise=0.05"],
            "learner_params.evaluation_inverse: name its kind (e.g. evaluation_inverse.kind=gp)",
        ),
        (["--set", "env_params.joints=0"], "joints must be a positive integer, got 0"),
        (["--set", "env_params.noise=abc"], "env_params.noise: expected a number, got 'abc'"),
        (
            ["--env", "rare", "--set", "env_params.rare_signs=[1,true,1]"],
            "env_params.rare_signs: expected an integer, got True",
        ),
        (
            ["--env", "fishing", "--set", "env_params.threads=two"],
            "env_params.threads: expected an integer, got 'two'",
        ),
        (["--set", "learner_params.interest.g_max=many"], "interest.g_max: expected an integer"),
        (["--env", "moon"], "unknown environment 'moon'"),
        (["--task-space", "huge"], "task_space: invalid value 'huge'"),
        (["--config", "bad.toml"], "malformed TOML"),
    ],
)
def test_cli_bad_input_exits_2_with_one_line(tmp_path: Path, args: list[str], message: str) -> None:
    (tmp_path / "bad.toml").write_text("movements = = 3\n")
    res = _cli("run", "--out", "r", "--quiet", *args, cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    assert message in res.stderr
    assert "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "r").exists()  # nothing half-written


def test_cli_usage_errors_exit_2(tmp_path: Path) -> None:
    for args in (["run", "--bogus"], ["run", "--out", "r", "--movements", "abc"], ["nope"]):
        res = _cli(*args, cwd=tmp_path)
        assert res.returncode == 2, (args, res.stderr)
        assert "Traceback" not in res.stderr and "internal error" not in res.stderr


def test_cli_ctrl_c_exits_130_and_the_run_resumes(tmp_path: Path) -> None:
    args = ["run", "--out", "r", "--env", "arm50", "--movements", "200000", "--eval-every", "100"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "sgim.cli", *args, "--quiet"],
        cwd=tmp_path,
        stderr=subprocess.PIPE,
        text=True,
        # a shell's background job ignores SIGINT and its children inherit that (then the test
        # could never interrupt the run): give the child the default disposition, as a
        # terminal's foreground process has
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    # generous limits: on a loaded 2-core machine start-up and the first checkpoint can take
    # tens of seconds (10 s when quiet)
    deadline = time.monotonic() + 180
    while not (tmp_path / "r" / "checkpoint.npz").exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=180)
    assert proc.returncode == 130
    assert "--resume" in err and "Traceback" not in err
    with (tmp_path / "r" / "evaluation.csv").open() as fh:
        assert len(list(csv.DictReader(fh))) >= 1
    assert not (tmp_path / "r" / "result.json").exists()


def test_cli_unreadable_inputs_exit_2(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("x")
    res = _cli("run", "--out", "file", "--quiet", "--env", "arm3", cwd=tmp_path)
    assert res.returncode == 2 and "out: file is a file" in res.stderr
    run(RunConfig.from_dict({**SMALL, "movements": 200}), tmp_path / "r")
    (tmp_path / "r" / "config.json").write_text("{not json")
    res = _cli("show", "r", cwd=tmp_path)
    assert res.returncode == 2 and "unreadable run" in res.stderr
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "checkpoint.npz").write_bytes(b"garbage")
    cfg = RunConfig.from_dict(SMALL)
    (cut / "config.json").write_text(json.dumps({"config": cfg.to_dict()}))
    with pytest.raises(ConfigError, match="checkpoint: .* is unreadable"):
        run(cfg, cut, resume=True)


def test_cli_run_show_and_toml(tmp_path: Path) -> None:
    (tmp_path / "c.toml").write_text(
        'env = "arm3"\nmovements = 200\neval_every = 100\n[learner_params]\neps_sim = -0.1\n'
    )
    res = _cli("run", "--out", "r", "--config", "c.toml", "--seed", "1", "--quiet", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    record = json.loads((tmp_path / "r" / "config.json").read_text())["config"]
    assert record["learner_params"] == {"eps_sim": -0.1} and record["seed"] == 1
    shown = _cli("show", "r", cwd=tmp_path)
    assert shown.returncode == 0 and "mean_error" in shown.stdout and "complete" in shown.stdout
    assert '{"eps_sim": -0.1}' in shown.stdout  # the parameters the run set
    again = _cli("run", "--out", "r", "--config", "c.toml", "--seed", "1", "--quiet", cwd=tmp_path)
    assert again.returncode == 2 and "already holds a run" in again.stderr
    assert _cli("show", "nowhere", cwd=tmp_path).returncode == 2


def _classic_50(tmp: Path, learner: str, seed: int, **params: Any) -> tuple[float, Path]:
    cfg = RunConfig.from_dict(
        {
            "env": "arm50-classic",  # task space [-2, 2]^2: 4x the reachable area
            "learner": learner,
            "learner_params": params,
            "movements": 2000,
            "eval_every": 2000,
            "seed": seed,
        }
    )
    out = tmp / f"{learner}-{seed}-{len(params)}"
    return float(run(cfg, out)["final"]["mean_error"]), out


def test_sagg_riac_learns_on_the_classic_50_joint_arm(tmp_path: Path) -> None:
    """The learning issue's check: 2000 movements, 3 seeds. Measured: SAGG-RIAC 0.050,
    goal-random 0.053, random babbling 0.126 (mean error on the 100 reachable test goals)."""
    seeds = range(3)
    runs = {lr: [_classic_50(tmp_path, lr, s) for s in seeds] for lr in LEARNING_ORDER}
    err = {lr: np.array([e for e, _ in rs]) for lr, rs in runs.items()}
    assert err["sagg-riac"].mean() <= 0.6 * err["random"].mean(), err
    assert err["sagg-riac"].mean() < err["goal-random"].mean() < err["random"].mean(), err
    # the default low level explores locally: (almost) no movement replays a stored action
    for _, out in runs["sagg-riac"]:
        with np.load(out / "trace.npz") as t:
            replays = exact_replays(t["actions"])
            assert replay_share(t["strategy"], replays) < 0.05
        assert json.loads((out / "result.json").read_text())["budget"]["exact_replays"] < 0.05


LEARNING_ORDER = ("random", "goal-random", "sagg-riac")


def test_a_gp_evaluation_reads_the_7_joint_arms_memory_better_and_changes_no_movement(
    tmp_path: Path,
) -> None:
    """``evaluation_inverse`` is the model of evaluation only: the run's movements are the same
    bits, its errors those of that model on the run's memory. Measured (10 seeds, 2000
    movements, ``benchmarks/sample_efficiency.py``): the gp lowers SAGG-RIAC's error on
    arm7-classic in every seed, by 0.0035 to 0.0080."""
    from sgim.experiment import build
    from sgim.experiment.evaluation import benchmark_errors
    from sgim.inverse import InverseModel

    base = {"env": "arm7-classic", "movements": 2000, "eval_every": 1000}
    for seed in range(3):
        plain, gp = (
            run(RunConfig.from_dict({**base, "seed": seed, **extra}), tmp_path / f"{name}{seed}")
            for name, extra in (
                ("plain", {}),
                ("gp", {"learner_params": {"evaluation_inverse": {"kind": "gp"}}}),
            )
        )
        a = (tmp_path / f"plain{seed}" / "trace.npz").read_bytes()
        assert a == (tmp_path / f"gp{seed}" / "trace.npz").read_bytes()
        assert gp["final"]["mean_error"] < plain["final"]["mean_error"] - 0.002, (seed, gp, plain)
    # its errors are the gp's on the run's memory, with the run's evaluation noise
    with_gp = {"learner_params": {"evaluation_inverse": {"kind": "gp"}}}
    setup = build(RunConfig.from_dict({**base, "seed": 0, "movements": 300, **with_gp}))
    lrn = setup.learner
    while len(lrn.memory) < 300:
        proposal = lrn.ask(1)
        lrn.tell(proposal, setup.env.execute(proposal.actions, setup.env_rng))
    goals = setup.benchmark.goals
    gp_model = InverseModel(kind="gp")
    expected = gp_model.infer(lrn.memory, goals, setup.env.motor_space)
    np.testing.assert_array_equal(lrn.infer(goals), expected)
    errors, _ = benchmark_errors(lrn, setup.env, goals, np.random.default_rng(5))
    reached = setup.env.execute(expected, np.random.default_rng(5)).outcomes
    np.testing.assert_array_equal(errors, np.linalg.norm(goals - reached, axis=1))


def test_a_run_recorded_before_the_evaluation_model_existed_resumes(tmp_path: Path) -> None:
    """``evaluation_inverse = None`` (the learner's own model) is what sgim did before the
    parameter existed (``COMPATIBLE_ADDITIONS``): a record without it resumes, byte-identical."""
    cfg = RunConfig.from_dict(SMALL)
    whole = _run(tmp_path, "whole")
    cut = _cut_without(tmp_path, cfg, "evaluation_inverse")
    gp = RunConfig.from_dict({**SMALL, "learner_params": {"evaluation_inverse": {"kind": "gp"}}})
    with pytest.raises(ConfigError, match="^learner_params.evaluation_inverse: .* without this"):
        run(gp, cut, resume=True)
    run(cfg, cut, resume=True)
    for name in ("trace.npz", "evaluation.csv"):
        assert (cut / name).read_bytes() == (whole / name).read_bytes()


@pytest.mark.parametrize("learner", ["random", "sagg-riac", "sgim-d", "demos-only"])
def test_failed_movements_stay_out_of_memory(tmp_path: Path, learner: str) -> None:
    from sgim.envs.base import Outcomes, Status
    from sgim.experiment import build

    setup = build(RunConfig.from_dict({**SMALL, "learner": learner}))
    lrn, env = setup.learner, setup.env
    for _ in range(30):
        proposal = lrn.ask(4)
        res = env.execute(proposal.actions, setup.env_rng)
        status = np.full(len(proposal), Status.OK, dtype=np.int8)
        status[0] = Status.TIMEOUT  # the first movement of every batch fails
        rest = np.where((status == Status.OK)[:, None], res.outcomes, env.rest_outcome)
        before = len(lrn.memory)
        gamma = lrn.tell(proposal, Outcomes(rest, status))
        assert len(lrn.memory) == before + len(proposal) - 1
        assert not np.any(np.all(lrn.memory.outcomes[before:] == env.rest_outcome, axis=1))
        if not np.isnan(gamma[0]):  # a failed attempt: Sim = -D(g, rest) / D(g, rest) = -1
            assert gamma[0] == -1.0


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("learner", "sagg-riak", "learner: unknown learner 'sagg-riak'"),
        ("env", "armm", "env: unknown environment 'armm'"),
    ],
)
def test_run_config_checks_names_where_it_is_built(field: str, value: str, message: str) -> None:
    """Issue 11: a misspelt learner or environment name fails in ``RunConfig.from_dict``, not
    later in a worker."""
    with pytest.raises(ConfigError, match=message):
        RunConfig.from_dict({field: value})


@pytest.mark.parametrize(
    ("learner", "rod_kind"),
    [
        ("goal-random", "gp"),
        ("sagg-riac", "gp"),
        ("sgim-d", "gp"),
        ("random", "local-linear"),
        ("demos-only", "local-linear"),
    ],
)
def test_the_rods_goal_learners_start_from_its_inverse_model(learner: str, rod_kind: str) -> None:
    """On the fishing rod a goal learner's inverse model is the rod's ``gp`` (width 0.5, noise
    0.04) unless the run names a kind (then the library's model of that kind, with its own
    defaults); other keys override the rod's one by one. Random babbling and demonstrations-only
    keep local-linear, as every learner does on an arm."""
    from sgim.experiment.run_config import build

    def inverse(env: str, params: dict[str, Any]) -> tuple[str, float, float]:
        cfg = RunConfig(env=env, learner=learner, learner_params={"inverse": params})
        inv = build(cfg).learner.params.inverse  # type: ignore[attr-defined]
        return inv.kind, inv.length_scale, inv.noise

    scale, noise = (0.5, 0.04) if rod_kind == "gp" else (1.5, 0.02)
    assert inverse("fishing", {}) == (rod_kind, scale, noise)
    assert inverse("fishing", {"noise": 0.05}) == (rod_kind, scale, 0.05)
    assert inverse("fishing", {"kind": "local-linear"}) == ("local-linear", 1.5, 0.02)
    assert inverse("fishing", {"kind": "gp"}) == ("gp", 1.5, 0.02)
    # the as-written presets name the paper's model: their inputs are what they were
    assert inverse("fishing", {"kind": "reliability", "distinct": False}) == (
        "reliability",
        1.5,
        0.02,
    )
    assert inverse("arm7-classic", {}) == ("local-linear", 1.5, 0.02)


def test_the_rods_inverse_model_reaches_sgim_acts() -> None:
    from sgim.experiment.run_config import build

    teachers = {"A": {"cost": 10.0}}
    cfg = RunConfig(env="fishing", learner="sgim-acts", teacher=teachers)
    inv = build(cfg).learner.params.inverse  # type: ignore[attr-defined]
    assert (inv.kind, inv.length_scale, inv.noise) == ("gp", 0.5, 0.04)


def test_the_rods_inverse_model_is_a_bad_value_named() -> None:
    """A bad ``learner_params.inverse`` on the rod is still named (not hidden by the merge)."""
    from sgim.experiment.run_config import build

    with pytest.raises(ConfigError, match="inverse"):
        build(RunConfig(env="fishing", learner_params={"inverse": 3}))
    with pytest.raises(ConfigError, match="kind"):
        build(RunConfig(env="fishing", learner_params={"inverse": {"kind": "gpp"}}))
