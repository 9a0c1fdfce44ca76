"""The fishing rod as a Gymnasium environment: a random policy against the learner's inverse model.

``sgim/FishingRod-v0`` is a one-step goal-conditioned episode: the observation is a goal
``y_g`` for the hook, the action one 24-D cast, the reward ``-D(y_g, y)``. SAGG-RIAC learns on
the underlying sgim environment for a budget of casts, then ``learner.infer(goal)`` is used as
a policy. Run: ``python examples/04_gymnasium.py``; SGIM_EXAMPLE_BUDGET sets the learning casts
(default 1000; the policies are scored on 50 episodes, or the budget if smaller). Prints a table.
"""

import os

import gymnasium
import numpy as np

import sgim.envs.gym  # noqa: F401  (registers the sgim/... ids)
from sgim.learners import SaggRiac

budget = int(os.environ.get("SGIM_EXAMPLE_BUDGET", "1000"))
episodes = min(50, budget)
env = gymnasium.make("sgim/FishingRod-v0")
rod = env.unwrapped.sgim_env  # the sgim Environment behind the adapter

learner = SaggRiac(
    motor_space=rod.motor_space,
    task_space=rod.outcome_space,
    rest_outcome=rod.rest_outcome,
    rng=np.random.default_rng(0),
)
rng = np.random.default_rng(1)
for _ in range(budget):
    proposal = learner.ask()
    learner.tell(proposal, rod.execute(proposal.actions, rng))

policies = {
    "random": lambda goal: env.action_space.sample(),
    f"SAGG-RIAC ({budget} casts)": lambda goal: learner.infer(goal[None, :].astype(float))[0],
}
print(f"{'policy':24s} {'mean reward':>12s} {'median':>8s} {'failed':>7s}")
for name, policy in policies.items():
    env.action_space.seed(2)
    rewards, failed = [], 0
    for episode in range(episodes):
        goal, _ = env.reset(seed=1000 + episode)  # the same goals for both policies
        _, reward, terminated, truncated, info = env.step(policy(goal))
        assert terminated  # one cast per episode
        rewards.append(float(reward))
        failed += info["status_name"] != "OK"
    print(f"{name:24s} {np.mean(rewards):12.4f} {np.median(rewards):8.4f} {failed:7d}")
env.close()
