"""An analytic planar N-joint arm: action = joint angles, outcome = end-effector position.

The classic benchmark of the SAGG-RIAC literature (Baranes & Oudeyer 2013). Joint ``i`` turns by
``theta_i = a_i * joint_range`` relative to the previous link; link lengths are geometric,
``l_i ∝ length_ratio**i``, normalised to a total length of 1, so the reachable area lies in the
unit disc. The outcome is the end-effector position plus Gaussian noise of standard deviation
``noise``. The rest posture (all angles 0) is the straight arm, ``y_org = (1, 0)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from sgim.envs.base import Outcomes, Status, check_actions
from sgim.spaces import Box, FloatArray

#: named settings: joint count, joint range (radians), link length ratio
ARM_PRESETS: dict[str, dict[str, float | int]] = {
    "arm3": {"joints": 3, "joint_range": np.pi / 2, "length_ratio": 0.6},
    "arm7": {"joints": 7, "joint_range": np.pi / 3, "length_ratio": 0.8},
    "arm50": {"joints": 50, "joint_range": np.pi / 3, "length_ratio": 1.0},
}


@dataclass
class PlanarArm:
    """Planar arm with ``joints`` revolute joints (see module docstring)."""

    joints: int = 7
    joint_range: float = float(np.pi / 3)
    length_ratio: float = 0.8
    noise: float = 0.005
    name: str = "arm"
    _lengths: FloatArray = field(init=False, repr=False)
    _motor_space: Box = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if int(self.joints) != self.joints or self.joints < 1:
            raise ValueError(f"joints must be a positive integer, got {self.joints}")
        self.joints = int(self.joints)
        if not 0 < self.joint_range <= np.pi:
            raise ValueError(f"joint_range must be in (0, pi], got {self.joint_range}")
        if not self.length_ratio > 0:
            raise ValueError(f"length_ratio must be > 0, got {self.length_ratio}")
        if not self.noise >= 0:
            raise ValueError(f"noise must be >= 0, got {self.noise}")
        lengths = self.length_ratio ** np.arange(self.joints, dtype=float)
        self._lengths = lengths / lengths.sum()
        self._motor_space = Box.cube(self.joints)

    @property
    def motor_space(self) -> Box:
        return self._motor_space

    @property
    def outcome_space(self) -> Box:
        return Box.cube(2)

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
        a = check_actions(actions, self.motor_space)
        y = self.forward(a)
        if self.noise > 0:
            y = y + rng.normal(0.0, self.noise, size=y.shape)
        return Outcomes(y, np.full(len(y), Status.OK, dtype=np.int8))

    def params(self) -> dict[str, object]:
        return {
            "joints": self.joints,
            "joint_range": self.joint_range,
            "length_ratio": self.length_ratio,
            "noise": self.noise,
        }
