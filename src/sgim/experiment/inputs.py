"""What a run's results depend on (its *inputs*), and the refusal to resume a run whose
inputs changed, naming the input."""

from __future__ import annotations

import dataclasses
import importlib
import json
from importlib import metadata
from typing import Any

from sgim import __version__
from sgim.config import ConfigError, build_dataclass, dataclass_to_dict
from sgim.experiment.run_config import RunConfig, Setup
from sgim.io import file_sha256, json_value


def run_inputs(setup: Setup) -> dict[str, Any]:
    """What a run's results depend on: the resolved configuration (every parameter, defaults
    filled in, so equivalent configurations compare equal), the SHA-256 of each file it names,
    the sgim version, and for an environment that names its physics ``engine`` (a package, e.g.
    the fishing rod's ``"mujoco"``) that package's installed version: another release of the
    engine changes the physics, so a run is not continued or skipped under one it was not made
    with."""
    config = setup.config
    d = config.to_dict()
    d["task_space_scale"] = config.scale
    params = getattr(setup.learner, "params", None)
    if dataclasses.is_dataclass(params) and not isinstance(params, type):
        d["learner_params"] = dataclass_to_dict(params)
    env = setup.env
    if dataclasses.is_dataclass(env) and not isinstance(env, type):
        fields = [
            f.name
            for f in dataclasses.fields(env)
            if f.init and f.name != "name" and not f.name.startswith("_")
        ]
        try:
            d["env_params"] = json_value({k: getattr(env, k) for k in fields})
        except TypeError:
            pass  # not JSON-able: compare the parameters as given
    from sgim.teaching.factory import TEACHING_LEARNERS, TeacherParams

    if config.learner in TEACHING_LEARNERS:
        d["teacher"] = dataclass_to_dict(build_dataclass(TeacherParams, config.teacher, "teacher"))
    files = {}
    for name, path in (
        ("benchmark", config.benchmark),
        ("teacher.teaching_set", config.teacher.get("teaching_set")),
        ("teacher.file", config.teacher.get("file")),
    ):
        if isinstance(path, str):
            try:
                files[name] = {"path": path, "sha256": file_sha256(path)}
            except OSError as exc:
                raise ConfigError(f"{name}: cannot read {path} ({exc.strerror or exc})") from None
    inputs: dict[str, Any] = {"config": json_value(d), "files": files, "sgim": __version__}
    engine = getattr(env, "engine", None)
    if isinstance(engine, str):
        inputs["engine"] = {engine: _release(engine)}
    return inputs


def _release(package: str) -> str:
    """The installed release of ``package``: its distribution's version, else (a build without
    package metadata) its module's ``__version__``."""
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return str(getattr(importlib.import_module(package), "__version__", "unknown"))


#: parameters added to sgim whose value here does exactly what the sgim before them did (checked
#: by a bit-identity test when added): a record without one of them is equal to a configuration
#: with that value, so runs recorded before the parameter existed resume and are skipped
COMPATIBLE_ADDITIONS: dict[str, Any] = {
    "learner_params.goals_per_ask": 1,
    "learner_params.evaluation_inverse": None,
}


def check_inputs(stored: Any, current: dict[str, Any], where: str) -> None:
    """Refuse to continue a run whose recorded inputs differ from ``current``, naming the input.

    A parameter absent from the record was added to sgim after the run started: refused too
    (its default need not reproduce what that sgim did), with a message that says so, unless
    it has the value of :data:`COMPATIBLE_ADDITIONS`, which does."""
    if not isinstance(stored, dict):
        raise ConfigError(f"out: {where} has no valid record of its inputs")
    diff = _first_diff(stored.get("config"), current["config"], "")
    if diff is not None:
        key, old, new = diff
        if old is _ABSENT:
            raise ConfigError(
                f"{key}: the run being resumed was recorded by an sgim without this parameter "
                f"(now {_shown(new)}); finish it with that sgim or start a new run ({where})"
            )
        raise ConfigError(
            f"{key}: the run being resumed has {_shown(old)}, the command asks for {_shown(new)} "
            f"({where})"
        )
    old_files, new_files = stored.get("files") or {}, current["files"]
    for name in sorted(set(old_files) | set(new_files)):
        old_f, new_f = old_files.get(name) or {}, new_files.get(name) or {}
        if old_f.get("sha256") != new_f.get("sha256"):
            raise ConfigError(
                f"{name}: the contents of {new_f.get('path', old_f.get('path'))} changed since "
                f"the run started (sha256 {str(old_f.get('sha256'))[:12]} then, "
                f"{str(new_f.get('sha256'))[:12]} now); restore the file or start a new run"
            )
    # a record without engine versions was made before sgim recorded them: not compared
    engines = stored.get("engine") or {}
    if not isinstance(engines, dict):
        raise ConfigError(f"out: {where} has no valid record of its engine ({engines!r})")
    for name, old_v in sorted(engines.items()):
        new_v = (current.get("engine") or {}).get(name)
        if old_v != new_v:
            raise ConfigError(
                f"engine.{name}: the run was made with {name} {old_v}, this is {new_v}; use that "
                f"release (pip install {name}=={old_v}) or start a new run ({where})"
            )
    if stored.get("sgim") != current["sgim"]:
        raise ConfigError(
            f"sgim: the run being resumed was made by sgim {stored.get('sgim')}, this is "
            f"{current['sgim']}; finish it with that version or start a new run"
        )


def check_same_config(prior: RunConfig, config: RunConfig) -> None:
    """The resume check of a run recorded without inputs (an older sgim): the configurations as
    given must be equal, naming the first field that differs."""
    a, b = prior.to_dict(), config.to_dict()
    diff = [k for k in a if a[k] != b.get(k)]
    if diff:
        k = diff[0]
        raise ConfigError(f"{k}: the run being resumed has {a[k]!r}, the command asks for {b[k]!r}")


#: a key missing from a recorded configuration
_ABSENT = object()


def _shown(value: Any) -> str:
    """A recorded value in a refusal: its repr, a table (e.g. a whole inverse model set on one
    side only) as its compact JSON, either cut to 100 characters."""
    text = json.dumps(value, sort_keys=True) if isinstance(value, dict) else repr(value)
    return text if len(text) <= 100 else f"{text[:97]}..."


def _first_diff(a: Any, b: Any, prefix: str) -> tuple[str, Any, Any] | None:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            diff = _first_diff(a.get(k, _ABSENT), b.get(k), f"{prefix}.{k}" if prefix else k)
            if diff is not None:
                return diff
        return None
    if a is _ABSENT and prefix in COMPATIBLE_ADDITIONS and b == COMPATIBLE_ADDITIONS[prefix]:
        return None
    return None if a == b else (prefix or "config", a, b)
