"""Tests of the Gymnasium adapter (sgim.envs.gym)."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sgim.envs.gym as sgym
from sgim.envs import PlanarArm, Status
from sgim.envs.fishing import RenderError
from sgim.spaces import Box


def test_registered_on_import_and_idempotent() -> None:
    assert "sgim/FishingRod-v0" in gymnasium.registry
    assert "sgim/PlanarArm-v0" in gymnasium.registry
    assert sgym.register_envs() == ["sgim/FishingRod-v0", "sgim/PlanarArm-v0"]


def test_check_env_fishing() -> None:
    env = gymnasium.make("sgim/FishingRod-v0")
    check_env(env.unwrapped, skip_render_check=True)
    assert env.observation_space.shape == (2,)
    assert env.action_space.shape == (24,)
    assert np.all(env.action_space.low == -1.0) and np.all(env.action_space.high == 1.0)


def test_check_env_arm() -> None:
    check_env(gymnasium.make("sgim/PlanarArm-v0").unwrapped, skip_render_check=True)


def test_one_step_episode_reward_and_info() -> None:
    env = gymnasium.make("sgim/FishingRod-v0", env_params={"threads": 2})
    goal, info = env.reset(seed=3)
    assert goal.dtype == np.float32 and env.observation_space.contains(goal) and info == {}
    obs, reward, terminated, truncated, info = env.step(np.zeros(24, dtype=np.float32))
    assert terminated and not truncated
    np.testing.assert_array_equal(obs, goal)
    assert info["status"] == Status.OK and info["status_name"] == "OK"
    assert float(reward) == pytest.approx(-float(np.linalg.norm(info["outcome"] - goal)))
    # same seed, same goal, same noise, same outcome
    env.reset(seed=3)
    again = env.step(np.zeros(24, dtype=np.float32))[4]["outcome"]
    np.testing.assert_array_equal(again, info["outcome"])


def test_goal_option_and_sim_reward() -> None:
    arm = PlanarArm(joints=3, joint_range=np.pi / 2, noise=0.0)
    env = sgym.GoalEnv(env=arm, reward="sim", goal_space=Box([-1, -1], [1, 1]))
    goal, _ = env.reset(seed=0, options={"goal": [0.0, 0.5]})
    np.testing.assert_allclose(goal, [0.0, 0.5])
    _, reward, *_ = env.step(np.zeros(3, dtype=np.float32))  # straight arm: y = (1, 0) = y_org
    assert reward == pytest.approx(-1.0)  # D(y_g, y) / D(y_g, y_org) = 1
    a = np.array([1.0, 0.0, 0.0], dtype=np.float32)  # first joint +pi/2: y = (0, 1)
    env.reset(options={"goal": [0.0, 0.5]})
    _, reward, *_ = env.step(a)
    assert reward == pytest.approx(-0.5 / np.hypot(1.0, 0.5))
    with pytest.raises(ValueError, match="goal"):
        env.reset(options={"goal": [0.0]})


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="reward"):
        sgym.GoalEnv(env=PlanarArm(), reward="score")
    with pytest.raises(ValueError, match="render_mode"):
        sgym.GoalEnv(env=PlanarArm(), render_mode="human")
    with pytest.raises(ValueError, match="goal_space"):
        sgym.GoalEnv(env=PlanarArm(), goal_space=Box([0, 0, 0], [1, 1, 1]))
    with pytest.raises(ValueError, match="bogus"):
        gymnasium.make("sgim/FishingRod-v0", env_params={"bogus": 1})


def test_render_rgb_array() -> None:
    env = gymnasium.make("sgim/FishingRod-v0", render_mode="rgb_array", render_size=(64, 48))
    env.reset(seed=0)
    try:
        rest = env.render()
    except RenderError as exc:
        pytest.skip(f"no OpenGL backend: {exc}")
    env.step(env.action_space.sample())
    cast = env.render()
    assert rest.shape == cast.shape == (48, 64, 3) and rest.dtype == np.uint8
    assert not np.array_equal(rest, cast)
    env.close()
