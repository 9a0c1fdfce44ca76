"""The analytic planar arm."""

from __future__ import annotations

import numpy as np
import pytest

from sgim.envs import PlanarArm, make_env


def test_forward_kinematics_known_postures() -> None:
    arm = PlanarArm(joints=2, joint_range=np.pi / 2, length_ratio=1.0, noise=0.0)
    y = arm.forward([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    np.testing.assert_allclose(y, [[1.0, 0.0], [0.0, 1.0], [0.5, 0.5]], atol=1e-12)
    np.testing.assert_allclose(arm.rest_outcome, [1.0, 0.0])


def test_noise_has_configured_std_and_uses_the_given_rng() -> None:
    arm = make_env("arm3", noise=0.02)
    a = np.zeros((20_000, 3))
    y1 = arm.execute(a, np.random.default_rng(1)).outcomes
    y2 = arm.execute(a, np.random.default_rng(1)).outcomes
    np.testing.assert_array_equal(y1, y2)
    assert np.std(y1[:, 0]) == pytest.approx(0.02, rel=0.03)


def test_presets_and_reachable_disc() -> None:
    arm = make_env("arm50", noise=0.0)
    assert arm.motor_space.dim == 50
    y = arm.execute(arm.motor_space.sample(np.random.default_rng(0), 500), np.random.default_rng(0))
    assert np.all(np.linalg.norm(y.outcomes, axis=1) <= 1.0 + 1e-9)
    # random babbling of a 50-joint arm curls up: outcomes concentrate near the base
    assert np.median(np.linalg.norm(y.outcomes, axis=1)) < 0.5


@pytest.mark.parametrize(
    ("bad", "match"),
    [
        (np.full((1, 3), np.nan), "row 0 is not finite"),
        (np.zeros((2, 4)), r"shape \(B, 3\)"),
        (np.array([[0.0, 0.0, 0.0], [0.0, 1.5, 0.0]]), "row 1 is outside"),
    ],
)
def test_bad_actions_raise(bad: np.ndarray, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make_env("arm3").execute(bad, np.random.default_rng(0))


def test_unknown_env_and_parameter_are_named() -> None:
    with pytest.raises(ValueError, match="unknown environment 'nope'"):
        make_env("nope")
    with pytest.raises(ValueError, match="env_params.wobble: unknown parameter"):
        make_env("arm", wobble=1)
    with pytest.raises(ValueError, match="joints must be a positive integer"):
        make_env("arm", joints=0)


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"noise": "x"}, r"^env_params.noise: expected a number, got 'x'$"),
        ({"joints": 2.5}, r"^env_params.joints: expected an integer, got 2.5$"),
        ({"outcome_low": [0, 0, 0]}, r"^env_params.outcome_low: expected 2 values"),
        ({"joint_range": float("inf")}, r"^env_params.joint_range: must be a finite number"),
        ({"outcome_high": [2e7, 1]}, r"^env_params: outcome_high must be of magnitude <= 1e6"),
        ({"name": "mine"}, r"^env_params.name: unknown parameter for 'arm'"),
    ],
)
def test_parameters_are_checked_by_their_annotations(
    params: dict[str, object], message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        make_env("arm", **params)


def test_numbers_become_the_same_floats_whichever_way_the_arm_is_built() -> None:
    direct = PlanarArm(joint_range=1, noise=0, outcome_low=(-2, -1))
    made = make_env("arm", joint_range=1, noise=0, outcome_low=[-2, -1])
    assert direct.params() == made.params()
    assert [type(v) for v in (direct.joint_range, direct.noise, *direct.outcome_low)] == [float] * 4
    with pytest.raises(ValueError, match=r"^noise: expected a number, got 'x'$"):
        PlanarArm(noise="x")  # type: ignore[arg-type]
