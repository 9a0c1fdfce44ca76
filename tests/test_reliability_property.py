"""Property test (issue 10): ``sgim run`` and ``sgim reproduce`` given random bad values (wrong
types, NaN, inf, huge and negative numbers, unknown keys, Rich markup, odd paths) exit with 0 or
2, never 1, print no traceback, and leave no directory behind on exit 2.

Validate-only: the runs themselves are replaced by a stub once everything has been checked (the
CLI, ``RunConfig``, ``build`` and the sweep's per-condition validation all run for real), so each
example takes milliseconds to a fraction of a second.
"""

from __future__ import annotations

import json
import signal
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sgim.cli_sweep  # noqa: F401 - registers reproduce
import sgim.experiment as experiment
import sgim.sweep as sweep
from sgim.cli import main

#: values as ``--set`` would parse them (JSON or raw text)
ODD_TEXT = [
    "[/x]",
    "[test]",
    "[bold]x",
    "NaN",
    "-Infinity",
    "Infinity",
    "1e400",
    "-1e309",
    "../../etc",
    "a\\b",
    "\u0661",
    " ",
    "",
    "{",
    "[1,",
    "null",
    "true",
    "é/ü",
    "x][",
]
NUMBERS = st.one_of(
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from([0, -1, 2**63, 2**64, -(2**63) - 1, 10**400]),
    st.floats(allow_nan=True, allow_infinity=True),
)
JSON_VALUES = st.recursive(
    st.one_of(NUMBERS, st.booleans(), st.none(), st.sampled_from(ODD_TEXT), st.text(max_size=8)),
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4), inner, max_size=2)
    ),
    max_leaves=6,
)


def _as_text(value: Any) -> str:
    if isinstance(value, str):
        return value
    try:
        return json.dumps(value)  # NaN/Infinity as JSON's extensions, parsed back by --set
    except (TypeError, ValueError):
        return str(value)


RUN_KEYS = [
    "env",
    "learner",
    "movements",
    "eval_every",
    "seed",
    "task_space",
    "task_space_scale",
    "benchmark",
    "batch",
    "env_params.noise",
    "env_params.joints",
    "learner_params.eps_sim",
    "learner_params.explore_scale",
    "learner_params.interest.g_max",
    "learner_params.inverse.k_max",
    "teacher.period",
    "teacher.kind",
    "teacher.file",
    "teacher.teaching_set",
    "bogus",
    "env_params.bogus",
    "learner_params",
    "env_params.[/x]",
    "[red]k",
]
SWEEP_KEYS = [
    "env",
    "learners",
    "task_spaces",
    "seeds",
    "movements",
    "eval_every",
    "demo_every",
    "root_seed",
    "large_scale",
    "skip",
    "benchmark",
    "batch",
    "learner_params.sagg-riac.eps_sim",
    "learner_params.random",
    "teacher.period",
    "env_params.noise",
    "nope",
    "[/x]",
]
OUT_NAMES = st.sampled_from(["o", "o[/]", "[b]o", "sub/o", "o]", "ümlaut", "file/sub", "file"])


def _stub_loop(setup: Any, inputs: Any, out_dir: Path, progress: Any) -> dict[str, Any]:
    return {"movements": setup.config.movements, "final": {"mean_error": 0.0, "coverage": 0.0}}


def _validate_only_sweep(preset: Any, out: Any, *args: Any, **kwargs: Any) -> Any:
    out_dir = Path(out).resolve()
    problem = sweep.writable_dir_problem(out_dir)
    if problem is not None:
        raise sweep.ConfigError(f"out: {problem}")
    sweep.validate_runs(preset.run_specs()[:1])  # one condition: the sweep's own check, fast
    return sweep.SweepResult(out_dir, [], 0.0)


def _invoke(monkeypatch: pytest.MonkeyPatch, args: list[str]) -> int:
    monkeypatch.setattr(sys, "argv", ["sgim", *args])
    try:
        main()
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else 1
    return 0


def _check(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    args: list[str],
    out: str,
) -> None:
    before = {p.relative_to(tmp_path) for p in tmp_path.rglob("*")}
    capsys.readouterr()
    code = _invoke(monkeypatch, args)
    _, err = capsys.readouterr()
    assert code in (0, 2), (args, code, err)
    assert "Traceback" not in err and "internal error" not in err, (args, err)
    after = {p.relative_to(tmp_path) for p in tmp_path.rglob("*")}
    if code == 2:
        assert after == before, (args, after - before)
        assert len(err.strip().splitlines()) <= 6, err  # a usage box at most
    else:
        import shutil

        for new in sorted(after - before, key=lambda p: len(p.parts)):
            if len(new.parts) == 1:
                shutil.rmtree(tmp_path / new, ignore_errors=True)


@pytest.fixture
def sandbox(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file").write_text("x")
    monkeypatch.setattr(experiment, "_loop", _stub_loop)
    monkeypatch.setattr(sweep, "run_sweep", _validate_only_sweep)
    before = signal.getsignal(signal.SIGTERM)
    yield tmp_path
    signal.signal(signal.SIGTERM, before)


SETTINGS = settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    derandomize=True,
)


@SETTINGS
@given(
    assignments=st.lists(st.tuples(st.sampled_from(RUN_KEYS), JSON_VALUES), max_size=3),
    out=OUT_NAMES,
    options=st.lists(
        st.tuples(
            st.sampled_from(
                [
                    "--movements",
                    "--seed",
                    "--eval-every",
                    "--task-space-scale",
                    "--env",
                    "--learner",
                    "--task-space",
                    "--config",
                ]
            ),
            st.one_of(st.sampled_from(ODD_TEXT), NUMBERS.map(_as_text)),
        ),
        max_size=2,
    ),
)
def test_run_config_parsing_never_fails_internally(
    sandbox: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    assignments: list[tuple[str, Any]],
    out: str,
    options: list[tuple[str, str]],
) -> None:
    args = ["run", "--out", out, "--quiet", "--env", "arm3", "--movements", "10"]
    for flag, value in options:
        args += [flag, value]
    for key, value in assignments:
        args += ["--set", f"{key}={_as_text(value)}"]
    _check(sandbox, monkeypatch, capsys, args, out)


@SETTINGS
@given(
    assignments=st.lists(st.tuples(st.sampled_from(SWEEP_KEYS), JSON_VALUES), max_size=3),
    out=OUT_NAMES,
    options=st.lists(
        st.tuples(
            st.sampled_from(
                [
                    "--seeds",
                    "--movements",
                    "--workers",
                    "--learners",
                    "--env",
                    "--task-spaces",
                    "--scheduler",
                    "--preset",
                    "--config",
                ]
            ),
            st.one_of(st.sampled_from(ODD_TEXT), NUMBERS.map(_as_text)),
        ),
        max_size=2,
    ),
)
def test_reproduce_config_parsing_never_fails_internally(
    sandbox: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    assignments: list[tuple[str, Any]],
    out: str,
    options: list[tuple[str, str]],
) -> None:
    args = ["reproduce", "--out", out, "--quiet", "--no-report", "--env", "arm3"]
    for flag, value in options:
        args += [flag, value]
    for key, value in assignments:
        args += ["--set", f"{key}={_as_text(value)}"]
    _check(sandbox, monkeypatch, capsys, args, out)
