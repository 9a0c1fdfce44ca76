"""Axis-aligned boxes: the motor space ``A``, the outcome space and the task space ``Y``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sgim.types import FloatArray


@dataclass(frozen=True, eq=False)
class Box:
    """The box ``[low, high]`` in ``R^n`` (``low < high`` per dimension)."""

    low: FloatArray
    high: FloatArray

    def __init__(self, low: ArrayLike, high: ArrayLike) -> None:
        lo = np.array(low, dtype=float).reshape(-1)
        hi = np.array(high, dtype=float).reshape(-1)
        if lo.shape != hi.shape:
            raise ValueError(f"box bounds differ in size: low {lo.shape}, high {hi.shape}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ValueError(f"box bounds must be finite: low={lo.tolist()}, high={hi.tolist()}")
        if np.any(hi <= lo):
            raise ValueError(f"box needs low < high: low={lo.tolist()}, high={hi.tolist()}")
        lo.setflags(write=False)
        hi.setflags(write=False)
        object.__setattr__(self, "low", lo)
        object.__setattr__(self, "high", hi)

    @classmethod
    def cube(cls, dim: int, half_width: float = 1.0) -> Box:
        """The cube ``[-half_width, half_width]^dim``."""
        return cls(np.full(dim, -half_width), np.full(dim, half_width))

    @property
    def dim(self) -> int:
        return int(self.low.shape[0])

    @property
    def size(self) -> FloatArray:
        return self.high - self.low

    @property
    def centre(self) -> FloatArray:
        return (self.low + self.high) / 2.0

    @property
    def volume(self) -> float:
        return float(np.prod(self.size))

    def sample(self, rng: np.random.Generator, n: int | None = None) -> FloatArray:
        """Uniform samples: shape ``(dim,)`` if ``n`` is None, else ``(n, dim)``."""
        shape = (self.dim,) if n is None else (n, self.dim)
        return rng.uniform(self.low, self.high, size=shape)

    def contains(self, x: ArrayLike) -> NDArray[np.bool_]:
        """Whether each point (last axis) lies in the closed box."""
        p = np.asarray(x, dtype=float)
        return np.all((p >= self.low) & (p <= self.high), axis=-1)

    def clip(self, x: ArrayLike) -> FloatArray:
        return np.clip(np.asarray(x, dtype=float), self.low, self.high)

    def scaled(self, factor: float) -> Box:
        """The box with every side multiplied by ``factor`` around the same centre."""
        if not factor > 0:
            raise ValueError(f"scale factor must be > 0, got {factor}")
        half = self.size * factor / 2.0
        return Box(self.centre - half, self.centre + half)

    def to_json(self) -> dict[str, list[float]]:
        return {"low": self.low.tolist(), "high": self.high.tolist()}

    @classmethod
    def from_json(cls, d: dict[str, list[float]]) -> Box:
        return cls(d["low"], d["high"])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Box):
            return NotImplemented
        return bool(np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))

    def __hash__(self) -> int:
        return hash((self.low.tobytes(), self.high.tobytes()))

    def __repr__(self) -> str:
        return f"Box(low={self.low.tolist()}, high={self.high.tolist()})"
