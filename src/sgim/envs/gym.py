"""Gymnasium adapter: any sgim environment as a one-step goal-conditioned episode.

An episode: ``reset`` draws a goal ``y_g`` uniformly in the goal box (default: the environment's
``outcome_space``) and returns it as the observation; ``step(a)`` executes the one movement ``a``
and ends the episode (``terminated=True``). The reward is ``-D(y_g, y)`` (``reward="distance"``)
or the paper's ``Sim(y_g, y, y_org) = -min(1, D(y_g, y) / D(y_g, y_org))`` (``reward="sim"``,
algorithms §1; 0 when ``y_g = y_org`` is reached exactly, else -1 at ``y_g = y_org``).
``info`` holds the ``outcome``, its ``status`` (``sgim.envs.Status`` as int) and ``status_name``.
Control noise is drawn from the episode's ``np_random`` (seeded by ``reset(seed=...)``).

Registered ids (on import of this module, or with ``register_envs()``):
``sgim/FishingRod-v0`` (``FishingRod``) and ``sgim/PlanarArm-v0`` (the 7-joint arm).
``gymnasium.make("sgim/FishingRod-v0", env_params={"threads": 2})`` passes parameters on.
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium
import numpy as np
from gymnasium import spaces

from sgim.envs import make_env
from sgim.envs.base import Environment, Status
from sgim.spaces import Box

ENV_IDS = {"sgim/FishingRod-v0": "fishing", "sgim/PlanarArm-v0": "arm"}


class GoalEnv(gymnasium.Env[np.ndarray, np.ndarray]):
    """One-step goal-conditioned episodes over an sgim ``Environment`` (module docstring).

    ``env_name``/``env_params`` build the environment with ``make_env`` unless ``env`` is given;
    ``goal_space`` (a ``Box`` or ``(low, high)``) defaults to the outcome space;
    ``render_mode="rgb_array"`` renders the last cast (fishing only; needs an OpenGL backend).
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        env_name: str = "fishing",
        env_params: dict[str, Any] | None = None,
        *,
        env: Environment | None = None,
        goal_space: Box | tuple[Any, Any] | None = None,
        reward: str = "distance",
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 360),
    ) -> None:
        if reward not in ("distance", "sim"):
            raise ValueError(f"reward must be 'distance' or 'sim', got {reward!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.sgim_env: Environment = (
            env if env is not None else make_env(env_name, **(env_params or {}))
        )
        if goal_space is None:
            goals = self.sgim_env.outcome_space
        elif isinstance(goal_space, Box):
            goals = goal_space
        else:
            goals = Box(*goal_space)
        if goals.dim != self.sgim_env.outcome_space.dim:
            raise ValueError(
                f"goal_space has {goals.dim} dimensions, outcomes have "
                f"{self.sgim_env.outcome_space.dim}"
            )
        self.goal_space = goals
        self.reward_kind = reward
        self.render_mode = render_mode
        self.render_size = render_size
        motor = self.sgim_env.motor_space
        self.action_space = spaces.Box(
            motor.low.astype(np.float32), motor.high.astype(np.float32), dtype=np.float32
        )
        self.observation_space = spaces.Box(
            goals.low.astype(np.float32), goals.high.astype(np.float32), dtype=np.float32
        )
        self._goal = goals.centre.astype(np.float32)
        self._last_action: np.ndarray | None = None
        self._renderer: Any = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Draw a goal (or take ``options["goal"]``) and return it as the observation."""
        super().reset(seed=seed)
        if options is not None and "goal" in options:
            goal = np.asarray(options["goal"], dtype=float).reshape(-1)
            if goal.shape != (self.goal_space.dim,) or not np.all(np.isfinite(goal)):
                raise ValueError(f"options['goal'] must be {self.goal_space.dim} finite numbers")
        else:
            goal = self.goal_space.sample(self.np_random)
        self._goal = goal.astype(np.float32)
        self._last_action = None
        return self._goal.copy(), {}

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Execute ``action`` once; the episode terminates."""
        a = np.asarray(action, dtype=float).reshape(1, -1)
        env = self.sgim_env
        if hasattr(env, "noisy_actions") and hasattr(env, "execute_noiseless"):
            a = env.noisy_actions(a, self.np_random)  # keep the executed action for render()
            result = env.execute_noiseless(a)
        else:
            result = env.execute(a, self.np_random)
        y = result.outcomes[0]
        status = int(result.status[0])
        dist = float(np.linalg.norm(y - self._goal))
        if self.reward_kind == "distance":
            reward = -dist
        else:
            d_org = float(
                np.linalg.norm(np.asarray(self._goal, float) - self.sgim_env.rest_outcome)
            )
            reward = 0.0 if dist == 0.0 else (-1.0 if d_org == 0.0 else -min(1.0, dist / d_org))
        self._last_action = np.clip(np.asarray(a, dtype=float)[0], -1.0, 1.0)
        info = {"outcome": y.copy(), "status": status, "status_name": Status(status).name}
        return self._goal.copy(), reward, True, False, info

    def render(self) -> np.ndarray | None:
        """The last executed cast (with its noise) at its landing, or the rest posture, as RGB."""
        if self.render_mode is None:
            return None
        from sgim.envs.fishing.env import FishingRod
        from sgim.envs.fishing.render import _Renderer, _set

        rod = self.sgim_env
        if not isinstance(rod, FishingRod):
            raise NotImplementedError("rendering is implemented for the fishing environment only")
        import mujoco

        if self._renderer is None:
            self._renderer = _Renderer(rod.model, *self.render_size)
        data = mujoco.MjData(rod.model)
        if self._last_action is None:
            _set(rod.model, data, rod.trace(np.zeros(rod.motor_space.dim), extra=0.0).qpos[0])
            return self._renderer.frame(data)
        tr = rod.trace(self._last_action, extra=0.0)
        _set(rod.model, data, tr.qpos[-1])
        return self._renderer.frame(data, tr.hook[::10])

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def register_envs() -> list[str]:
    """Register the ``sgim/...`` ids with Gymnasium (idempotent); returns them."""
    for env_id, name in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id,
                entry_point="sgim.envs.gym:GoalEnv",
                kwargs={"env_name": name},
            )
    return list(ENV_IDS)


register_envs()
