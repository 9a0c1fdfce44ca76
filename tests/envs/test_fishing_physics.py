"""Physical believability of the fishing rod (docs/fishing.md "The line", "Contacts")."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from sgim.envs import Status
from sgim.envs.fishing import FishingRod
from sgim.envs.fishing.env import CastTrace
from sgim.envs.fishing.model import HOOK_RADIUS, LINE_LENGTH, LINE_PARTICLES, LINE_RADIUS


@pytest.fixture(scope="module")
def env() -> FishingRod:
    return FishingRod(noise=0.0)


def _pier_action() -> np.ndarray:
    """A cast built to hit the pier: the pitch joints wind up to the backward ends of their
    initial ranges and end at the low ends of their final ranges (middle points and durations
    mid-range); the hook swings back over the pier, onto it, and falls off behind it."""
    a = np.zeros(24)
    for j in (1, 2, 4):
        a[4 * j] = a[4 * j + 2] = -1.0
    return a


#: surfaces closer than this (m) touch: a fast point stops up to about a step's travel short of
#: the surface (``CONTACT_MARGIN``'s speculative contact), a slow one rests a little inside it
TOUCH = 0.02


def _contacts(env: FishingRod, tr: CastTrace) -> tuple[set[tuple[str, str]], float]:
    """Geom pairs touching (contact distance < ``TOUCH``) over a trace, and the deepest
    penetration (m) of a line point's sphere (particles and hook) into the pier box (signed
    distance of the centre to the box minus the sphere's radius; 0 if none)."""
    m = env.model
    d = mujoco.MjData(m)
    pairs: set[tuple[str, str]] = set()
    for q in tr.qpos:
        d.qpos[:] = q
        mujoco.mj_forward(m, d)
        for c in d.contact[: d.ncon]:
            if c.dist < TOUCH:
                pairs.add(tuple(sorted((m.geom(c.geom1).name, m.geom(c.geom2).name))))
    pier = m.geom("pier")
    q = np.abs(tr.points[:, 1:] - pier.pos) - pier.size
    dist = np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(q.max(axis=-1), 0.0)
    radius = np.array([LINE_RADIUS] * (LINE_PARTICLES - 1) + [HOOK_RADIUS])
    return pairs, float(np.max(np.maximum(radius - dist, 0.0)))


def test_line_stretch_on_50_random_casts(env: FishingRod) -> None:
    a = np.random.default_rng(50).uniform(-1.0, 1.0, (50, 24))
    total, segment = env.line_stretch(a).T
    assert np.all(np.isfinite(total)) and np.all(total > -1e-3)
    # issue 9: every one of these 50 casts within 3 % (measured: 2.74 % at most)
    assert total.max() <= 0.03
    assert np.median(total) < 0.015
    # the rubber-band line it replaced stretches several times more
    spring = FishingRod(noise=0.0, line="spring").line_stretch(a[:10])[:, 0]
    assert np.median(spring) > 3 * np.median(total[:10]) and np.median(spring) > 0.05


def test_line_stretch_matches_trace(env: FishingRod) -> None:
    a = np.random.default_rng(51).uniform(-1.0, 1.0, 24)
    tr = env.trace(a, extra=0.0)
    seg = np.linalg.norm(np.diff(tr.points, axis=1), axis=-1)
    assert seg.shape[1] == LINE_PARTICLES
    keep = tr.times <= tr.landing_time
    total = seg[keep].sum(axis=1).max() / LINE_LENGTH - 1.0
    assert env.line_stretch(a[None])[0, 0] == pytest.approx(total, abs=1e-9)


def test_hook_meets_the_pier_and_does_not_pass_through(env: FishingRod) -> None:
    tr = env.trace(_pier_action(), extra=0.3)
    assert tr.status == Status.OK and tr.outcome[0] < -0.8  # behind the pier
    pairs, depth = _contacts(env, tr)
    assert ("hook", "pier") in pairs and ("line4", "pier") in pairs
    # the line, pulled by the arm, presses into the pier by at most a few cm (the contact is as
    # stiff as the line's length limit and acts from CONTACT_MARGIN on)
    assert depth < 0.04
    # without the contacts the same cast drags the line through the pier
    free = FishingRod(noise=0.0)
    free.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert _contacts(free, free.trace(_pier_action(), extra=0.3))[1] > 0.2


def test_hook_stops_at_the_water(env: FishingRod) -> None:
    # after the landing (the first crossing of z = 0) the hook floats or is pulled out again by
    # the line; entering at up to ~20 m/s it dips a few cm (one step) but does not sink,
    # as it does without the water contact
    lowest = []
    for seed in range(4):
        a = np.random.default_rng(52 + seed).uniform(-1.0, 1.0, 24)
        tr = env.trace(a, extra=0.4)
        after = tr.times > tr.landing_time
        assert after.sum() > 150
        lowest.append(tr.hook[after, 2].min())
    assert min(lowest) > -0.06
    free = FishingRod(noise=0.0)
    free.model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    tr = free.trace(np.random.default_rng(52).uniform(-1.0, 1.0, 24), extra=0.4)
    assert tr.hook[:, 2].min() < -0.1


def test_line_designs_are_parameters() -> None:
    with pytest.raises(ValueError, match="line"):
        FishingRod(line="rope")
    chain = FishingRod(line="chain")
    assert chain.params()["line"] == "chain" and chain.start_status == Status.OK
    a = np.random.default_rng(53).uniform(-1.0, 1.0, (2, 24))
    assert np.allclose(chain.line_stretch(a), 0.0, atol=1e-9)  # rigid links
