"""The ``rare`` environments: the rare box, its corner signs and the presets."""

from __future__ import annotations

import numpy as np
import pytest

from sgim.envs import ENV_NAMES, make_env
from sgim.envs.rare import RARE_CENTRE, RareRegion


def test_default_signs_keep_the_rare_corner_near_plus_one() -> None:
    env = make_env("rare")
    assert env.params()["rare_signs"] == [1, 1, 1]
    box = env.rare_box
    np.testing.assert_array_equal(box.low[:3], [0.85] * 3)
    np.testing.assert_array_equal(box.high, np.ones(5))


def test_hidden_preset_puts_the_square_at_a_mixed_corner() -> None:
    assert "rare-hidden" in ENV_NAMES
    env = make_env("rare-hidden")
    assert isinstance(env, RareRegion) and env.name == "rare-hidden"
    assert (env.dims, env.rare_dims, env.rare_signs) == (6, 4, (1, 1, -1, -1))
    box = env.rare_box
    np.testing.assert_allclose(box.low[:4], [0.85, 0.85, -1.0, -1.0])
    np.testing.assert_allclose(box.high[:4], [1.0, 1.0, -0.85, -0.85])
    rng = np.random.default_rng(0)
    inside = box.sample(rng, 500)
    assert env.in_rare(inside).all()
    y = env.forward(inside)
    assert env.rare_outcomes.contains(y).all()  # type: ignore[attr-defined]
    # the all-plus corner of the default env is not rare here
    corner = np.ones((1, 6))
    assert not env.in_rare(corner)[0]
    assert not np.allclose(env.forward(corner)[0], RARE_CENTRE, atol=0.2)
    # uniform babbling almost never enters: (0.15 / 2)^4 = 3.2e-5
    assert env.in_rare(env.motor_space.sample(rng, 100_000)).mean() < 2e-4


@pytest.mark.parametrize("signs", [(1, 1), (1, 0, 1), (1, 1, 2), "abc", 5, (True, 1, 1)])
def test_bad_signs_name_the_field(signs: object) -> None:
    with pytest.raises(ValueError, match="rare_signs"):
        make_env("rare", rare_signs=signs)


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"rare_side": "wide"}, r"^env_params.rare_side: expected a number, got 'wide'$"),
        ({"dims": 5.5}, r"^env_params.dims: expected an integer, got 5.5$"),
        ({"rare_signs": [1, True, 1]}, r"^env_params.rare_signs: expected an integer, got True$"),
        ({"rare_signs": [1, 0, 1]}, r"^env_params: rare_signs must be 3 values, each 1 or -1"),
    ],
)
def test_parameters_are_checked_by_their_annotations(
    params: dict[str, object], message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        make_env("rare", **params)
