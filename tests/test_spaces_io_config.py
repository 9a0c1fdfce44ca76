"""Boxes, atomic pickle-free state files, configuration parsing and validation."""

from __future__ import annotations

import hashlib
import json
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from sgim.config import ConfigError, build_dataclass, coerce_fields, parse_assignments
from sgim.io import atomic_savez, atomic_write_json, load_state, save_state
from sgim.spaces import Box


def test_box_sample_contains_and_scale() -> None:
    box = Box([0.0, -1.0], [2.0, 1.0])
    pts = box.sample(np.random.default_rng(0), 1000)
    assert pts.shape == (1000, 2)
    assert box.contains(pts).all()
    big = box.scaled(20.0)
    np.testing.assert_allclose(big.size, [40.0, 40.0])
    np.testing.assert_allclose(big.centre, box.centre)
    assert big.volume == pytest.approx(400 * box.volume)
    assert not box.contains([2.5, 0.0])


@pytest.mark.parametrize(
    ("low", "high", "match"),
    [([0, 0], [1], "differ"), ([1.0], [1.0], "low < high"), ([0.0], [np.inf], "finite")],
)
def test_box_rejects_bad_bounds(low: list[float], high: list[float], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        Box(low, high)


def test_state_round_trip_keeps_arrays_json_and_rng(tmp_path: Path) -> None:
    rng = np.random.default_rng(7)
    rng.random(3)
    state = {
        "rng": dict(rng.bit_generator.state),
        "nested": {"a": np.arange(6).reshape(2, 3), "flag": True, "x": None},
        "items": [np.zeros(2), 3, "s"],
    }
    save_state(tmp_path / "s.npz", state)
    back = load_state(tmp_path / "s.npz")
    np.testing.assert_array_equal(back["nested"]["a"], state["nested"]["a"])
    assert back["nested"]["flag"] is True and back["nested"]["x"] is None
    assert back["items"][1:] == [3, "s"]
    other = np.random.default_rng(0)
    other.bit_generator.state = back["rng"]
    assert other.random() == rng.random()


def test_savez_is_byte_reproducible_and_refuses_objects(tmp_path: Path) -> None:
    arrays = {"b": np.linspace(0, 1, 7), "a": np.eye(3)}
    atomic_savez(tmp_path / "1.npz", arrays)
    time.sleep(1.1)  # zip timestamps have a 2 s resolution; np.savez would differ here
    atomic_savez(tmp_path / "2.npz", arrays)
    digest = [hashlib.sha256((tmp_path / f"{i}.npz").read_bytes()).hexdigest() for i in (1, 2)]
    assert digest[0] == digest[1]
    with pytest.raises(TypeError, match="object"):
        atomic_savez(tmp_path / "3.npz", {"o": np.array([{}], dtype=object)})
    assert not (tmp_path / "3.npz").exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []


@pytest.mark.parametrize(
    ("compress", "method"), [(True, zipfile.ZIP_DEFLATED), (False, zipfile.ZIP_STORED)]
)
def test_state_files_deflated_or_stored_load_alike(
    tmp_path: Path, compress: bool, method: int
) -> None:
    """Checkpoints are written stored (``compress=False``), results deflated: both load back."""
    state = {"a": np.arange(1000.0), "b": {"c": np.zeros((30, 2)), "n": 4}}
    save_state(tmp_path / "s.npz", state, compress=compress)
    with zipfile.ZipFile(tmp_path / "s.npz") as zf:
        assert {info.compress_type for info in zf.infolist()} == {method}
    back = load_state(tmp_path / "s.npz")
    np.testing.assert_array_equal(back["a"], state["a"])
    np.testing.assert_array_equal(back["b"]["c"], state["b"]["c"])
    assert back["b"]["n"] == 4


def test_atomic_json_writes_whole_file(tmp_path: Path) -> None:
    atomic_write_json(tmp_path / "d" / "x.json", {"v": np.float64(1.5), "n": np.int64(2)})
    assert json.loads((tmp_path / "d" / "x.json").read_text()) == {"n": 2, "v": 1.5}


@dataclass(frozen=True)
class Inner:
    rate: float = 0.5
    count: int = 3

    def __post_init__(self) -> None:
        if self.rate < 0:
            raise ValueError(f"rate must be >= 0, got {self.rate}")


@dataclass(frozen=True)
class Outer:
    inner: Inner = field(default_factory=Inner)
    name: str = "x"
    pair: tuple[float, float] = (0.1, 0.2)


def test_build_dataclass_nested_and_coerced() -> None:
    got = build_dataclass(Outer, {"inner": {"rate": 1, "count": 4}, "pair": [1, 2]})
    assert got == Outer(Inner(1.0, 4), "x", (1.0, 2.0))


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"bogus": 1}, r"^bogus: unknown parameter"),
        ({"inner": {"count": 1.5}}, r"^inner.count: expected an integer, got 1.5"),
        ({"inner": {"rate": -1.0}}, r"rate must be >= 0, got -1.0"),
        ({"name": 3}, r"^name: expected a string"),
        ({"pair": [1]}, r"^pair: expected 2 values"),
    ],
)
def test_build_dataclass_errors_name_field_and_value(
    params: dict[str, object], message: str
) -> None:
    with pytest.raises(ConfigError, match=message):
        build_dataclass(Outer, params)


@dataclass
class Listed:
    angles: list[float] | None = None
    signs: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        coerce_fields(self)


def test_lists_and_optional_tuples_are_coerced_by_element() -> None:
    got = build_dataclass(Listed, {"angles": (1, 2.5), "signs": [1, -1]}, "env_params")
    assert got.angles == [1.0, 2.5] and type(got.angles[0]) is float and got.signs == (1, -1)
    assert build_dataclass(Listed, {"angles": None}).angles is None
    cases: list[tuple[dict[str, object], str]] = [
        ({"angles": "up"}, r"^env_params.angles: expected a list, got 'up'"),
        ({"angles": [0.0, "x"]}, r"^env_params.angles: expected a number, got 'x'"),
        ({"angles": [[0.0]]}, r"^env_params.angles: expected a number, got \[0.0\]"),
        ({"signs": [1, True]}, r"^env_params.signs: expected an integer, got True"),
    ]
    for params, message in cases:
        with pytest.raises(ConfigError, match=message):
            build_dataclass(Listed, params, "env_params")


def test_coerce_fields_checks_direct_construction() -> None:
    assert Listed(angles=[0, 1]).angles == [0.0, 1.0]  # ints become the same floats
    with pytest.raises(ConfigError, match=r"^angles: expected a number, got 'a'"):
        Listed(angles=["a"])  # type: ignore[list-item]


def test_parse_assignments_dotted_and_json_values() -> None:
    got = parse_assignments(["learner_params.interest.g_max=50", "env=arm50", "x=[1, 2]"])
    assert got == {"learner_params": {"interest": {"g_max": 50}}, "env": "arm50", "x": [1, 2]}
    with pytest.raises(ConfigError, match="key=value"):
        parse_assignments(["novalue"])


def test_git_source_changed_sees_edits_and_new_files(tmp_path: Path) -> None:
    """Provenance: a result records whether the code differed from the recorded commit."""
    import shutil
    import subprocess

    from sgim.provenance import git_source_changed

    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    outside = tmp_path / "plain"
    outside.mkdir()
    assert git_source_changed(outside) is None  # not a checkout
    repo = tmp_path / "repo"
    (repo / "pkg").mkdir(parents=True)
    (repo / "pkg" / "a.py").write_text("x = 1\n")
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-C", str(repo)]
    subprocess.run([*git, "init", "-q"], check=True)
    subprocess.run([*git, "add", "."], check=True)
    subprocess.run([*git, "commit", "-qm", "one"], check=True)
    assert git_source_changed(repo / "pkg") is False
    (repo / "pkg" / "a.py").write_text("x = 2\n")
    assert git_source_changed(repo / "pkg") is True
    subprocess.run([*git, "checkout", "-q", "--", "."], check=True)
    (repo / "pkg" / "b.py").write_text("y = 1\n")  # an untracked file counts too
    assert git_source_changed(repo / "pkg") is True
    (repo / "other.txt").write_text("elsewhere\n")  # outside the folder: ignored
    (repo / "pkg" / "b.py").unlink()
    assert git_source_changed(repo / "pkg") is False
