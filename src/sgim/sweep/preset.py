"""The protocol of a sweep as data (algorithms §8): :class:`Preset`, the shipped :data:`PRESETS`,
and the expansion of a preset into one :class:`RunSpec` per (condition, repetition).

A condition is a ``(learner, task space)`` pair named ``<learner>-<task space>``; its runs go
to ``<out>/runs/<condition>/seed-<k>/`` (``sgim.sweep.records``).

Seeds (``SeedSequence.spawn``, never ad-hoc integers): the run ``k`` of condition ``c``
uses ``SeedSequence(root_seed, spawn_key=(crc32(c), k))``, which is the ``k``-th child of the
condition's child ``SeedSequence(root_seed, spawn_key=(crc32(c),))`` — what ``.spawn`` yields
for that spawn key. Keying by the condition's name instead of its position makes a run's seed
independent of which other conditions the sweep holds (``--learners random`` gives the same random
runs as the full sweep). The run's integer seed is ``generate_state(1, uint32)[0]`` of that
sequence and is recorded in its ``config.json``.
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from sgim.config import ConfigError, build_dataclass, dataclass_to_dict
from sgim.experiment.run_config import LARGE_TASK_SPACE_SCALE, RunConfig
from sgim.learners.registry import LEARNERS
from sgim.learners.sagg_riac import PAPER_INVERSE, PAPER_LOW_LEVEL
from sgim.sweep.records import RUNS_DIR
from sgim.teaching.factory import ACTIVE_LEARNERS, TEACHING_LEARNERS
from sgim.teaching.teachers import DEMO_PERIOD  # teaching learners' period: the preset's demo_every
from sgim.types import (
    DEMOS_ONLY,
    GOAL_LEARNERS,
    GOAL_RANDOM,
    RANDOM,
    SAGG_RIAC,
    SGIM_ACTS,
    SGIM_D,
)

#: the paper's four algorithms (algorithms §8) and the goal-random ablation, in figure order
ALL_LEARNERS: tuple[str, ...] = (RANDOM, GOAL_RANDOM, SAGG_RIAC, SGIM_D, DEMOS_ONLY)
TASK_SPACES: tuple[str, ...] = ("small", "large")


def condition_name(learner: str, task_space: str) -> str:
    return f"{learner}-{task_space}"


def run_seed(root_seed: int, condition: str, k: int) -> int:
    """The integer seed of run ``k`` of ``condition`` (module docstring)."""
    key = zlib.crc32(condition.encode("utf-8"))
    ss = np.random.SeedSequence(root_seed, spawn_key=(key, k))
    return int(ss.generate_state(1, np.uint32)[0])


@dataclass(frozen=True)
class Preset:
    """The protocol of a sweep (algorithms §8), as data; load/override it with :meth:`from_dict`.

    ``learner_params`` maps a learner name (or a variant's label: then only that variant) to its
    hyperparameters, and refuses other keys; ``teacher`` (see
    ``sgim.teaching.factory.TeacherParams``) goes to the learners that take demonstrations, with
    ``period = demo_every`` (the paper's ``P = 150``).
    """

    name: str = "custom"
    env: str = "fishing"
    env_params: dict[str, Any] = field(default_factory=dict)
    learners: tuple[str, ...] = ALL_LEARNERS
    task_spaces: tuple[Literal["small", "large"], ...] = ("small", "large")
    #: repetitions per condition
    seeds: int = 10
    movements: int = 5000
    eval_every: int = 250
    #: movements between demonstrations for teaching learners (paper: 150)
    demo_every: int = DEMO_PERIOD
    root_seed: int = 2011
    #: side multiplier of the large task space (algorithms §8 default 20)
    large_scale: float = LARGE_TASK_SPACE_SCALE
    learner_params: dict[str, Any] = field(default_factory=dict)
    teacher: dict[str, Any] = field(default_factory=dict)
    benchmark: str | None = None
    batch: int = 50
    #: conditions (``<learner>-<task space>``) of the grid to leave out, e.g. the large-space
    #: runs of the learners that ignore the task space (random, demos-only)
    skip: tuple[str, ...] = ()
    #: named variants usable in ``learners``: ``label -> {"learner": name, "teacher": {...},
    #: "learner_params": {...}}`` (e.g. SGIM-D with a specialist teacher); a variant's teacher
    #: replaces the preset's, its learner_params update the learner's
    variants: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name, value in (
            ("seeds", self.seeds),
            ("movements", self.movements),
            ("eval_every", self.eval_every),
            ("demo_every", self.demo_every),
        ):
            if value < 1:
                raise ConfigError(f"{name}: must be >= 1, got {value}")
        if self.root_seed < 0:
            raise ConfigError(f"root_seed: must be >= 0, got {self.root_seed}")
        if not self.learners:
            raise ConfigError("learners: need at least one learner")
        if len(set(self.learners)) != len(self.learners):
            raise ConfigError(f"learners: repeated names in {list(self.learners)}")
        if not self.task_spaces or len(set(self.task_spaces)) != len(self.task_spaces):
            raise ConfigError(f"task_spaces: need distinct values, got {list(self.task_spaces)}")
        if not self.large_scale > 0:
            raise ConfigError(f"large_scale: must be > 0, got {self.large_scale}")
        grid = {condition_name(lr, ts) for lr in self.learners for ts in self.task_spaces}
        unknown = [c for c in self.skip if c not in grid]
        if unknown:
            raise ConfigError(f"skip: {unknown[0]!r} is not a condition of {sorted(grid)}")
        if grid <= set(self.skip):
            raise ConfigError("skip: leaves no condition to run")
        period = self.teacher.get("period", self.demo_every)
        if period != self.demo_every:
            raise ConfigError(
                f"teacher.period: {period!r} contradicts demo_every = {self.demo_every}; "
                "set demo_every only"
            )
        for label, v in self.variants.items():
            if not isinstance(v, dict) or "learner" not in v:
                raise ConfigError(f"variants.{label}: expected a table with a 'learner' name")
            unknown_keys = set(v) - {"learner", "teacher", "learner_params"}
            if unknown_keys:
                raise ConfigError(f"variants.{label}: unknown key(s) {sorted(unknown_keys)}")
        # any registered learner (a ``--learners`` subset keeps the others' tables) or a variant
        known = [*LEARNERS, *(label for label in self.variants if label not in LEARNERS)]
        for key, value in self.learner_params.items():
            if key not in known:
                raise ConfigError(
                    f"learner_params.{key}: not a learner or variant name; known: "
                    f"{', '.join(known)}"
                )
            if not isinstance(value, dict):
                raise ConfigError(
                    f"learner_params.{key}: expected a table of parameters for learner {key!r}, "
                    f"got {value!r}"
                )

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Preset:
        return build_dataclass(cls, dict(d))

    def to_dict(self) -> dict[str, Any]:
        return dict(dataclass_to_dict(self))

    def replace(self, **overrides: Any) -> Preset:
        """A copy with fields overridden (``None`` values are ignored), validated again."""
        d = self.to_dict()
        d.update({k: v for k, v in overrides.items() if v is not None})
        return Preset.from_dict(d)

    @property
    def conditions(self) -> list[tuple[str, str]]:
        """``(learner, task_space)`` pairs, learners outermost, less ``skip``."""
        return [
            (lr, ts)
            for lr in self.learners
            for ts in self.task_spaces
            if condition_name(lr, ts) not in self.skip
        ]

    def run_specs(self) -> list[RunSpec]:
        """Every run of the sweep, conditions outermost, repetitions innermost."""
        specs = []
        for learner, task_space in self.conditions:
            condition = condition_name(learner, task_space)
            for k in range(self.seeds):
                specs.append(
                    RunSpec(
                        condition=condition,
                        learner=learner,
                        task_space=task_space,
                        seed_index=k,
                        config=self.run_config(
                            learner, task_space, run_seed(self.root_seed, condition, k)
                        ),
                    )
                )
        return specs

    def run_config(self, label: str, task_space: str, seed: int) -> RunConfig:
        """The run of ``label`` (a learner or a variant's name) in ``task_space``."""
        variant = self.variants.get(label, {})
        learner = str(variant.get("learner", label))
        # the learner's table, then the variant label's (if it has one), then the variant's own
        own = self.learner_params.get(label, {}) if label != learner else {}
        params = {
            **self.learner_params.get(learner, {}),
            **own,
            **variant.get("learner_params", {}),
        }
        teacher: dict[str, Any] = dict(variant.get("teacher", self.teacher))
        if learner in TEACHING_LEARNERS:
            teacher = {**teacher, "period": self.demo_every}
        elif learner not in ACTIVE_LEARNERS:
            teacher = {}
        return RunConfig.from_dict(
            {
                "env": self.env,
                "env_params": dict(self.env_params),
                "learner": learner,
                "learner_params": params,
                "teacher": teacher,
                "movements": self.movements,
                "eval_every": self.eval_every,
                "seed": seed,
                "task_space": task_space,
                "task_space_scale": self.large_scale if task_space == "large" else None,
                "benchmark": self.benchmark,
                "batch": self.batch,
            }
        )


#: ``paper``: the paper's protocol (algorithms §8). ``quick``: the same conditions, 4 seeds and 1250
#: movements, evaluated every 250 movements with a demonstration every 150 (9 of them), sized
#: to finish in under 10 minutes on 2 cores (docs/reproduce.md gives the measured time).
def as_written(preset: Preset) -> Preset:
    """``preset`` with the paper's §5.2 low level read literally for the goal learners
    (``sgim.learners.sagg_riac.PAPER_LOW_LEVEL``) and the paper's inverse model for the others,
    named ``<name>-as-written``."""
    params = {
        lr: dict(PAPER_LOW_LEVEL) if lr in GOAL_LEARNERS else {"inverse": dict(PAPER_INVERSE)}
        for lr in preset.learners
    }
    return preset.replace(name=f"{preset.name}-as-written", learner_params=params)


_PAPER = Preset(name="paper", seeds=10, movements=5000, eval_every=250, demo_every=150)
_QUICK = Preset(name="quick", seeds=4, movements=1250, eval_every=250, demo_every=150)
#: ``<name>-as-written``: the same protocol with the paper's low level (:func:`as_written`).
PRESETS: dict[str, Preset] = {
    p.name: p for base in (_PAPER, _QUICK) for p in (base, as_written(base))
}

#: ``teachers`` (docs/sgim_acts.md): the outcome space's first coordinate splits the teaching set
#: in two halves at its median (rounded): specialist A knows ``y0 <= split``, B (noisy, sd 0.1)
#: the rest, C shows outcomes only; one demonstration costs ``TEACHER_COST`` movements for all
TEACHER_SPLIT = {"rare-hidden": 0.35, "rare": 0.33, "fishing": 0.05}
TEACHER_COST = 500.0
TEACHER_NOISE = 0.1


def teacher_set(split: float, cost: float = TEACHER_COST) -> dict[str, dict[str, Any]]:
    """Specialists A (``y0 <= split``), B (``y0 >= split``, noisy) and outcome-only C."""
    return {
        "A": {"region": [[[-1e9, -1e9], [split, 1e9]]], "cost": cost},
        "B": {"region": [[[split, -1e9], [1e9, 1e9]]], "noise_sd": TEACHER_NOISE, "cost": cost},
        "C": {"outcome_only": True, "cost": cost},
    }


def teachers_preset(env: str) -> Preset:
    """SAGG-RIAC, SGIM-D with the omniscient teacher and with A and B alone (SGIM-D cannot use
    outcome-only C), and SGIM-ACTS with {A, B, C} on ``env``."""
    ts = teacher_set(TEACHER_SPLIT[env])
    return Preset(
        name=f"teachers-{env}" if env != "rare-hidden" else "teachers",
        env=env,
        learners=(SAGG_RIAC, SGIM_D, "sgim-d-A", "sgim-d-B", SGIM_ACTS),
        seeds=10,
        movements=5000,
        eval_every=250,
        demo_every=150,
        variants={
            "sgim-d-A": {"learner": SGIM_D, "teacher": dict(ts["A"])},
            "sgim-d-B": {"learner": SGIM_D, "teacher": dict(ts["B"])},
            SGIM_ACTS: {"learner": SGIM_ACTS, "teacher": ts},
        },
    )


#: ``teachers`` runs on ``rare-hidden``, whose isolated square SAGG-RIAC rarely finds alone (1 run
#: of 20; on ``rare`` it does, and a teacher barely matters: ``teachers-rare``, docs/sgim_acts.md)
PRESETS["teachers"] = teachers_preset("rare-hidden")
PRESETS["teachers-rare"] = teachers_preset("rare")
PRESETS["teachers-fishing"] = teachers_preset("fishing")


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: where it goes and what it runs."""

    condition: str
    learner: str
    task_space: str
    seed_index: int
    config: RunConfig

    @property
    def key(self) -> str:
        return f"{self.condition}/seed-{self.seed_index}"

    @property
    def rel_dir(self) -> str:
        return f"{RUNS_DIR}/{self.condition}/seed-{self.seed_index}"

    def task(self, out: Path) -> dict[str, Any]:
        """The JSON-able argument of :func:`run_one`."""
        return {
            "key": self.key,
            "dir": str((out / self.rel_dir).resolve()),
            "config": self.config.to_dict(),
        }


__all__ = [
    "ALL_LEARNERS",
    "PRESETS",
    "Preset",
    "RunSpec",
    "as_written",
    "run_seed",
    "teacher_set",
]
