"""A cheap analytic environment with an outcome region reached only by rare actions (tests, docs).

It reproduces in a few microseconds per movement the feature of the fishing experiment that
SGIM-D is about (paper §5.5: an isolated region "corresponds to a tiny subspace in the parameters
space"). Actions ``a ∈ A = [-1, 1]^n`` (``n = dims``, default 5); outcome ``y ∈ R^2``:

- **rare box** ``R``: the first ``rare_dims`` coordinates ``a_i`` with ``s_i a_i`` all in
  ``[1 - rare_side, 1]``, ``s = rare_signs`` (default all ``+1``: the corner where every
  coordinate is near 1), probability ``(rare_side / 2)^rare_dims`` under uniform babbling
  (``4.2e-4`` by default). There

      y = rare_centre + rare_half * (a_{r}, a_{r+1})          (r = rare_dims)

  a square of side ``2 * rare_half`` around ``rare_centre = (-0.55, -0.35)``, isolated from
- **the main region** elsewhere:

      y = (0.45 + 0.45 * tanh(1.2 * w0·a), 0.45 * tanh(1.2 * w1·a)),
      w0 = (1, ..., 1) / sqrt(n),  w1 = (1, -1, 1, ...) / sqrt(n)

  whose random-action outcomes concentrate around the "natural" point ``(0.45, 0)``, the outcome of
  the rest posture ``a = 0``.

Gaussian noise of standard deviation ``noise`` is added to each outcome coordinate.

With the default signs the rare corner lies where the main region's first outcome coordinate is
largest (all ``a_i`` near 1), so a learner that pushes toward that edge stumbles into it; the
preset ``rare-hidden`` (``RARE_PRESETS``: ``dims = 6``, ``rare_dims = 4``, signs
``(+1, +1, -1, -1)``) puts it at a corner that no extreme of the main map points to
(``docs/sgim_acts.md``), the setting where a teacher is worth asking.
``sample_reachable`` draws actions covering both regions (an oracle for building the sets).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sgim.config import coerce_fields
from sgim.envs.base import Outcomes, execute_analytic
from sgim.spaces import Box, FloatArray

RARE_CENTRE = (-0.55, -0.35)
#: named settings of :class:`RareRegion` (``make_env`` names)
RARE_PRESETS: dict[str, dict[str, object]] = {
    "rare": {},
    "rare-hidden": {"dims": 6, "rare_dims": 4, "rare_signs": (1, 1, -1, -1)},
}


@dataclass
class RareRegion:
    """The analytic map of the module docstring."""

    dims: int = 5
    rare_dims: int = 3
    rare_side: float = 0.15
    rare_half: float = 0.15
    noise: float = 0.01
    #: the corner of the rare box, ``+1`` or ``-1`` per rare coordinate (``None``: all ``+1``)
    rare_signs: tuple[int, ...] | None = None
    name: str = "rare"
    _w: FloatArray = field(init=False, repr=False)
    _signs: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        coerce_fields(self)  # types, from the annotations; the ranges below
        if self.rare_dims < 1 or self.dims < self.rare_dims + 2:
            raise ValueError(
                f"need rare_dims >= 1 and dims >= rare_dims + 2, got dims={self.dims}, "
                f"rare_dims={self.rare_dims}"
            )
        if not 0.0 < self.rare_side <= 2.0:
            raise ValueError(f"rare_side must be in (0, 2], got {self.rare_side}")
        if not 0.0 < self.rare_half <= 0.2:
            raise ValueError(f"rare_half must be in (0, 0.2], got {self.rare_half}")
        if self.noise < 0.0:
            raise ValueError(f"noise must be >= 0, got {self.noise}")
        signs = (1,) * self.rare_dims if self.rare_signs is None else self.rare_signs
        if len(signs) != self.rare_dims or any(v not in (1, -1) for v in signs):
            raise ValueError(
                f"rare_signs must be {self.rare_dims} values, each 1 or -1, got {self.rare_signs!r}"
            )
        self.rare_signs = signs
        self._signs = np.asarray(self.rare_signs, dtype=float)
        sign = np.where(np.arange(self.dims) % 2 == 0, 1.0, -1.0)
        self._w = np.stack([np.ones(self.dims), sign]) / np.sqrt(self.dims)

    @cached_property
    def motor_space(self) -> Box:
        return Box.cube(self.dims)

    @property
    def outcome_space(self) -> Box:
        return Box.cube(2)

    @property
    def rest_outcome(self) -> FloatArray:
        return np.array([0.45, 0.0])

    @property
    def rare_box(self) -> Box:
        """The region of ``A`` that maps to the isolated outcome square."""
        low, high = -np.ones(self.dims), np.ones(self.dims)
        r, s = self.rare_dims, self._signs
        low[:r] = np.where(s > 0, 1.0 - self.rare_side, -1.0)
        high[:r] = np.where(s > 0, 1.0, self.rare_side - 1.0)
        return Box(low, high)

    @property
    def rare_outcomes(self) -> Box:
        """The isolated outcome square (noise-free)."""
        c = np.asarray(RARE_CENTRE)
        return Box(c - self.rare_half, c + self.rare_half)

    def in_rare(self, actions: ArrayLike) -> NDArray[np.bool_]:
        a = np.atleast_2d(np.asarray(actions, dtype=float))
        return np.all(a[:, : self.rare_dims] * self._signs >= 1.0 - self.rare_side, axis=1)

    def forward(self, actions: ArrayLike) -> FloatArray:
        """Noise-free outcomes of ``(B, dims)`` actions."""
        a = np.atleast_2d(np.asarray(actions, dtype=float))
        # row-wise sums, not BLAS: the rounding of a matrix product can depend on the batch size
        m = np.tanh(1.2 * (a[:, None, :] * self._w[None, :, :]).sum(axis=2))
        main = np.stack([0.45 + 0.45 * m[:, 0], 0.45 * m[:, 1]], axis=1)
        r = self.rare_dims
        rare = np.asarray(RARE_CENTRE) + self.rare_half * a[:, r : r + 2]
        return np.where(self.in_rare(a)[:, None], rare, main)

    def execute(self, actions: ArrayLike, rng: np.random.Generator) -> Outcomes:
        return execute_analytic(self.forward, actions, self.motor_space, self.noise, rng)

    def sample_reachable(self, n: int, rng: np.random.Generator) -> FloatArray:
        """``n`` actions, half uniform in ``A`` and half uniform in the rare box (oracle)."""
        k = n // 2
        return np.concatenate([self.motor_space.sample(rng, n - k), self.rare_box.sample(rng, k)])

    def params(self) -> dict[str, object]:
        return {
            "dims": self.dims,
            "rare_dims": self.rare_dims,
            "rare_side": self.rare_side,
            "rare_half": self.rare_half,
            "noise": self.noise,
            "rare_signs": list(self.rare_signs or ()),
        }
