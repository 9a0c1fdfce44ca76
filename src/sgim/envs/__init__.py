"""Environments behind one protocol; ``make_env(name, **params)`` builds one by name."""

from __future__ import annotations

from typing import Any

from sgim.envs.arm import ARM_PRESETS, PlanarArm
from sgim.envs.base import Environment, Outcomes, Status, check_actions

__all__ = [
    "ENV_NAMES",
    "Environment",
    "Outcomes",
    "PlanarArm",
    "Status",
    "check_actions",
    "make_env",
]

#: names accepted by ``make_env`` (``arm`` is the 7-joint preset)
ENV_NAMES = ("arm", *ARM_PRESETS, "fishing", "rare", "rare-hidden")


def make_env(name: str, **params: Any) -> Environment:
    """Build an environment by name; ``params`` override the preset's defaults.

    Raises ``ValueError`` naming an unknown environment or parameter.
    """
    if name == "fishing":
        from sgim.envs.fishing import FishingRod

        return _construct(FishingRod, name, {}, params)
    if name in ("rare", "rare-hidden"):
        from sgim.envs.rare import RARE_PRESETS, RareRegion

        return _construct(RareRegion, name, dict(RARE_PRESETS[name]), params)
    if name == "arm":
        return _construct(PlanarArm, name, dict(ARM_PRESETS["arm7"]), params)
    if name in ARM_PRESETS:
        return _construct(PlanarArm, name, dict(ARM_PRESETS[name]), params)
    raise ValueError(f"env: unknown environment {name!r}; choose one of {', '.join(ENV_NAMES)}")


def _construct(cls: Any, name: str, preset: dict[str, Any], params: dict[str, Any]) -> Any:
    import dataclasses
    import inspect

    if dataclasses.is_dataclass(cls):
        allowed = {f.name for f in dataclasses.fields(cls) if f.init and not f.name.startswith("_")}
    else:
        allowed = set(inspect.signature(cls).parameters)
    allowed.discard("name")
    for key in params:
        if key not in allowed:
            raise ValueError(
                f"env_params.{key}: unknown parameter for {name!r}; "
                f"known: {', '.join(sorted(allowed))}"
            )
    merged = {**preset, **params}
    try:
        env = cls(**merged)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"env ({name}): {exc}") from None
    env.name = name
    return env
