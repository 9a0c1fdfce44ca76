"""Your own robot or simulator in 20 lines, learnt by SAGG-RIAC, with its error curve.

An environment is any object with ``motor_space``, ``outcome_space``, ``rest_outcome`` and
``execute(actions, rng)`` (``sgim.envs.Environment``): here a catapult. SGIM_EXAMPLE_BUDGET sets
the movements (default 3000), SGIM_EXAMPLE_OUT the folder of ``custom_env_error.png``.
"""

import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from sgim.envs import Outcomes, check_actions
from sgim.evaluation import benchmark_errors
from sgim.learners import LearnerContext, make_learner
from sgim.spaces import Box


class Catapult:
    """Action: azimuth, elevation, speed in [-1, 1]; outcome: where the stone lands."""

    name = "catapult"
    motor_space = Box.cube(3)
    outcome_space = Box.cube(2)
    rest_outcome = np.zeros(2)  # speed 0: the stone drops at the catapult's foot

    def execute(self, actions: np.ndarray, rng: np.random.Generator) -> Outcomes:
        a = check_actions(actions, self.motor_space)
        azimuth, elevation = np.pi * a[:, 0], np.pi / 4 * (a[:, 1] + 1)
        reach = ((a[:, 2] + 1) / 2) ** 2 * np.sin(2 * elevation)  # ballistic range, at most 1
        y = reach[:, None] * np.stack([np.cos(azimuth), np.sin(azimuth)], axis=1)
        y += rng.normal(0.0, 0.01, y.shape)  # a little release noise
        return Outcomes(y, np.zeros(len(a), dtype=np.int8))  # status 0: OK

    def params(self) -> dict[str, object]:
        return {}


budget = int(os.environ.get("SGIM_EXAMPLE_BUDGET", "3000"))
out, rng, env = Path(os.environ.get("SGIM_EXAMPLE_OUT", ".")), np.random.default_rng, Catapult()
test_goals = env.execute(env.motor_space.sample(rng(3), 200), rng(4)).outcomes
checkpoints, errors = np.linspace(0, budget, 11).astype(int), np.zeros((11, 2))
settings = {  # learner_params: sgim's defaults; the paper's low level (§5.2) read literally
    "default": {},
    "paper": {"low_level": "paper", "inverse": {"kind": "reliability", "distinct": False}},
}
for j, learner_params in enumerate(settings.values()):
    context = LearnerContext(env.motor_space, env.outcome_space, env.rest_outcome, rng(0))
    learner = make_learner("sagg-riac", context, learner_params)
    env_rng, eval_rng = rng(1), rng(2)
    for i, steps in enumerate(np.diff(checkpoints, prepend=0)):
        for _ in range(steps):
            proposal = learner.ask()
            learner.tell(proposal, env.execute(proposal.actions, env_rng))
        errors[i, j] = benchmark_errors(learner, env, test_goals, eval_rng)[0].mean()  # exploit
print("movements   default     paper   (mean error on 200 test goals)")
for t, (e_default, e_paper) in zip(checkpoints, errors, strict=True):
    print(f"{t:9d}  {e_default:8.4f}  {e_paper:8.4f}")
fig, ax = plt.subplots(figsize=(5, 3.5))
ax.plot(checkpoints, errors, marker="o", label=list(settings))
ax.set(xlabel="movements", ylabel="mean error on 200 test goals", title="SAGG-RIAC on Catapult")
ax.legend()
fig.tight_layout()
fig.savefig(out / "custom_env_error.png", dpi=100)
