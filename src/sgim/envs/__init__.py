"""Environments behind one protocol; ``make_env(name, **params)`` builds one by name."""

from __future__ import annotations

import dataclasses
from typing import Any, Protocol, TypeVar

from sgim.config import ConfigError, build_dataclass
from sgim.envs.arm import ARM_PRESETS, PlanarArm
from sgim.envs.base import Environment, Outcomes, Status, check_actions

__all__ = [
    "ENV_NAMES",
    "Environment",
    "Outcomes",
    "PlanarArm",
    "Status",
    "check_actions",
    "check_env_name",
    "make_env",
]

#: names accepted by ``make_env`` (``arm`` is the 7-joint preset)
ENV_NAMES = ("arm", *ARM_PRESETS, "fishing", "rare", "rare-hidden")


def check_env_name(name: str) -> None:
    """``ConfigError`` naming ``env`` unless ``name`` is one of ``ENV_NAMES``."""
    if name not in ENV_NAMES:
        raise ConfigError(
            f"env: unknown environment {name!r}; choose one of {', '.join(ENV_NAMES)}"
        )


def make_env(name: str, /, **params: Any) -> Environment:
    """Build an environment by name; ``params`` override the preset's defaults.

    Parameters are checked as learner parameters are (``sgim.config.build_dataclass``): a
    ``ConfigError`` (a ``ValueError``) names ``env_params.<field>`` and the value for an unknown
    name or a wrong type; the environment's ``__post_init__`` checks the ranges.
    """
    check_env_name(name)
    if name == "fishing":
        from sgim.envs.fishing import FishingRod

        return _construct(FishingRod, name, {}, params)
    if name in ("rare", "rare-hidden"):
        from sgim.envs.rare import RARE_PRESETS, RareRegion

        return _construct(RareRegion, name, dict(RARE_PRESETS[name]), params)
    if name == "arm":
        return _construct(PlanarArm, name, dict(ARM_PRESETS["arm7"]), params)
    return _construct(PlanarArm, name, dict(ARM_PRESETS[name]), params)


class _Named(Protocol):
    name: str


_E = TypeVar("_E", bound=_Named)


def _construct(cls: type[_E], name: str, preset: dict[str, Any], params: dict[str, Any]) -> _E:
    """``cls`` from the preset overridden by ``params``; ``name`` is make_env's to set, not a
    parameter."""
    allowed = {f.name for f in dataclasses.fields(cls) if f.init} - {"name"}  # type: ignore[arg-type]
    for key in params:
        if key not in allowed:
            raise ConfigError(
                f"env_params.{key}: unknown parameter for {name!r}; "
                f"known: {', '.join(sorted(allowed))}"
            )
    env = build_dataclass(cls, {**preset, **params}, "env_params")
    env.name = name
    return env
