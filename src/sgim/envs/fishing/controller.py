"""Bezier joint trajectories from 24 action parameters (paper §5.1, algorithms §7).

Action layout: ``a[4 j : 4 j + 4] = (initial, middle, final, duration)`` of joint ``j``, each in
``[-1, 1]`` and mapped affinely onto its range (``INITIAL``, ``MIDDLE``, ``FINAL``, ``DURATION``).
A cast has two phases:

1. *wind-up*, ``0 <= t < T_w``: every joint goes from the rest posture ``q_rest`` to its initial
   point ``P0`` along ``q_rest + (P0 - q_rest) S(t / T_w)``, ``S(u) = 3u^2 - 2u^3`` (zero velocity
   at both ends); the hook stays above the water (initial ranges keep the rod raised);
2. *stroke*, ``t >= T_w``: joint ``j`` follows the quadratic Bezier curve
   ``B(s) = (1-s)^2 P0 + 2 s (1-s) P1 + s^2 P2`` with ``s = min(1, (t - T_w) / T_j)``, then holds
   ``P2``. Final ranges point the rod forward and down so that the hook, hanging from the tip in the
   final posture, would be below the water: every cast ends with a landing.

The servos receive the reference position and, as feed-forward, the reference velocity
(``dB/dt = 2 ((1-s)(P1-P0) + s (P2-P1)) / T_j`` during the stroke, 0 after it).
"""

from __future__ import annotations

import numpy as np

from sgim.envs.fishing.model import N_JOINTS
from sgim.types import FloatArray

#: default rest posture (rad): rod raised 1.1 rad above horizontal, pointing forward (+x), the
#: hook hanging 0.9 m above the water
REST = np.array([0.0, -0.6, 0.3, 0.0, -0.8, 0.0])
#: ranges (rad) of the initial Bezier points, one row per joint j1..j6: rod raised (elevation
#: 0.7 to 3.2 rad, i.e. up to pointing backwards), hook in the air. At the backward corner of
#: these ranges a hook held there would reach the water behind the pier: that is the rare region.
INITIAL = np.array([[-0.4, 0.4], [-1.2, -0.5], [0.0, 0.6], [-0.3, 0.3], [-2.0, -0.8], [-0.4, 0.4]])
#: ranges (rad) of the middle (control) points: wide, both sides of the stroke
MIDDLE = np.array([[-0.8, 0.8], [-1.4, 0.3], [-0.4, 1.0], [-1.0, 1.0], [-2.6, 1.0], [-0.8, 0.8]])
#: ranges (rad) of the final points: rod forward, elevation -0.5 to 0.4 rad, tip below the
#: line length (2.4 m) above the water so the hanging hook is under water: every cast lands
FINAL = np.array([[-0.6, 0.6], [-0.3, 0.0], [0.0, 0.3], [-0.3, 0.3], [-0.1, 0.2], [-0.4, 0.4]])
#: range (s) of every joint's stroke duration
DURATION = (0.5, 1.0)
#: default wind-up time (s) from the rest posture to the initial points
WINDUP = 0.3


def _lerp(a: FloatArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
    return lo + (a + 1.0) * 0.5 * (hi - lo)


def decode(actions: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Map ``(B, 24)`` actions in ``[-1, 1]`` to ``P0, P1, P2`` (rad), ``T`` (s), all ``(B, 6)``.

    Each parameter maps affinely: ``lo + (a + 1) / 2 * (hi - lo)`` over its range.
    """
    a = actions.reshape(-1, N_JOINTS, 4)
    p0 = _lerp(a[..., 0], INITIAL[:, 0], INITIAL[:, 1])
    p1 = _lerp(a[..., 1], MIDDLE[:, 0], MIDDLE[:, 1])
    p2 = _lerp(a[..., 2], FINAL[:, 0], FINAL[:, 1])
    dur = _lerp(a[..., 3], np.full(N_JOINTS, DURATION[0]), np.full(N_JOINTS, DURATION[1]))
    return p0, p1, p2, dur


def references(
    rest: FloatArray,
    p0: FloatArray,
    p1: FloatArray,
    p2: FloatArray,
    dur: FloatArray,
    t: FloatArray,
    windup: float = WINDUP,
    out: FloatArray | None = None,
) -> FloatArray:
    """Servo references ``(B, n, 12)`` at ascending times ``t >= 0`` ``(n,)`` (s).

    ``[..., :6]`` are the reference positions, ``[..., 6:]`` the reference velocities (formulas
    in the module docstring; the stroke as ``P0 + s c1 + s^2 c2`` with ``c1 = 2 (P1 - P0)``,
    ``c2 = P0 - 2 P1 + P2``). ``p0, p1, p2, dur`` are ``(B, 6)``, ``rest`` is ``(6,)``; ``out``
    is filled if given.
    """
    b, n = p0.shape[0], t.shape[0]
    if out is None:
        out = np.empty((b, n, 2 * N_JOINTS))
    q, v = out[..., :N_JOINTS], out[..., N_JOINTS:]
    k = int(np.searchsorted(t, windup))  # steps t[:k] < windup are in the wind-up
    if k:
        u = (t[:k] / windup)[None, :, None]
        d0 = (p0 - rest)[:, None, :]
        q[:, :k] = rest + d0 * (u * u * (3.0 - 2.0 * u))
        v[:, :k] = d0 * (6.0 / windup * u * (1.0 - u))
    if k < n:
        T = dur[:, None, :]
        s = np.minimum((t[None, k:, None] - windup) / T, 1.0)
        a0 = p0[:, None, :]
        c1 = 2.0 * (p1 - p0)[:, None, :]
        c2 = (p0 - 2.0 * p1 + p2)[:, None, :]
        q[:, k:] = a0 + s * (c1 + s * c2)
        v[:, k:] = np.where(s < 1.0, (c1 + 2.0 * s * c2) / T, 0.0)
    return out
