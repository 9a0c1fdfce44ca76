"""SGIM-D and demonstrations-only: schedule, emulation, imitation, resume, and that it helps."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sgim.config import ConfigError
from sgim.envs import make_env
from sgim.envs.rare import RareRegion
from sgim.experiment import RunConfig, build, run
from sgim.experiment.evaluation import benchmark_errors
from sgim.interest import GoalMode
from sgim.learners import LearnerContext, Strategy, make_learner
from sgim.learners.base import Learner, Proposal
from sgim.learners.sgim_d import DemosOnly, SgimD
from sgim.sets.data import default_benchmark, default_teaching
from sgim.teaching.teachers import ScriptedTeacher


def _learner(
    name: str, seed: int = 0, *, env_name: str = "rare", period: int = 150, **params: object
) -> tuple[Learner, RareRegion]:
    env = make_env(env_name)
    ss = np.random.SeedSequence(seed).spawn(2)
    teacher = None
    if name != "sagg-riac":
        teacher = ScriptedTeacher(
            default_teaching(env), np.random.default_rng(ss[1]), period=period
        )
    ctx = LearnerContext(
        env.motor_space, env.outcome_space, env.rest_outcome, np.random.default_rng(ss[0]), teacher
    )
    return make_learner(name, ctx, dict(params)), env  # type: ignore[return-value]


def _drive(
    learner: Learner, env: RareRegion, movements: int, n_max: int = 50, seed: int = 1
) -> list[Proposal]:
    rng = np.random.default_rng(seed)
    done, props = 0, []
    while done < movements:
        p = learner.ask(min(n_max, movements - done))
        assert 1 <= len(p) <= min(n_max, movements - done)
        learner.tell(p, env.execute(p.actions, rng))
        props.append(p)
        done += len(p)
    return props


def _per_movement(props: list[Proposal]) -> tuple[np.ndarray, np.ndarray, list[int]]:
    strategy = np.concatenate([p.strategy for p in props])
    actions = np.concatenate([p.actions for p in props])
    demo_at, m = [], 0
    for p in props:
        demo_at += [m] * len(p.demonstrations)
        m += len(p)
    return strategy, actions, demo_at


@pytest.mark.parametrize("n_max", [50, 3])
def test_schedule_every_period_with_imitation_blocks(n_max: int) -> None:
    learner, env = _learner("sgim-d", period=40, imitations=7, epsilon=0.05)
    assert isinstance(learner, SgimD)
    props = _drive(learner, env, 200, n_max=n_max)
    strategy, actions, demo_at = _per_movement(props)
    assert demo_at == [0, 40, 80, 120, 160]  # demonstrations are not movements
    assert len(strategy) == 200
    assert len(learner.memory) == 200 + 5  # movements + emulated demonstrations
    imitate = np.flatnonzero(strategy == Strategy.IMITATE)
    np.testing.assert_array_equal(imitate, [d + i for d in demo_at for i in range(7)])
    assert set(np.unique(strategy[strategy != Strategy.IMITATE])) <= {
        Strategy.EXPLORE,
        Strategy.LOCAL,
    }
    # imitation blocks come as one batch (or chunks of n_max), never mixed with SAGG-RIAC
    blocks = [len(p) for p in props if p.strategy[0] == Strategy.IMITATE]
    assert blocks == ([7] * 5 if n_max == 50 else [3, 3, 1] * 5)
    demos = [d for p in props for d in p.demonstrations]
    for d, start in zip(demos, demo_at, strict=True):
        block = actions[start : start + 7]
        dev = np.abs(block - d.action)
        assert dev.max() <= 0.05 and dev.max() > 0.02  # uniform noise of half-width eps
        goals = np.concatenate([p.goals for p in props])[start : start + 7]
        np.testing.assert_array_equal(goals, np.repeat(d.outcome[None], 7, axis=0))


def test_imitation_noise_is_uniform_and_clipped_to_the_motor_space() -> None:
    learner, env = _learner("sgim-d", period=1000, imitations=4000, epsilon=0.2)
    p = learner.ask(4000)
    demo = p.demonstrations[0]
    dev = p.actions - demo.action
    assert np.all(np.abs(dev) <= 0.2 + 1e-12)
    assert env.motor_space.contains(p.actions).all()
    free = np.abs(demo.action) < 0.8  # dimensions where clipping cannot happen
    d = dev[:, free]
    assert np.mean(d) == pytest.approx(0.0, abs=0.005)
    assert np.var(d) == pytest.approx(0.2**2 / 3, rel=0.05)
    # at the edge of the motor space the variations are clipped onto it, not dropped
    edge = learner.tutoring.variations(
        np.ones((2000, env.motor_space.dim)), np.random.default_rng(0)
    )
    assert np.all((edge >= 0.8 - 1e-12) & (edge <= 1.0))
    assert np.mean(edge == 1.0) == pytest.approx(0.5, abs=0.03)


def test_emulation_enters_memory_and_the_interest_tree() -> None:
    learner, env = _learner("sgim-d", period=150, imitations=10)
    assert isinstance(learner, SgimD)
    p = learner.ask(50)
    demo = p.demonstrations[0]
    # before any movement: the demonstration is in memory as the learner's own ...
    assert len(learner.memory) == 1
    np.testing.assert_array_equal(learner.memory.actions[0], demo.action)
    np.testing.assert_array_equal(learner.memory.outcomes[0], demo.outcome)
    # ... and y_demo is one goal of the interest model, with the prior competence: empty memory
    # means the rest outcome, so gamma = -min(1, D(y_demo, y_org) / D(y_demo, y_org)) = -1
    assert learner.interest.n_goals == 1
    learner.tell(p, env.execute(p.actions, np.random.default_rng(0)))
    assert learner.interest.n_goals == 11  # + 10 imitation attempts at y_demo
    assert sum(r.n_goals for r in learner.interest.leaves()) == 11
    assert np.all(p.goal_mode == GoalMode.NONE)


@pytest.mark.parametrize(("mode", "expected"), [("prior", -1.0), ("reached", 0.0)])
def test_emulation_competence(mode: str, expected: float) -> None:
    learner, _ = _learner("sgim-d", emulation_competence=mode)
    assert isinstance(learner, SgimD)
    seen: list[float] = []
    interest = learner.interest
    original = interest.update
    interest.update = lambda g, c: (seen.append(float(c)), original(g, c))[1]  # type: ignore[method-assign]
    learner.ask(1)
    assert seen == [expected]


def test_prior_emulation_competence_uses_the_nearest_known_outcome() -> None:
    learner, env = _learner("sgim-d", period=30, imitations=0)
    assert isinstance(learner, SgimD)
    _drive(learner, env, 30)
    seen: list[tuple[np.ndarray, float]] = []
    original = learner.interest.update
    learner.interest.update = (  # type: ignore[method-assign]
        lambda g, c: (seen.append((np.asarray(g), float(c))), original(g, c))[1]
    )
    before = learner.memory.outcomes.copy()
    p = learner.ask(1)
    y = p.demonstrations[0].outcome
    d_c = np.min(np.linalg.norm(before - y, axis=1))
    sim = -min(1.0, d_c / np.linalg.norm(y - env.rest_outcome))
    assert seen[0][1] == pytest.approx(sim if sim <= -0.05 else 0.0)


def test_demos_only_imitates_received_demonstrations() -> None:
    learner, env = _learner("demos-only", period=100, imitations=10, epsilon=0.05)
    assert isinstance(learner, DemosOnly)
    props = _drive(learner, env, 300, n_max=64)
    strategy, actions, demo_at = _per_movement(props)
    assert demo_at == [0, 100, 200]
    assert np.all(strategy == Strategy.IMITATE)
    assert len(learner.memory) == 303
    demos = np.array([d.action for p in props for d in p.demonstrations])
    goals = np.concatenate([p.goals for p in props])
    for m in range(300):
        known = demos[: 1 + m // 100]  # demonstrations received so far
        dist = np.abs(actions[m] - known).max(axis=1)
        assert dist.min() <= 0.05
        k = int(np.argmin(dist))
        np.testing.assert_array_equal(
            goals[m], [d.outcome for p in props for d in p.demonstrations][k]
        )
    # batches stop at the next demonstration
    assert max(len(p) for p in props) == 64
    ends = np.cumsum([len(p) for p in props])
    assert 100 in ends and 200 in ends


def test_learners_need_a_teacher_and_validate_params() -> None:
    env = make_env("arm3")
    ctx = LearnerContext(
        env.motor_space, env.outcome_space, env.rest_outcome, np.random.default_rng(0)
    )
    with pytest.raises(ConfigError, match="needs a teacher"):
        make_learner("sgim-d", ctx)
    ctx2 = LearnerContext(
        env.motor_space,
        env.outcome_space,
        env.rest_outcome,
        np.random.default_rng(0),
        ScriptedTeacher(default_teaching(env), np.random.default_rng(1)),
    )
    with pytest.raises(ConfigError, match="imitations must be >= 0"):
        make_learner("sgim-d", ctx2, {"imitations": -1})
    with pytest.raises(ConfigError, match="epsilon must be in"):
        make_learner("demos-only", ctx2, {"epsilon": 2.0})
    with pytest.raises(ConfigError, match="learner_params.emulation_competence: invalid value"):
        make_learner("sgim-d", ctx2, {"emulation_competence": "maybe"})
    with pytest.raises(ConfigError, match="learner_params.interest"):
        make_learner("demos-only", ctx2, {"interest": {}})


# ----------------------------------------------------------------------------- experiment
RUN = {"env": "rare", "movements": 700, "eval_every": 200, "seed": 5, "teacher": {"period": 90}}


class Interrupt(Exception):
    pass


@pytest.mark.parametrize("learner", ["sgim-d", "demos-only"])
def test_resume_ends_with_identical_trace(tmp_path: Path, learner: str) -> None:
    cfg = RunConfig.from_dict({**RUN, "learner": learner})
    run(cfg, tmp_path / "whole")

    def stop(done: int, total: int, ev: object) -> None:
        if done >= 300:  # checkpoint at 200: mid-period, teacher state and pending demos saved
            raise Interrupt

    with pytest.raises(Interrupt):
        run(cfg, tmp_path / "cut", progress=stop)
    run(cfg, tmp_path / "cut", resume=True)
    for name in ("trace.npz", "evaluation.csv"):
        assert (tmp_path / "cut" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes()
    with np.load(tmp_path / "whole" / "trace.npz") as t:
        np.testing.assert_array_equal(t["demo_movement"], [0, 90, 180, 270, 360, 450, 540, 630])
        assert t["demo_actions"].shape == (8, 5) and t["demo_source"].min() >= 0
        assert t["actions"].shape == (700, 5)
        assert np.sum(t["strategy"] == Strategy.IMITATE) == (700 if learner == "demos-only" else 80)


@pytest.mark.parametrize("task_space", ["small", "large"])
def test_task_space_option_reaches_the_interest_model(task_space: str) -> None:
    cfg = RunConfig.from_dict(
        {**RUN, "learner": "sgim-d", "task_space": task_space, "movements": 200}
    )
    setup = build(cfg)
    assert isinstance(setup.learner, SgimD)
    side = setup.learner.interest.task_space.size
    np.testing.assert_allclose(side, [2.0, 2.0] if task_space == "small" else [40.0, 40.0])
    _drive(setup.learner, setup.env, 200)  # type: ignore[arg-type]
    assert setup.learner.interest.n_goals == 200 + 3  # every movement has a goal, + 3 demos


def test_teacher_params_through_the_run_config() -> None:
    with pytest.raises(ConfigError, match="teacher.period"):
        build(RunConfig.from_dict({**RUN, "learner": "sgim-d", "teacher": {"period": "x"}}))
    with pytest.raises(ConfigError, match="takes no teacher"):
        build(RunConfig.from_dict({**RUN, "learner": "sagg-riac"}))


# ----------------------------------------------------------------------------- learning
def _compare(movements: int, seeds: range, env_name: str = "rare") -> dict[str, np.ndarray]:
    """Final mean benchmark error and coverage of the rare region, per learner and seed."""
    env = make_env(env_name)
    bench = default_benchmark(env)
    rare = env.rare_outcomes.scaled(1.2).contains(bench.goals)  # type: ignore[attr-defined]
    out: dict[str, list[tuple[float, float]]] = {"sagg-riac": [], "sgim-d": []}
    for name in out:
        for seed in seeds:
            learner, _ = _learner(name, seed, env_name=env_name)
            _drive(learner, env, movements, seed=1000 + seed)
            err, _ = benchmark_errors(learner, env, bench.goals, np.random.default_rng(seed))
            cells = bench.cells[rare]
            cov = float(np.isin(cells, bench.grid.index(learner.memory.outcomes)).mean())
            out[name].append((float(err.mean()), cov))
    return {k: np.array(v) for k, v in out.items()}


def test_sgim_d_beats_sagg_riac_on_the_rare_region_cheap() -> None:
    """1500 movements, 3 seeds (measured with the default ``local`` low level: SAGG-RIAC error
    0.026, rare-region coverage 0.64; SGIM-D 0.028 / 0.83. With the ``paper`` low level SAGG-RIAC
    got 0.094 / 0.04: local exploration finds most of the rare region alone, the teacher the rest).
    """
    r = _compare(1500, range(3))
    sagg, sgim = r["sagg-riac"].mean(axis=0), r["sgim-d"].mean(axis=0)
    assert sgim[0] < 1.25 * sagg[0]  # mean benchmark error: no worse than SAGG-RIAC's
    assert sgim[1] > sagg[1] + 0.1  # coverage of the rare region's benchmark cells


@pytest.mark.slow
def test_sgim_d_beats_sagg_riac_on_the_hidden_rare_region() -> None:
    """``rare-hidden``, 3000 movements, 5 seeds (measured: SAGG-RIAC error 0.082, coverage of the
    square's cells 0.16 (one seed of five found it); SGIM-D 0.028 / 0.90). On ``rare`` the
    default low level finds the square alone (coverage 0.92 against SGIM-D's 0.94 at 3000), so
    the contrast is tested where the square is hidden."""
    r = _compare(3000, range(5), "rare-hidden")
    sagg, sgim = r["sagg-riac"].mean(axis=0), r["sgim-d"].mean(axis=0)
    assert sgim[0] < 0.6 * sagg[0]
    assert sgim[1] > sagg[1] + 0.3
    assert np.sum(r["sgim-d"][:, 1] > r["sagg-riac"][:, 1]) >= 4  # paired by seed


def test_sgim_d_finds_the_hidden_square_that_sagg_riac_misses() -> None:
    """``rare-hidden``, 1500 movements, 3 seeds (measured: SAGG-RIAC error 0.095, coverage of the
    hidden square's cells 0 in every seed; SGIM-D 0.039 / 0.64): the setting of the teachers
    preset, where a demonstration is the only way in."""
    r = _compare(1500, range(3), "rare-hidden")
    sagg, sgim = r["sagg-riac"], r["sgim-d"]
    assert np.all(sagg[:, 1] == 0.0)
    assert np.all(sgim[:, 1] > 0.3)
    assert sgim[:, 0].mean() < 0.6 * sagg[:, 0].mean()
