"""Teachers that are not omniscient, and the active learner SGIM-ACTS (docs/sgim_acts.md)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sgim.competence import competence
from sgim.config import ConfigError
from sgim.envs import make_env
from sgim.experiment import RunConfig, build, run
from sgim.interest import GoalMode
from sgim.learners.base import Proposal, Strategy
from sgim.learners.sgim_acts import Kind, SgimActs, choose_pair, leaf_index, strategy_interest
from sgim.memory import Memory
from sgim.sets.data import BenchmarkSet, GridCells, TeachingSet, default_benchmark
from sgim.spaces import Box
from sgim.sweep.preset import PRESETS, teacher_set
from sgim.teaching.factory import make_teacher, make_teachers
from sgim.teaching.teachers import Knowledge, ScriptedTeacher

N_A = 3


def _teaching() -> TeachingSet:
    grid = GridCells(Box.cube(2), (4, 4))
    outcomes = np.array([[-0.75, -0.75], [0.25, 0.25], [0.75, -0.25]])
    actions = np.linspace(-0.5, 0.5, 3 * N_A).reshape(3, N_A)
    return TeachingSet(actions, outcomes, grid.index(outcomes), grid, np.zeros(3))


def _teacher(seed: int = 0, **knowledge: object) -> ScriptedTeacher:
    k = Knowledge(motor_space=Box.cube(N_A), **knowledge)  # type: ignore[arg-type]
    return ScriptedTeacher(_teaching(), np.random.default_rng(seed), knowledge=k)


EMPTY = Memory(N_A, 2)


# ----------------------------------------------------------------------------- teachers
def test_noisy_teacher_adds_gaussian_noise_of_the_given_sd() -> None:
    t = _teacher(noise_sd=0.1)
    demos = [t.request(np.array([0.2, 0.2]), EMPTY) for _ in range(4000)]
    dev = np.array([d.action for d in demos if d is not None]) - _teaching().actions[1]
    assert dev.shape == (4000, N_A)
    assert np.std(dev) == pytest.approx(0.1, rel=0.04)
    assert abs(np.mean(dev)) < 0.005
    np.testing.assert_array_equal(demos[0].outcome, [0.25, 0.25])  # type: ignore[union-attr]
    exact = _teacher().request(np.array([0.2, 0.2]), EMPTY)
    assert exact is not None and exact.action is not None
    np.testing.assert_array_equal(exact.action, _teaching().actions[1])


def test_noisy_actions_are_clipped_to_the_motor_space() -> None:
    t = _teacher(noise_sd=5.0)
    a = np.array([t.request(np.zeros(2), EMPTY).action for _ in range(200)])  # type: ignore[union-attr]
    assert np.all(np.abs(a) <= 1.0) and np.mean(np.abs(a) == 1.0) > 0.5


def test_specialist_knows_its_region_and_answers_elsewhere_with_its_nearest_known() -> None:
    upper = ((np.array([0.0, -1.0]), np.array([1.0, 1.0])),)
    t = _teacher(region=tuple(Box(lo, hi) for lo, hi in upper))
    np.testing.assert_array_equal(t.sources, [1, 2])  # y0 >= 0 only
    far = t.request(np.array([-0.8, -0.8]), EMPTY)  # nearest of all would be demo 0
    assert far is not None and far.source == 1 and far.outcome.tolist() == [0.25, 0.25]
    near = t.request(np.array([0.7, -0.3]), EMPTY)
    assert near is not None and near.source == 2
    np.testing.assert_array_equal(near.request, [0.7, -0.3])
    assert {t.demonstrate(EMPTY).source for _ in range(50)} == {1, 2}  # type: ignore[union-attr]
    with pytest.raises(ValueError, match="none of the teacher's demonstrations"):
        _teacher(region=(Box([0.9, 0.9], [1.0, 1.0]),))


def test_outcome_only_teacher_gives_no_action() -> None:
    t = _teacher(outcome_only=True)
    d = t.request(np.array([0.7, -0.2]), EMPTY)
    assert d is not None and d.action is None and d.outcome.tolist() == [0.75, -0.25]
    assert not t.gives_actions
    env = make_env("rare")
    with pytest.raises(ConfigError, match="teacher.outcome_only: sgim-d imitates"):
        make_teacher("sgim-d", {"outcome_only": True}, env, np.random.default_rng(0))


def test_budget_then_refusal_and_state() -> None:
    t = _teacher(budget=2, cost=7.5)
    assert t.cost == 7.5
    assert t.request(np.zeros(2), EMPTY) is not None
    saved = t.state()
    assert t.demonstrate(EMPTY) is not None
    assert t.request(np.zeros(2), EMPTY) is None and t.demonstrate(EMPTY) is None
    assert not t.available and t.given == 2
    t.load_state(saved)
    assert t.available and t.given == 1


def test_make_teachers_from_the_teacher_table() -> None:
    env = make_env("rare")
    ts = make_teachers(teacher_set(0.33, cost=20.0), env, np.random.default_rng(0))
    assert list(ts) == ["A", "B", "C"]
    assert [t.cost for t in ts.values()] == [20.0, 20.0, 20.0]
    assert [t.gives_actions for t in ts.values()] == [True, True, False]
    a = ts["A"].request(np.array([0.8, 0.0]), Memory(5, 2))
    assert a is not None and a.outcome[0] <= 0.33  # A answers from its half
    with pytest.raises(ConfigError, match="teacher.B: noise_sd must be >= 0"):
        make_teachers({"B": {"noise_sd": -1.0}}, env, np.random.default_rng(0))
    with pytest.raises(ConfigError, match="teacher.A: region: none of"):
        make_teachers({"A": {"region": [[[5, 5], [6, 6]]]}}, env, np.random.default_rng(0))
    with pytest.raises(ConfigError, match="named teachers"):
        make_teachers({}, env, np.random.default_rng(0))


# ----------------------------------------------------------------------------- interest
def test_strategy_interest_formula_on_a_constructed_sequence() -> None:
    d, c = np.array([0.5, 0.0, 0.1, 0.2]), np.array([10.0, 10.0, 30.0, 10.0])
    assert strategy_interest(d, c, 3) == pytest.approx(0.3 / 50)
    assert strategy_interest(d, c, 10) == pytest.approx(0.8 / 60)
    assert np.isnan(strategy_interest(d[:0], c[:0], 3))


def _acts(seed: int = 0, cost: float = 20.0, **params: object) -> SgimActs:
    cfg = RunConfig.from_dict(
        {
            "env": "rare",
            "learner": "sgim-acts",
            "teacher": teacher_set(0.33, cost=cost),
            "learner_params": dict(params),
            "seed": seed,
        }
    )
    learner = build(cfg).learner
    assert isinstance(learner, SgimActs)
    return learner


def test_interest_matrix_from_recorded_episodes() -> None:
    learner = _acts(window=2, window_of="pair")
    labels = [learner.strategy_label(s) for s in range(len(learner.strategies))]
    assert labels == [
        "autonomous",
        "mimicry A",
        "emulation A",
        "mimicry B",
        "emulation B",
        "emulation C",
    ]
    assert np.all(np.isinf(learner.interests()))  # nothing tried: each strategy once first
    g = np.array([0.5, 0.0])
    for delta, cost in ((0.4, 10.0), (0.1, 10.0), (0.3, 30.0)):
        learner.record_episode(g, 0, delta, cost)
    learner.record_episode(g, 1, 0.6, 30.0)
    interest = learner.interests()
    assert interest.shape == (6, 1)  # one region: the tree has not split
    assert interest[0, 0] == pytest.approx(0.4 / 40)  # window 2: the last two episodes
    assert interest[1, 0] == pytest.approx(0.02)
    assert np.isinf(interest[2:]).all()
    learner.refused[0] = True  # A is out of budget: its strategies are unavailable
    assert np.all(learner.interests()[1:3] == 0.0)


def test_leaf_index_routes_like_the_tree() -> None:
    space = Box.cube(2)
    low = np.array([[-1.0, -1.0], [0.0, -1.0]])
    high = np.array([[0.0, 1.0], [1.0, 1.0]])
    goals = np.array([[0.0, 0.5], [1e-9, 0.5], [-1.0, -1.0], [3.0, 0.0]])
    np.testing.assert_array_equal(leaf_index(goals, low, high, space), [0, 1, 0, 1])


def test_choice_frequencies_follow_fixed_interests() -> None:
    rng = np.random.default_rng(7)
    interest = np.array([[0.1, 0.3], [0.6, 0.0]])
    n = 20000
    counts = np.zeros((2, 2))
    for _ in range(n):
        counts[choose_pair(interest, rng)] += 1
    # binomial sd at n = 20000 is <= 0.0035: 4 sd
    np.testing.assert_allclose(counts / n, interest, atol=0.014)
    assert counts[1, 1] == 0
    inf = np.array([0.5, np.inf, 0.0, np.inf])
    picks = np.bincount([choose_pair(inf, rng)[0] for _ in range(4000)], minlength=4)
    assert picks[0] == picks[2] == 0 and abs(picks[1] / 4000 - 0.5) < 0.04
    zero = np.bincount([choose_pair(np.zeros(3), rng)[0] for _ in range(3000)], minlength=3)
    np.testing.assert_allclose(zero / 3000, 1 / 3, atol=0.04)


def test_random_share_and_inverse_cost_weights() -> None:
    learner = _acts(cost=90.0)
    w = learner.random_weights()
    np.testing.assert_allclose(w, [1 / 10] + [1 / 100] * 5)


# ----------------------------------------------------------------------------- behaviour
def _drive(learner: SgimActs, movements: int, seed: int = 1) -> None:
    env = make_env("rare")
    rng = np.random.default_rng(seed)
    done = 0
    while done < movements:
        p = learner.ask(min(50, movements - done))
        learner.tell(p, env.execute(p.actions, rng))
        done += len(p)


def test_episodes_and_demonstrations_are_consistent() -> None:
    learner = _acts(cost=20.0, imitations=4)
    env = make_env("rare")
    rng = np.random.default_rng(1)
    props: list[Proposal] = []
    while sum(len(p) for p in props) < 400:
        p = learner.ask(50)
        learner.tell(p, env.execute(p.actions, rng))
        props.append(p)
    given = sum(t.given for t in learner.teachers)
    demos = [d for p in props for d in p.demonstrations]
    assert len(demos) == given > 0
    mimicry = [learner.strategies[k][0] == Kind.MIMICRY for k in learner.ep_strategy]
    assert len(learner.memory) == 400 + sum(mimicry)  # + the mimicked demonstrations
    assert np.all(learner.ep_delta >= 0)
    social = learner.ep_strategy > 0
    n_social = int(social.sum())
    assert n_social == given
    np.testing.assert_allclose(learner.ep_cost[social], 4 + 20.0)
    np.testing.assert_allclose(learner.ep_cost[~social], 4.0)
    for d in demos:  # C's demonstrations are outcome-only
        assert (d.action is None) == (d.teacher == 2)
        assert d.request is not None


def test_requests_on_rare_concentrate_on_the_specialist_of_the_rare_region() -> None:
    """Two specialists: A knows y0 <= 0.33 (with the isolated square), B the rest; 4 seeds."""
    teachers = {k: v for k, v in teacher_set(0.33, cost=20.0).items() if k != "C"}
    to_a_rare, to_a_far = [], []
    for seed in (5, 6, 7, 8):
        cfg = RunConfig.from_dict(
            {"env": "rare", "learner": "sgim-acts", "teacher": teachers, "seed": seed}
        )
        learner = build(cfg).learner
        assert isinstance(learner, SgimActs)
        _drive(learner, 3000)
        kinds = np.array([learner.strategies[k] for k in learner.ep_strategy])
        social = kinds[:, 0] != Kind.AUTONOMOUS
        g = learner.ep_goal
        rare = social & (g[:, 0] < -0.3) & (g[:, 1] < -0.1)  # the square (-0.7..-0.4, -0.5..-0.2)
        far = social & (g[:, 0] > 0.33)  # B's half
        to_a_rare += list(kinds[rare, 1] == 0)
        to_a_far += list(kinds[far, 1] == 0)
    # measured: 55 requests about the rare square, 67 % to A; 152 in B's half, 24 % to A
    assert len(to_a_rare) >= 40 and len(to_a_far) >= 40
    assert np.mean(to_a_rare) >= 0.6
    assert np.mean(to_a_far) <= 0.35


@pytest.mark.parametrize(
    ("cut", "variant"),
    [
        (300, {}),
        (450, {}),
        (450, {"choice": "region", "window_of": "region", "progress_at": "shown"}),
        (450, {"teacher_choice": "answers"}),
    ],
)
def test_same_seed_same_run_and_resume_is_byte_identical(
    tmp_path: Path, cut: int, variant: dict[str, str]
) -> None:
    d = {
        "env": "rare",
        "learner": "sgim-acts",
        "teacher": teacher_set(0.33, cost=20.0),
        "learner_params": {"imitations": 7, **variant},
        "movements": 600,
        "eval_every": 150,
        "seed": 2,
    }
    cfg = RunConfig.from_dict(d)
    run(cfg, tmp_path / "a")
    run(cfg, tmp_path / "b")
    a = (tmp_path / "a" / "trace.npz").read_bytes()
    assert a == (tmp_path / "b" / "trace.npz").read_bytes()
    other = RunConfig.from_dict({**d, "seed": 3})
    run(other, tmp_path / "c")
    assert a != (tmp_path / "c" / "trace.npz").read_bytes()

    class Stop(Exception):
        pass

    def stop(done: int, total: int, ev: object) -> None:
        if done >= cut:
            raise Stop

    with pytest.raises(Stop):
        run(cfg, tmp_path / "cut", progress=stop)
    run(cfg, tmp_path / "cut", resume=True)
    for name in ("trace.npz", "evaluation.csv"):
        assert (tmp_path / "cut" / name).read_bytes() == (tmp_path / "a" / name).read_bytes()
    with np.load(tmp_path / "a" / "trace.npz") as t:
        assert len(t["demo_movement"]) > 0
        assert np.isnan(t["demo_actions"][t["demo_teacher"] == 2]).all()


def test_state_version_is_checked() -> None:
    learner = _acts()
    state = learner.state()
    state["version"] = 99
    with pytest.raises(ValueError, match="state version must be 1, 2 or 3"):
        learner.load_state(state)


def test_a_version_1_state_loads_with_the_goal_as_probe() -> None:
    learner = _acts()
    _drive(learner, 37)  # inside an episode
    assert np.isfinite(learner.cur_goal).all()
    state = learner.state()
    state["version"] = 1
    del state["episode"]["probe"]
    other = _acts()
    other.load_state(state)
    np.testing.assert_array_equal(other.cur_probe, learner.cur_goal)


def test_a_version_2_state_loads_with_nothing_shown() -> None:
    """Before ``teacher_choice`` (version 2) no shown outcomes were kept: none is then known, and
    the learner goes on as the default does (which never reads them)."""
    learner = _acts(cost=1.0)
    _drive(learner, 300)
    assert len(learner.shown_teacher) > 0
    state = learner.state()
    state["version"] = 2
    del state["shown_outcome"], state["shown_teacher"]
    other = _acts(cost=1.0)
    other.load_state(state)
    assert other.shown_outcome.shape == (0, 2) and other.shown_teacher.shape == (0,)
    for _ in range(40):
        pa, pb = learner.ask(50), other.ask(50)
        np.testing.assert_array_equal(pa.actions, pb.actions)
        out = make_env("rare").execute(pa.actions, np.random.default_rng(0))
        learner.tell(pa, out)
        other.tell(pb, out)


def test_region_window_uses_the_regions_last_episodes() -> None:
    """``window_of = region`` (the default): I(s, R) over the episodes of s among R's last
    ``window``."""
    learner = _acts(window=2)
    g = np.array([0.5, 0.0])
    learner.record_episode(g, 0, 0.4, 10.0)
    learner.record_episode(g, 1, 0.6, 30.0)
    learner.record_episode(g, 0, 0.1, 10.0)
    interest = learner.interests()[:, 0]
    assert interest[0] == pytest.approx(0.1 / 10)  # the 0.4 left the region's window
    assert interest[1] == pytest.approx(0.6 / 30)
    learner.record_episode(g, 0, 0.2, 10.0)
    interest = learner.interests()[:, 0]
    assert interest[0] == pytest.approx(0.3 / 20)
    assert interest[1] == 0.0  # tried, but not among the region's last two: no interest
    assert np.isinf(interest[2:]).all()  # never tried anywhere
    pair = _acts(window=2, window_of="pair")  # the pair's own last two, however old
    for s, d, c in ((0, 0.4, 10.0), (1, 0.6, 30.0), (0, 0.1, 10.0), (0, 0.2, 10.0)):
        pair.record_episode(g, s, d, c)
    assert pair.interests()[1, 0] == pytest.approx(0.6 / 30)


def test_region_choice_goal_from_the_tree_strategy_from_its_interest(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """``choice = region``: the goal (and its mode) is SAGG-RIAC's ``InterestModel.sample``; the
    strategy ∝ I(s, R(g)), autonomous where every I is 0; random goals keep the random share's
    strategy rule (``random_strategy``)."""
    learner = _acts(choice="region", window=1, window_of="pair")
    g = np.array([0.5, 0.0])
    for s, d in enumerate([0.1, 0.3, 0.0, 0.0, 0.0, 0.0]):
        learner.record_episode(g, s, d, 10.0)
    picked = np.array([0.2, -0.1])
    monkeypatch.setattr(
        learner.sagg.interest, "sample", lambda rng: (picked.copy(), GoalMode.LOW_COMPETENCE)
    )
    n = 4000
    choices = [learner._choose() for _ in range(n)]
    for _, goal, mode in choices[:50]:
        np.testing.assert_array_equal(goal, picked)  # the tree's goal, not one drawn here
        assert mode == GoalMode.LOW_COMPETENCE
    picks = np.bincount([c[0] for c in choices], minlength=6) / n
    np.testing.assert_allclose(picks, [0.25, 0.75, 0, 0, 0, 0], atol=0.03)
    for s in (0, 1):
        learner.record_episode(g, s, 0.0, 10.0)
    assert {learner._choose()[0] for _ in range(200)} == {0}  # no interest: own means
    monkeypatch.setattr(learner.sagg.interest, "sample", lambda rng: (picked, GoalMode.RANDOM))
    picks = np.bincount([learner._choose()[0] for _ in range(n)], minlength=6) / n
    w = np.array([1 / 10] + [1 / 30] * 5)  # ∝ 1/c̄ at cost 20
    np.testing.assert_allclose(picks, w / w.sum(), atol=0.02)
    by_interest = _acts(choice="region", random_strategy="interest", window=1, window_of="pair")
    for s, d in enumerate([0.1, 0.3, 0.0, 0.1, 0.0, 0.0]):
        by_interest.record_episode(g, s, d, 10.0)
    monkeypatch.setattr(by_interest.sagg.interest, "sample", lambda rng: (picked, GoalMode.RANDOM))
    picks = np.bincount([by_interest._choose()[0] for _ in range(n)], minlength=6) / n
    np.testing.assert_allclose(picks, [0.2, 0.6, 0, 0.2, 0, 0], atol=0.03)


def test_zero_interest_never_chooses_a_teacher_that_refused() -> None:
    learner = _acts(interest={"mode_probabilities": [1.0, 0.0, 0.0]})
    g = np.array([0.5, 0.0])
    for s in range(6):
        learner.record_episode(g, s, 0.0, 10.0)
    learner.refused[0] = True  # A: mimicry A and emulation A unavailable
    picks = np.bincount([learner._choose()[0] for _ in range(3000)], minlength=6) / 3000
    assert picks[1] == picks[2] == 0.0
    np.testing.assert_allclose(picks[[0, 3, 4, 5]], 0.25, atol=0.035)


def test_answers_choose_the_teacher_whose_shown_outcomes_are_nearest_the_goal() -> None:
    """``teacher_choice = answers``: of the teachers offering the chosen kind, the one whose
    shown outcomes come nearest to the goal; one not heard yet first; refused ones never."""
    learner = _acts(teacher_choice="answers")
    # strategies: 0 autonomous, 1 mimicry A, 2 emulation A, 3 mimicry B, 4 emulation B,
    # 5 emulation C
    learner.shown_outcome = np.array([[0.0, 0.0], [0.2, 0.0], [0.8, 0.0], [0.1, 0.05]])
    learner.shown_teacher = np.array([0, 0, 1, 2])
    g = np.array([0.1, 0.0])
    assert learner.answering_teacher(3, g) == 1  # mimicry: A (0.1 away) over B (0.7)
    assert learner.answering_teacher(4, np.array([0.1, 0.05])) == 5  # emulation: C shows it
    assert learner.answering_teacher(2, np.array([0.75, 0.0])) == 4  # emulation near B's
    assert learner.answering_teacher(0, g) == 0
    learner.refused[2] = True  # C out of budget
    assert learner.answering_teacher(4, np.array([0.1, 0.05])) == 2
    learner.shown_teacher = np.array([0, 0, 0, 0])  # B has shown nothing yet: asked first
    assert learner.answering_teacher(1, g) == 3


def test_answers_choose_a_kind_by_interest_and_its_teacher_by_answers() -> None:
    """With ``answers`` the interest is per kind (episodes of all its teachers pooled, held by
    the kind's first strategy); a choice draws a kind (random share: ``∝ 1/c̄``), then the
    answering teacher; a refused teacher leaves its kind to the others."""
    learner = _acts(teacher_choice="answers", interest={"mode_probabilities": [0.5, 0.5, 0.0]})
    assert learner.kind_rep.tolist() == [0, 1, 2, 1, 2, 2]
    learner.shown_outcome = np.array([[-0.5, 0.0], [0.5, 0.0], [0.0, 0.9]])
    learner.shown_teacher = np.array([0, 1, 2])
    g = np.array([0.5, 0.0])
    for st, delta in enumerate([0.0, 0.0, 0.0, 0.3, 0.0, 0.0]):
        learner.record_episode(g, st, delta, 10.0)
    interest = learner.interests()
    assert interest[1].max() > 0 and np.all(interest[[3, 4, 5]] == 0)  # mimicry B's, pooled
    np.testing.assert_allclose(learner.random_weights(), [1 / 10, 1 / 30, 1 / 30, 0, 0, 0])
    kinds, modes = [], set()
    for _ in range(3000):
        st, goal, mode = learner._choose()
        kind = learner.strategies[st][0]
        assert st == learner.answering_teacher(int(learner.kind_rep[st]), goal)
        modes.add(int(mode))
        if mode == GoalMode.RANDOM:
            kinds.append(int(kind))
    share = np.bincount(kinds, minlength=3) / len(kinds)
    np.testing.assert_allclose(share, [0.6, 0.2, 0.2], atol=0.05)
    assert modes == {int(GoalMode.INTEREST), int(GoalMode.RANDOM)}
    learner.refused[0] = True  # A: its kinds go on through B and C
    assert learner._available().tolist() == [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
    assert learner.answering_teacher(1, np.array([-0.5, 0.0])) == 3


def test_answers_weigh_a_random_kind_by_the_cost_of_the_teacher_asked() -> None:
    """The random share's ``1/c̄`` of a kind is that of the teacher the answers would ask for the
    goal: A cheap but refused, B dear (1000): both social kinds are then asked of B (nearer than
    C) and weighed at its cost."""
    learner = _acts(teacher_choice="answers")
    learner.teachers[1].cost = 1000.0  # type: ignore[misc]
    learner.shown_outcome = np.array([[-0.5, 0.0], [0.5, 0.0], [0.0, 0.9]])
    learner.shown_teacher = np.array([0, 1, 2])
    g = np.array([-0.5, 0.0])  # A's answers nearest
    np.testing.assert_allclose(learner.random_weights(g)[:3], [1 / 10, 1 / 30, 1 / 30])
    learner.refused[0] = True
    np.testing.assert_allclose(learner.random_weights(g)[:3], [1 / 10, 1 / 1010, 1 / 1010])


def test_shown_progress_is_measured_at_the_demonstrated_outcome() -> None:
    """``progress_at = shown``: a social episode's Δ is the competence its own movements gain at
    the outcome the teacher showed (the demonstration itself is not counted)."""
    learner = _acts(progress_at="shown", imitations=3, cost=20.0)
    env = make_env("rare")
    rng = np.random.default_rng(3)
    rest, eps = learner.sagg.rest_outcome, learner.params.eps_sim
    checked = 0
    while checked < 3 and len(learner.ep_delta) < 300:
        before_memory = learner.memory.outcomes.copy()
        p = learner.ask(50)
        r = env.execute(p.actions, rng)
        learner.tell(p, r)
        if p.demonstrations and p.strategy[0] == Strategy.IMITATE and len(p) == 3:
            shown = p.demonstrations[0].outcome
            np.testing.assert_array_equal(learner.cur_probe, np.full(2, np.nan))  # episode over
            before = -1.0  # an empty memory (module docstring)
            if len(before_memory):
                d2 = np.sum((before_memory - shown) ** 2, axis=1)
                before = float(competence(shown, before_memory[np.argmin(d2)], rest, eps_sim=eps))
            at = np.broadcast_to(shown, r.outcomes.shape)
            own = float(competence(at, r.outcomes, rest, eps_sim=eps).max())
            assert learner.ep_delta[-1] == pytest.approx(max(before, own) - before)
            checked += 1
    assert checked == 3


def test_teachers_preset_conditions() -> None:
    assert PRESETS["teachers-rare"].env == "rare"
    assert PRESETS["teachers-fishing"].env == "fishing"
    p = PRESETS["teachers"]
    assert p.env == "rare-hidden" and p.seeds == 10 and p.movements == 5000
    cfg = {c.condition: c.config for c in p.replace(seeds=1).run_specs()}
    a = cfg["sgim-d-A-small"]
    assert a.learner == "sgim-d" and a.teacher["region"] == [[[-1e9, -1e9], [0.35, 1e9]]]
    assert a.teacher["period"] == 150
    acts = cfg["sgim-acts-large"]
    assert list(acts.teacher) == ["A", "B", "C"] and acts.teacher["B"]["noise_sd"] == 0.1
    assert {t["cost"] for t in acts.teacher.values()} == {500.0}
    assert cfg["sagg-riac-small"].teacher == {}
    assert cfg["sgim-d-small"].teacher == {"period": 150}
    with pytest.raises(ConfigError, match="variants.x"):
        p.replace(variants={"x": {"teacher": {}}})


# ----------------------------------------------------------------------------- claims C7, C8
def _fake(
    root: Path,
    label: str,
    learner: str,
    k: int,
    err: float,
    trace: dict[str, np.ndarray],
    teacher: dict[str, Any],
    space: str = "small",
) -> None:
    from sgim.experiment.evaluation import EVALUATION_COLUMNS
    from sgim.io import atomic_savez, atomic_write_json

    d = root / "runs" / f"{label}-{space}" / f"seed-{k}"
    cfg = RunConfig.from_dict(
        {
            "env": "rare",
            "learner": learner,
            "teacher": teacher,
            "seed": k,
            "movements": 2000,
            "task_space": space,
        }
    )
    atomic_write_json(d / "config.json", {"config": cfg.to_dict()})
    rows = [[0, 1.0, 1.0, 1.0, 1.0, 0.0, 0], [2000, err, err, err, err, 0.5, 0]]
    (d / "evaluation.csv").write_text(
        ",".join(EVALUATION_COLUMNS) + "\n" + "".join(",".join(map(str, r)) + "\n" for r in rows)
    )
    atomic_savez(d / "trace.npz", {"outcomes": np.zeros((2000, 2)), **trace})
    atomic_write_json(d / "result.json", {"timing_s": {}})


def _claims(
    tmp: Path, acts_demos: int, acts_err: float, to_right: float, large_to_right: float = -1.0
) -> dict[str, object]:
    """Fake SGIM-D and SGIM-ACTS runs in the small space (and, with ``large_to_right >= 0``,
    SGIM-ACTS runs in the large one sending that share of requests to the right specialist)."""
    from sgim.analysis.claims import StatsOptions, evaluate_claims
    from sgim.sweep import load_runs

    g = np.random.default_rng(0)
    ts = teacher_set(0.33)
    for k in range(5):
        n = 34
        _fake(
            tmp,
            "sgim-d-A",
            "sgim-d",
            k,
            0.05 + 0.002 * g.standard_normal(),
            {"demo_movement": np.arange(n) * 150},
            {"region": ts["A"]["region"]},
        )
        m = acts_demos + k % 2
        req = np.c_[np.where(np.arange(m) % 2 == 0, -0.5, 0.7), np.zeros(m)]
        right = np.where(req[:, 0] <= 0.33, 0, 1)
        wrong = g.random(m) > to_right
        teacher = np.where(wrong, 2, right)
        trace = {
            "demo_movement": np.linspace(1000, 1900, m).astype(np.int64),
            "demo_request": req,
            "demo_teacher": teacher,
        }
        _fake(tmp, "sgim-acts", "sgim-acts", k, acts_err + 0.002 * g.standard_normal(), trace, ts)
        if large_to_right >= 0:
            wrong = g.random(m) > large_to_right
            trace = {**trace, "demo_teacher": np.where(wrong, 2, right)}
            _fake(tmp, "sgim-acts", "sgim-acts", k, acts_err, trace, ts, space="large")
    claims = evaluate_claims(
        load_runs(tmp), make_bench(), np.random.default_rng(1), StatsOptions(n_boot=200)
    )
    return {c.id: c for c in claims}


def make_bench() -> BenchmarkSet:
    return default_benchmark(make_env("rare"))


def test_claims_c7_c8_on_constructed_runs(tmp_path: Path) -> None:
    good = _claims(tmp_path / "good", acts_demos=12, acts_err=0.051, to_right=0.95)
    c7, c8 = good["C7"], good["C8"]
    assert c7.verdict == "held", c7.summary  # type: ignore[attr-defined]
    assert c7.numbers["best_small"] == "sgim-d-A"  # type: ignore[attr-defined]
    assert c8.verdict == "held", c8.summary  # type: ignore[attr-defined]
    bad = _claims(tmp_path / "bad", acts_demos=30, acts_err=0.07, to_right=0.4)
    assert bad["C7"].verdict == "not held"  # type: ignore[attr-defined]
    assert bad["C8"].verdict == "not held"  # type: ignore[attr-defined]
    assert bad["C8"].numbers["share_A"] < 0.7  # type: ignore[attr-defined]
    # judged in each task space: right in the small space, wrong in the large one: not held
    mixed = _claims(tmp_path / "mixed", 12, 0.051, to_right=0.95, large_to_right=0.4)
    c8 = mixed["C8"]
    assert c8.verdict == "not held", c8.summary  # type: ignore[attr-defined]
    assert c8.numbers["share_A"] > 0.9 > 0.6 > c8.numbers["share_A_large"]  # type: ignore[attr-defined]
    assert "small: " in c8.summary and "large: " in c8.summary  # type: ignore[attr-defined]
    both = _claims(tmp_path / "both", 12, 0.051, to_right=0.95, large_to_right=0.95)
    assert both["C8"].verdict == "held"  # type: ignore[attr-defined]


@pytest.mark.parametrize("mode", ["cost", "interest"])
def test_random_share_strategy_frequencies(mode: str) -> None:
    """Random goals only (mode probabilities 0, 1, 0): the strategy ∝ 1/c̄ or ∝ I(s, R(g))."""
    learner = _acts(
        cost=90.0,
        window_of="pair",
        random_strategy=mode,
        interest={"mode_probabilities": [0.0, 1.0, 0.0]},
    )
    g = np.array([0.5, 0.0])
    deltas = [0.1, 0.2, 0.0, 0.3, 0.0, 0.1]  # per strategy, one episode each, cost 100
    for s, d in enumerate(deltas):
        learner.record_episode(g, s, d, 100.0)
    n = 6000
    picks = np.bincount([learner._choose()[0] for _ in range(n)], minlength=6) / n
    if mode == "cost":
        w = np.array([1 / 10] + [1 / 100] * 5)
    else:
        w = np.array(deltas) / 100
    np.testing.assert_allclose(picks, w / w.sum(), atol=0.02)


def test_f5_data_from_a_real_run(tmp_path: Path) -> None:
    from sgim.analysis.figures import f5_data, movement_strategies
    from sgim.sweep import load_runs

    cfg = RunConfig.from_dict(
        {
            "env": "rare",
            "learner": "sgim-acts",
            "teacher": teacher_set(0.33, cost=20.0),
            "movements": 1000,
            "eval_every": 500,
            "seed": 4,
        }
    )
    run(cfg, tmp_path / "runs" / "sgim-acts-small" / "seed-0")
    (rec,) = load_runs(tmp_path)
    idx, labels = movement_strategies(rec)
    assert labels[:3] == ["autonomous", "mimicry A", "emulation A"] and len(labels) == 7
    t = rec.trace
    n_demo = len(t["demo_movement"])
    # every demonstration is followed by its 10-movement block, tagged with its teacher
    for m, teacher in zip(t["demo_movement"], t["demo_teacher"], strict=True):
        block = idx[m : m + 10]
        assert np.all((block - 1) // 2 == teacher), (m, block)
    assert np.sum(idx > 0) == 10 * n_demo
    data = f5_data([rec])
    assert data is not None and data["space"] == "small"
    for parts in data["shares"].values():
        total = np.sum(list(parts.values()), axis=0)
        np.testing.assert_allclose(total, 1.0)  # shares of each 500-movement bin
    mv, err, demos = data["curves"]["sgim-acts"]
    np.testing.assert_array_equal(mv, [0, 500, 1000])
    assert demos[0, -1] == n_demo and err.shape == (1, 3)


def test_result_json_names_the_teachers_that_ran_out_of_budget(tmp_path: Path) -> None:
    """A teacher whose budget is spent refuses the next request; the finished run's
    ``result.json`` names it (``learner.refused_teachers``), and ``sgim show`` says so."""
    import json
    import subprocess
    import sys

    ts = teacher_set(0.33, cost=20.0)
    ts = {"C": ts["C"], "B": ts["B"], "A": {**ts["A"], "budget": 2}}  # given out of name order
    cfg = RunConfig.from_dict(
        {
            "env": "rare",
            "learner": "sgim-acts",
            "teacher": ts,
            "learner_params": {"imitations": 7},
            "movements": 600,
            "eval_every": 600,
            "seed": 2,
        }
    )
    run(cfg, tmp_path / "a")
    result = json.loads((tmp_path / "a" / "result.json").read_text())
    assert result["learner"] == {"teachers": ["A", "B", "C"], "refused_teachers": [0]}
    with np.load(tmp_path / "a" / "trace.npz") as t:
        assert int(np.sum(t["demo_teacher"] == 0)) == 2  # its two demonstrations, then none
        assert int(np.sum(t["demo_teacher"] == 1)) > 0
    shown = subprocess.run(
        [sys.executable, "-m", "sgim.cli", "show", str(tmp_path / "a")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert shown.returncode == 0
    assert "out of budget: teacher 0 (A)" in shown.stdout


def test_teachers_are_in_name_order_whatever_the_order_given(tmp_path: Path) -> None:
    """Teacher ``i`` is the ``i``-th name (``config.json`` writes the table sorted; a resumed
    run rebuilt from a table in another order must find its teachers where they were)."""
    env = make_env("rare")
    ts = teacher_set(0.33, cost=20.0)
    backwards = {k: ts[k] for k in ("C", "A", "B")}
    assert list(make_teachers(backwards, env, np.random.default_rng(0))) == ["A", "B", "C"]
    base = {
        "env": "rare",
        "learner": "sgim-acts",
        "learner_params": {"imitations": 7},
        "movements": 400,
        "eval_every": 200,
        "seed": 1,
    }
    run(RunConfig.from_dict({**base, "teacher": ts}), tmp_path / "sorted")
    run(RunConfig.from_dict({**base, "teacher": backwards}), tmp_path / "backwards")
    a = (tmp_path / "sorted" / "trace.npz").read_bytes()
    assert a == (tmp_path / "backwards" / "trace.npz").read_bytes()
