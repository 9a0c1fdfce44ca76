"""An analytic planar N-joint arm: action = joint angles, outcome = end-effector position.

The classic benchmark of the SAGG-RIAC literature (Baranes & Oudeyer 2013). Joint ``i`` turns by
``theta_i = a_i * joint_range`` relative to the previous link; link lengths are geometric,
``l_i ∝ length_ratio**i``, normalised to a total length of 1, so the reachable area lies in the
unit disc. The outcome is the end-effector position plus Gaussian noise of standard deviation
``noise``. The rest posture (all angles 0) is the straight arm, ``y_org = (1, 0)``.

``outcome_low``/``outcome_high`` set the outcome box (default ``[-1, 1]^2``), which is the
``small`` task space of a run. The two *classic* presets are the planar-arm settings of the
goal-babbling literature (Baranes & Oudeyer 2013 and the benchmarks of its Python library):

- ``arm50-classic``: 50 equal links, joints in ``[-pi/12, pi/12]``, outcome noise sd 0.02, task
  space ``[-2, 2]^2`` (about 4x the reachable area);
- ``arm7-classic``: 7 links each 1/1.5 of the previous (that library's "length ratio 1.5"),
  joints in ``[-pi/3, pi/3]``, noise 0.02, task space ``[-0.5, 1] x [-1, 1]``.

Each ships 100 test goals drawn uniformly in the reachable part of its task space
(:func:`reachable_goals`; ``sgim/data/<preset>/benchmark.json``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import least_squares

from sgim.config import coerce_fields
from sgim.envs.base import Outcomes, execute_analytic
from sgim.spaces import Box, FloatArray

#: named settings: joint count, joint range (radians), link length ratio (, noise, outcome box)
ARM_PRESETS: dict[str, dict[str, float | int | tuple[float, float]]] = {
    "arm3": {"joints": 3, "joint_range": np.pi / 2, "length_ratio": 0.6},
    "arm7": {"joints": 7, "joint_range": np.pi / 3, "length_ratio": 0.8},
    "arm50": {"joints": 50, "joint_range": np.pi / 3, "length_ratio": 1.0},
    "arm50-classic": {
        "joints": 50,
        "joint_range": np.pi / 12,
        "length_ratio": 1.0,
        "noise": 0.02,
        "outcome_low": (-2.0, -2.0),
        "outcome_high": (2.0, 2.0),
    },
    "arm7-classic": {
        "joints": 7,
        "joint_range": np.pi / 3,
        "length_ratio": 1.0 / 1.5,
        "noise": 0.02,
        "outcome_low": (-0.5, -1.0),
        "outcome_high": (1.0, 1.0),
    },
}


@dataclass
class PlanarArm:
    """Planar arm with ``joints`` revolute joints (see module docstring)."""

    joints: int = 7
    joint_range: float = float(np.pi / 3)
    length_ratio: float = 0.8
    noise: float = 0.005
    outcome_low: tuple[float, float] = (-1.0, -1.0)
    outcome_high: tuple[float, float] = (1.0, 1.0)
    name: str = "arm"
    _lengths: FloatArray = field(init=False, repr=False)
    _motor_space: Box = field(init=False, repr=False)
    _outcome_space: Box = field(init=False, repr=False)

    def __post_init__(self) -> None:
        coerce_fields(self)  # types, from the annotations; the ranges below
        if self.joints < 1:
            raise ValueError(f"joints must be a positive integer, got {self.joints}")
        if not 0 < self.joint_range <= np.pi:
            raise ValueError(f"joint_range must be in (0, pi], got {self.joint_range}")
        if not self.length_ratio > 0:
            raise ValueError(f"length_ratio must be > 0, got {self.length_ratio}")
        if self.noise < 0:
            raise ValueError(f"noise must be >= 0, got {self.noise}")
        for key in ("outcome_low", "outcome_high"):
            if max(abs(v) for v in getattr(self, key)) > 1e6:
                raise ValueError(f"{key} must be of magnitude <= 1e6, got {getattr(self, key)}")
        low, high = np.array(self.outcome_low), np.array(self.outcome_high)
        if not np.all(low < high):
            raise ValueError(
                f"outcome_low {low.tolist()} must be below outcome_high {high.tolist()}"
            )
        self._outcome_space = Box(low, high)
        lengths = self.length_ratio ** np.arange(self.joints, dtype=float)
        self._lengths = lengths / lengths.sum()
        self._motor_space = Box.cube(self.joints)

    @property
    def motor_space(self) -> Box:
        return self._motor_space

    @property
    def outcome_space(self) -> Box:
        return self._outcome_space

    @property
    def rest_outcome(self) -> FloatArray:
        return np.array([1.0, 0.0])

    def forward(self, actions: ArrayLike) -> FloatArray:
        """Noise-free end-effector positions of ``(B, joints)`` actions."""
        a = np.atleast_2d(np.asarray(actions, dtype=float))
        phi = np.cumsum(a * self.joint_range, axis=1)
        # elementwise product and a row-wise sum, not a BLAS matrix-vector product, whose
        # rounding can depend on the batch size: a movement's outcome must not
        x = (np.cos(phi) * self._lengths).sum(axis=1)
        y = (np.sin(phi) * self._lengths).sum(axis=1)
        return np.stack([x, y], axis=1)

    def execute(self, actions: ArrayLike, rng: np.random.Generator) -> Outcomes:
        return execute_analytic(self.forward, actions, self.motor_space, self.noise, rng)

    def params(self) -> dict[str, object]:
        return {
            "joints": self.joints,
            "joint_range": self.joint_range,
            "length_ratio": self.length_ratio,
            "noise": self.noise,
            "outcome_low": list(self.outcome_low),
            "outcome_high": list(self.outcome_high),
        }


def reachable_goals(
    arm: PlanarArm, box: Box, n: int, rng: np.random.Generator, *, tries: int = 8, tol: float = 1e-3
) -> FloatArray:
    """``n`` goals uniform in the part of ``box`` the arm can reach (noise-free).

    Rejection sampling: a uniform point of ``box`` inside the unit disc is kept when bounded
    least squares (``scipy.optimize.least_squares`` on the joint angles, ``tries`` random starts)
    brings the end effector within ``tol`` of it. Points the solver misses from every start are
    treated as unreachable, so the set can only err toward goals that are clearly reachable.
    """
    out: list[FloatArray] = []
    while len(out) < n:
        g = box.sample(rng)
        if float(np.linalg.norm(g)) > 1.0:
            continue
        for _ in range(tries):
            x0 = rng.uniform(-1.0, 1.0, arm.joints)
            fit = least_squares(lambda a, g=g: arm.forward(a[None])[0] - g, x0, bounds=(-1.0, 1.0))
            if float(np.linalg.norm(fit.fun)) < tol:
                out.append(g)
                break
    return np.array(out)
