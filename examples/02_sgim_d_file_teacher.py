"""SGIM-D taught from a file of recorded demonstrations, against SAGG-RIAC alone.

A person (here: a script) records 16 postures of the 7-joint arm and where its hand went, one
row ``a0..a6, y0, y1`` each, in ``demos.csv``; ``FileTeacher`` replays them to SGIM-D, one every
``period`` movements. SGIM_EXAMPLE_BUDGET sets the movements (default 2000), SGIM_EXAMPLE_OUT
the folder of ``demos.csv`` and ``sgim_d_file_teacher.png``; prints the mean benchmark error.
"""

import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from sgim.envs import make_env
from sgim.evaluation import benchmark_errors
from sgim.learners import SaggRiac
from sgim.learners.sgim_d import SgimD
from sgim.sets import default_benchmark
from sgim.teachers import FileTeacher

budget = int(os.environ.get("SGIM_EXAMPLE_BUDGET", "2000"))
out = Path(os.environ.get("SGIM_EXAMPLE_OUT", "."))
rng = np.random.default_rng
env = make_env("arm")  # the 7-joint planar arm
goals = default_benchmark(env).goals

# record: bend the shoulder half and the wrist half of the arm by (c1, c2), note the outcome
curls = [(c1, c2) for c1 in np.linspace(-1, 1, 4) for c2 in np.linspace(-1, 1, 4)]
demo_actions = np.array([[c1] * 4 + [c2] * 3 for c1, c2 in curls])
demo_outcomes = env.execute(demo_actions, rng(7)).outcomes
header = ",".join([f"a{i}" for i in range(7)] + ["y0", "y1"])
rows = np.hstack([demo_actions, demo_outcomes])
np.savetxt(out / "demos.csv", rows, fmt="%.6f", delimiter=",", header=header, comments="")

spaces = {"motor_space": env.motor_space, "task_space": env.outcome_space}
teacher = FileTeacher.from_file(
    out / "demos.csv", env.motor_space, env.outcome_space, rng(1), radius=0.05, period=100
)
learners = {  # the same seed for both; a demonstration every 100 movements
    "SGIM-D": SgimD(teacher=teacher, rest_outcome=env.rest_outcome, rng=rng(0), **spaces),
    "SAGG-RIAC": SaggRiac(rest_outcome=env.rest_outcome, rng=rng(0), **spaces),
}
checkpoints = np.linspace(0, budget, 6).astype(int)
errors = np.zeros((len(checkpoints), len(learners)))
for j, learner in enumerate(learners.values()):
    env_rng, eval_rng = rng(2), rng(3)
    for i, steps in enumerate(np.diff(checkpoints, prepend=0)):
        for _ in range(steps):
            proposal = learner.ask()
            learner.tell(proposal, env.execute(proposal.actions, env_rng))
        errors[i, j] = benchmark_errors(learner, env, goals, eval_rng)[0].mean()
print(f"{len(teacher)} demonstrations from {out / 'demos.csv'}; mean error on {len(goals)} goals")
print("movements  " + "  ".join(f"{name:>9}" for name in learners))
for t, row in zip(checkpoints, errors, strict=True):
    print(f"{t:9d}  " + "  ".join(f"{e:9.4f}" for e in row))
fig, ax = plt.subplots(figsize=(5, 3.5))
ax.plot(checkpoints, errors, marker="o", label=list(learners))
ax.set(xlabel="movements", ylabel="mean benchmark error", title="7-joint arm")
ax.legend()
fig.tight_layout()
fig.savefig(out / "sgim_d_file_teacher.png", dpi=100)
