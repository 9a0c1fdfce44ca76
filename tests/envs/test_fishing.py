"""Tests of the MuJoCo fishing-rod environment (algorithms §7, docs/fishing.md)."""

from __future__ import annotations

import pickle
from pathlib import Path

import mujoco
import numpy as np
import pytest

import sgim.envs.fishing.env as fishing_env
from sgim.envs import Environment, Status, make_env
from sgim.envs.fishing import (
    FishingRod,
    RenderError,
    controller,
    normalise,
    render_cast,
    warnings_capture,
)
from sgim.envs.fishing.model import N_JOINTS

FLIPPED_REST = [0.0, -0.6, 0.3, float(np.pi), 0.8, 0.0]  # default posture with the forearm rolled


@pytest.fixture(scope="module")
def env() -> FishingRod:
    return FishingRod()


@pytest.fixture(scope="module")
def actions() -> np.ndarray:
    return np.random.default_rng(42).uniform(-1.0, 1.0, (16, 24))


def noise_statistic(env: FishingRod, seed: int, n_actions: int = 20, reps: int = 10) -> float:
    """Paper §5.4: mean over random actions of sqrt(mean_d var_d) of ``reps`` repetitions."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1.0, 1.0, (n_actions, 24))
    y = env.execute(np.repeat(a, reps, axis=0), rng).outcomes.reshape(n_actions, reps, 2)
    return float(np.sqrt(y.var(axis=1, ddof=1).mean(axis=1)).mean())


def test_protocol_spaces_and_rest(env: FishingRod) -> None:
    assert isinstance(env, Environment)
    assert env.motor_space.dim == 24 and env.outcome_space.dim == 2
    assert np.all(env.outcome_space.low == -1.0) and np.all(env.outcome_space.high == 1.0)
    assert env.start_status == Status.OK and env.start_problem == ""
    rest = env.rest_outcome
    assert rest.shape == (2,) and np.all(np.isfinite(rest))
    # the hook hangs below the rod tip, in front of the pier, on the centre line
    assert 0.0 < rest[0] < 0.5 and rest[1] == pytest.approx(0.0, abs=1e-9)
    rest[0] = 99.0  # a copy
    assert env.rest_outcome[0] != 99.0


def test_decode_maps_ranges() -> None:
    a = np.zeros((3, 24))
    a[0] = -1.0
    a[2] = 1.0
    p0, p1, p2, dur = controller.decode(a)
    assert p0.shape == (3, N_JOINTS)
    np.testing.assert_allclose(p0[0], controller.INITIAL[:, 0])
    np.testing.assert_allclose(p2[2], controller.FINAL[:, 1])
    np.testing.assert_allclose(p1[1], controller.MIDDLE.mean(axis=1))
    np.testing.assert_allclose(dur[2], controller.DURATION[1])
    # layout: a[4j:4j+4] = (initial, middle, final, duration) of joint j
    b = np.zeros((1, 24))
    b[0, 4 * 4 + 3] = 1.0
    assert controller.decode(b)[3][0, 4] == controller.DURATION[1]
    assert controller.decode(b)[3][0, 3] == pytest.approx(np.mean(controller.DURATION))


def test_references_follow_bezier() -> None:
    rest = controller.REST
    p0 = np.full((1, 6), 0.2)
    p1 = np.full((1, 6), 1.0)
    p2 = np.full((1, 6), -0.4)
    dur = np.full((1, 6), 0.5)
    w = 0.3
    t = np.array([0.0, w, w + 0.25, w + 0.5, w + 2.0])
    ref = controller.references(rest, p0, p1, p2, dur, t, w)
    assert ref.shape == (1, 5, 12)
    q, v = ref[..., :6], ref[..., 6:]
    np.testing.assert_allclose(q[0, 0], rest)
    np.testing.assert_allclose(q[0, 1], p0[0])
    np.testing.assert_allclose(q[0, 2], 0.25 * 0.2 + 0.5 * 1.0 + 0.25 * -0.4)  # B(1/2)
    np.testing.assert_allclose(q[0, 3], p2[0])
    np.testing.assert_allclose(q[0, 4], p2[0])
    np.testing.assert_allclose(v[0, 0], 0.0)  # wind-up starts at rest
    np.testing.assert_allclose(v[0, 1], 2 * (1.0 - 0.2) / 0.5)  # dB/dt at s = 0
    np.testing.assert_allclose(v[0, 4], 0.0)


def test_same_seed_same_outcome(env: FishingRod, actions: np.ndarray) -> None:
    a = env.execute(actions, np.random.default_rng(7))
    b = env.execute(actions, np.random.default_rng(7))
    c = env.execute(actions, np.random.default_rng(8))
    assert np.array_equal(a.outcomes, b.outcomes) and np.array_equal(a.status, b.status)
    assert not np.array_equal(a.outcomes, c.outcomes)
    assert np.all(a.ok)


def test_threads_batches_and_chunking_bit_identical(
    env: FishingRod, actions: np.ndarray, monkeypatch: pytest.MonkeyPatch
) -> None:
    ref = env.execute(actions, np.random.default_rng(3)).outcomes
    two = FishingRod(threads=2).execute(actions, np.random.default_rng(3)).outcomes
    assert np.array_equal(ref, two)
    rng = np.random.default_rng(3)  # B = 1 calls draw the same noise in row order
    singles = np.concatenate([env.execute(a[None], rng).outcomes for a in actions])
    assert np.array_equal(ref, singles)
    monkeypatch.setattr(fishing_env, "CHUNK_MIN", 3)
    monkeypatch.setattr(fishing_env, "CHUNK_MAX", 7)
    chunked = env.execute(actions[:4], np.random.default_rng(3)).outcomes
    assert np.array_equal(ref[:4], chunked)


def test_noise_is_drawn_only_from_rng(actions: np.ndarray) -> None:
    quiet = FishingRod(noise=0.0)
    rng = np.random.default_rng(0)
    before = rng.bit_generator.state
    a = quiet.execute(actions[:3], rng).outcomes
    assert rng.bit_generator.state == before  # noise 0 draws nothing
    np.testing.assert_array_equal(a, quiet.execute(actions[:3], np.random.default_rng(1)).outcomes)
    rng = np.random.default_rng(0)
    noisy = FishingRod().noisy_actions(actions[:2], rng)
    expected = np.clip(
        actions[:2] + fishing_env.NOISE * np.random.default_rng(0).standard_normal((2, 24)), -1, 1
    )
    np.testing.assert_array_equal(noisy, expected)


def test_random_casts_land_in_the_normalised_area(env: FishingRod) -> None:
    rng = np.random.default_rng(2024)
    out = env.execute(rng.uniform(-1, 1, (120, 24)), rng)
    assert np.all(out.status == Status.OK)
    y = out.outcomes
    assert np.all(np.abs(y) < 1.3)
    assert np.mean(np.all(np.abs(y) <= 1.0, axis=1)) > 0.97
    # the natural zone: most casts land in front, near the centre line (docs/fishing.md)
    assert 0.3 < np.median(y[:, 0]) < 0.75 and abs(np.median(y[:, 1])) < 0.15


def test_rare_region_behind_the_pier_is_reachable(env: FishingRod) -> None:
    # rod far back (initial and middle points of j2, j3, j5 at the back end of their ranges):
    # the hook falls behind the pier (x < 0), a region random actions seldom reach
    a = np.zeros(24)
    for j in (1, 2, 4):
        a[4 * j : 4 * j + 2] = -1.0
    y = env.execute_noiseless(a[None]).outcomes[0]
    assert y[0] < -0.8 and abs(y[1]) < 1e-6
    a[4 * 4 : 4 * 4 + 2] = 0.0  # the wrist in mid-range: a forward cast
    assert env.execute_noiseless(a[None]).outcomes[0, 0] > 0.0


def test_noise_calibration_fast(env: FishingRod) -> None:
    stats = [noise_statistic(env, seed) for seed in (0, 1, 2)]
    assert all(0.04 < s < 0.11 for s in stats)
    assert np.mean(stats) == pytest.approx(0.073, abs=0.01)


@pytest.mark.slow
def test_noise_calibration_large_sample(env: FishingRod) -> None:
    stat = noise_statistic(FishingRod(threads=2), 12345, n_actions=600)
    assert stat == pytest.approx(0.073, abs=0.006)


def test_timeout_flag() -> None:
    env = FishingRod(time_limit=0.3)
    out = env.execute(np.zeros((3, 24)), np.random.default_rng(0))
    assert np.all(out.status == Status.TIMEOUT)
    np.testing.assert_array_equal(out.outcomes, np.tile(env.rest_outcome, (3, 1)))


def test_infeasible_rest_posture() -> None:
    low = FishingRod(rest=[0.0, 0.0, 0.0, 0.0, 0.5, 0.0])  # rod pointing down into the water
    assert low.start_status == Status.INFEASIBLE_START and "water" in low.start_problem
    out = low.execute(np.zeros((2, 24)), np.random.default_rng(0))
    assert np.all(out.status == Status.INFEASIBLE_START)
    np.testing.assert_array_equal(out.outcomes, np.tile(low.rest_outcome, (2, 1)))
    far = FishingRod(rest=[0.0, -0.6, 0.3, 0.0, -0.8, 2.0])
    assert far.start_status == Status.INFEASIBLE_START and "j6" in far.start_problem
    assert far.trace(np.zeros(24)).status == Status.INFEASIBLE_START


def test_hook_landing_during_windup_is_infeasible_start() -> None:
    # a slow wind-up from a rolled forearm sweeps the rod low: some hooks dip before the stroke
    env = FishingRod(rest=FLIPPED_REST, windup=1.5)
    assert env.start_status == Status.OK
    out = env.execute(np.random.default_rng(0).uniform(-1, 1, (12, 24)), np.random.default_rng(1))
    flagged = out.status == Status.INFEASIBLE_START
    assert flagged.any() and (out.status == Status.OK).any()
    assert set(np.unique(out.status).tolist()) <= {Status.OK, Status.INFEASIBLE_START}
    np.testing.assert_array_equal(
        out.outcomes[flagged], np.tile(env.rest_outcome, (flagged.sum(), 1))
    )


def test_diverged_casts(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.chdir(tmp_path)  # MuJoCo would append its warnings to ./MUJOCO_LOG.TXT
    env = FishingRod(line="chain")  # rigid-link line: stable at rest, unstable in fast casts
    assert env.start_status == Status.OK
    out = env.execute(np.random.default_rng(0).uniform(-1, 1, (10, 24)), np.random.default_rng(1))
    bad = out.status == Status.DIVERGED
    assert bad.any() and (out.status == Status.OK).any() and np.all(np.isfinite(out.outcomes))
    np.testing.assert_array_equal(out.outcomes[bad], np.tile(env.rest_outcome, (bad.sum(), 1)))
    assert "unstable" in env.last_warning
    absurd = FishingRod(kp=1e7)  # diverges while settling the rest posture
    assert absurd.start_status == Status.DIVERGED
    np.testing.assert_array_equal(absurd.rest_outcome, normalise(fishing_env.NORM_CENTRE))
    out = absurd.execute(np.zeros((2, 24)), np.random.default_rng(0))
    assert np.all(out.status == Status.DIVERGED) and np.all(np.isfinite(out.outcomes))
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


@pytest.mark.parametrize(
    "bad",
    [
        np.full((2, 24), np.nan),
        np.zeros((2, 23)),
        np.full((1, 24), 1.5),
        np.zeros((2, 3, 24)),
    ],
)
def test_bad_actions_raise(env: FishingRod, bad: np.ndarray) -> None:
    with pytest.raises(ValueError, match="action"):
        env.execute(bad, np.random.default_rng(0))


@pytest.mark.parametrize(
    "kwargs",
    [
        {"noise": -0.1},
        {"threads": 0},
        {"threads": 1.5},
        {"threads": "two"},
        {"time_limit": 0.0},
        {"timestep": float("nan")},
        {"kp": -1.0},
        {"windup": 0.0},
        {"rest": [0.0, 1.0]},
        {"rest": "up"},
        {"line": "rope"},
    ],
)
def test_bad_parameters_raise(kwargs: dict[str, object]) -> None:
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        FishingRod(**kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"noise": "x"}, r"^env_params.noise: expected a number, got 'x'$"),
        ({"threads": 2.0}, r"^env_params.threads: expected an integer, got 2.0$"),
        ({"rest": [0.0, "up", 0.0, 0.0, 0.0, 0.0]}, r"^env_params.rest: expected a number"),
        ({"line": 3}, r"^env_params.line: expected a string, got 3$"),
        ({"timestep": 0.5}, r"^env_params: timestep must be in \(0, 0.1\] s, got 0.5$"),
    ],
)
def test_make_env_names_the_bad_parameter(params: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        make_env("fishing", **params)  # rejected before MuJoCo builds anything


def test_make_env_params_and_pickle_round_trip(actions: np.ndarray) -> None:
    env = make_env("fishing", threads=2, noise=0.03, rest=[0.0, -0.6, 0.3, 0.0, -0.8, 0.1])
    assert isinstance(env, FishingRod) and env.name == "fishing"
    params = env.params()
    assert params["rest"] == [0.0, -0.6, 0.3, 0.0, -0.8, 0.1]
    again = make_env("fishing", **params)
    ref = env.execute(actions[:3], np.random.default_rng(5)).outcomes
    np.testing.assert_array_equal(
        again.execute(actions[:3], np.random.default_rng(5)).outcomes, ref
    )
    clone = pickle.loads(pickle.dumps(env))
    assert clone.params() == params and clone.name == "fishing"
    np.testing.assert_array_equal(
        clone.execute(actions[:3], np.random.default_rng(5)).outcomes, ref
    )
    with pytest.raises(ValueError, match="bogus"):
        make_env("fishing", bogus=1)


def test_trace_matches_execute(env: FishingRod, actions: np.ndarray) -> None:
    tr = env.trace(actions[0], np.random.default_rng(9))
    out = env.execute(actions[:1], np.random.default_rng(9))
    np.testing.assert_array_equal(tr.outcome, out.outcomes[0])
    assert tr.status == Status.OK
    assert env.windup < tr.landing_time < tr.times[-1] <= tr.landing_time + 0.25 + env.timestep
    k = int(np.searchsorted(tr.times, tr.landing_time))
    assert tr.hook[k - 1, 2] > 0.0 >= tr.hook[k, 2]
    np.testing.assert_allclose(normalise(tr.hook[k, :2]), tr.outcome, atol=0.01)
    with pytest.raises(ValueError, match="one action"):
        env.trace(actions[:2])


def _render_or_skip(*args: object, **kwargs: object) -> Path:
    try:
        return render_cast(*args, **kwargs)  # type: ignore[arg-type]
    except RenderError as exc:
        pytest.skip(f"no OpenGL backend: {exc}")


def test_render_png_and_gif(env: FishingRod, tmp_path: Path) -> None:
    from PIL import Image

    a = np.random.default_rng(0).uniform(-1, 1, 24)
    png = _render_or_skip(a, tmp_path / "cast.png", env=env, width=160, height=120)
    with Image.open(png) as im:
        assert im.size == (160, 120)
        pixels = np.asarray(im.convert("RGB"), dtype=float)
    assert pixels.std() > 5  # not a blank frame
    red = (pixels[..., 0] > 180) & (pixels[..., 1] < 80) & (pixels[..., 2] < 80)
    assert red.sum() >= 10  # the landing disc is drawn
    gif = render_cast(a, tmp_path / "cast.gif", env=env, fps=10, width=96, height=72)
    with Image.open(gif) as im:
        assert im.n_frames > 5 and im.size == (96, 72)
    with pytest.raises(ValueError, match="gif or .png"):
        render_cast(a, tmp_path / "cast.mp4", env=env)


def test_render_error_without_backend(
    env: FishingRod, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import sgim.envs.fishing.render as render

    def no_backend(name: str) -> object:
        raise ImportError(f"no {name}")

    monkeypatch.setattr(render.importlib, "import_module", no_backend)
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    with pytest.raises(RenderError, match="libosmesa6"):
        render_cast(np.zeros(24), tmp_path / "x.png", env=env)
    assert issubclass(RenderError, RuntimeError)


def test_warning_capture_stacks_handlers_and_restores_the_callback() -> None:
    before = mujoco.get_mju_user_warning()
    outer: list[str] = []
    inner: list[str] = []
    with warnings_capture.captured(outer.append):
        with warnings_capture.captured(inner.append):
            mujoco.get_mju_user_warning()("both")  # MuJoCo calls the installed callback
        mujoco.get_mju_user_warning()("outer only")
    assert outer == ["both", "outer only"] and inner == ["both"]
    assert mujoco.get_mju_user_warning() is before


@pytest.mark.parametrize(
    "argv",
    [["x.jpg"], ["x.png", "--fps", "0"], ["x.gif", "--width", "0"], ["x.png", "--moment", "-1"]],
)
def test_module_entry_point_bad_options_exit_2(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``python -m sgim.envs.fishing``: a bad option is one message and exit code 2."""
    from sgim.envs.fishing.render import main

    argv = [str(tmp_path / argv[0]), *argv[1:]]
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "error:" in err and "Traceback" not in err
    assert not any(tmp_path.iterdir())
