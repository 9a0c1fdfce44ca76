"""Teachers: the scripted unreached-goal choice, file replay and its validation, configuration."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sgim.config import ConfigError
from sgim.envs import make_env
from sgim.memory import Memory
from sgim.sets.data import GridCells, TeachingSet
from sgim.spaces import Box
from sgim.teaching import (
    TEACHING_LEARNERS,
    FileTeacher,
    ScriptedTeacher,
    Teacher,
    load_demonstrations,
    make_teacher,
    reached_mask,
)


def _teaching(n_a: int = 3) -> TeachingSet:
    """Three demonstrations in cells of a 4 x 4 grid over [-1, 1]^2 (half-diagonal 0.3536)."""
    grid = GridCells(Box.cube(2), (4, 4))
    outcomes = np.array([[-0.75, -0.75], [0.25, 0.25], [0.75, -0.25]])
    actions = np.linspace(-0.5, 0.5, 3 * n_a).reshape(3, n_a)
    return TeachingSet(actions, outcomes, grid.index(outcomes), grid, np.zeros(3))


def _memory(outcomes: list[list[float]], n_a: int = 3) -> Memory:
    m = Memory(n_a, 2)
    if outcomes:
        y = np.asarray(outcomes, dtype=float)
        m.add(np.zeros((len(y), n_a)), y)
    return m


def test_radius_is_the_half_diagonal_of_a_teaching_cell() -> None:
    t = _teaching()
    assert t.cell_half_diagonal == pytest.approx(np.hypot(0.5, 0.5) / 2)
    np.testing.assert_allclose(t.radius, np.full(3, 0.35355339), rtol=1e-6)


def test_reached_mask_boundary() -> None:
    targets = np.array([[0.0, 0.0], [1.0, 0.0]])
    m = _memory([[0.0, 0.3]])
    np.testing.assert_array_equal(reached_mask(m, targets, np.array([0.3, 0.3])), [True, False])
    np.testing.assert_array_equal(reached_mask(m, targets, np.array([0.29, 2.0])), [False, True])
    assert not reached_mask(_memory([]), targets, np.ones(2)).any()


def test_scripted_teacher_draws_among_unreached_goals_only() -> None:
    teacher = ScriptedTeacher(_teaching(), np.random.default_rng(0))
    # demonstrations 0 and 1 reached (within 0.35 of their y_demo), 2 not
    memory = _memory([[-0.6, -0.7], [0.3, 0.1]])
    picks = {teacher.demonstrate(memory).source for _ in range(200)}  # type: ignore[union-attr]
    assert picks == {2}
    demo = teacher.demonstrate(memory)
    assert demo is not None
    np.testing.assert_array_equal(demo.outcome, [0.75, -0.25])
    np.testing.assert_array_equal(demo.action, _teaching().actions[2])


def test_all_reached_means_any_demonstration_uniformly() -> None:
    teacher = ScriptedTeacher(_teaching(), np.random.default_rng(1))
    memory = _memory([[-0.75, -0.75], [0.25, 0.25], [0.75, -0.25]])
    counts = np.bincount(
        [teacher.demonstrate(memory).source for _ in range(3000)],  # type: ignore[union-attr]
        minlength=3,
    )
    np.testing.assert_allclose(counts / 3000, 1 / 3, atol=0.03)


def test_registered_demonstrations_count_as_reached_so_none_repeats_early() -> None:
    """A demonstration goes to memory (emulation), so all are given once before any repeats."""
    teaching = _teaching()
    teacher = ScriptedTeacher(teaching, np.random.default_rng(2))
    memory = _memory([])
    sources = []
    for _ in range(3):
        d = teacher.demonstrate(memory)
        assert d is not None
        memory.add(d.action, d.outcome)
        sources.append(d.source)
    assert sorted(sources) == [0, 1, 2]


def test_teacher_state_round_trip_replays_the_same_choices() -> None:
    a = ScriptedTeacher(_teaching(), np.random.default_rng(3), choice="random")
    a.demonstrate(_memory([]))
    snap = a.state()
    first = [a.demonstrate(_memory([])).source for _ in range(20)]  # type: ignore[union-attr]
    b = ScriptedTeacher(_teaching(), np.random.default_rng(99), choice="random")
    b.load_state(snap)
    assert [b.demonstrate(_memory([])).source for _ in range(20)] == first  # type: ignore[union-attr]
    assert isinstance(a, Teacher)


def test_cycle_choice_and_no_repeat() -> None:
    t = FileTeacher(
        np.zeros((3, 2)),
        np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]),
        np.random.default_rng(0),
        radius=0.1,
        choice="cycle",
        repeat=False,
    )
    got = [t.demonstrate(_memory([], 2)) for _ in range(4)]
    assert [d.source for d in got[:3]] == [0, 1, 2]  # type: ignore[union-attr]
    assert got[3] is None


# ----------------------------------------------------------------------------- files
A3 = Box.cube(3)
Y2 = Box.cube(2)
GOOD = [([0.1, -0.2, 0.3], [0.5, 0.5]), ([1.0, -1.0, 0.0], [-0.25, 0.75])]


def _write_csv(path: Path, rows: list[list[object]], header: str = "a0,a1,a2,y0,y1") -> Path:
    lines = [header] + [",".join(str(v) for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def _good_rows() -> list[list[object]]:
    return [[*a, *y] for a, y in GOOD]


def test_load_csv_and_json_give_the_same_demonstrations(tmp_path: Path) -> None:
    a_csv, y_csv = load_demonstrations(_write_csv(tmp_path / "d.csv", _good_rows()), A3, Y2)
    js = tmp_path / "d.json"
    js.write_text(json.dumps([{"action": a, "outcome": y} for a, y in GOOD]))
    a_js, y_js = load_demonstrations(js, A3, Y2)
    np.testing.assert_array_equal(a_csv, [a for a, _ in GOOD])
    np.testing.assert_array_equal(y_csv, [y for _, y in GOOD])
    np.testing.assert_array_equal(a_csv, a_js)
    np.testing.assert_array_equal(y_csv, y_js)


def test_csv_columns_in_any_order_with_extra_columns(tmp_path: Path) -> None:
    p = tmp_path / "d.csv"
    p.write_text("note,y1,a2,y0,a1,a0\nx,0.5,0.3,0.25,-0.2,0.1\n")
    a, y = load_demonstrations(p, A3, Y2)
    np.testing.assert_array_equal(a, [[0.1, -0.2, 0.3]])
    np.testing.assert_array_equal(y, [[0.25, 0.5]])


def test_a_teaching_set_file_is_a_valid_demonstrations_file(tmp_path: Path) -> None:
    t = _teaching()
    t.save(tmp_path / "teaching.json")
    a, y = load_demonstrations(tmp_path / "teaching.json", A3, Y2)
    np.testing.assert_array_equal(a, t.actions)
    np.testing.assert_array_equal(y, t.outcomes)


@pytest.mark.parametrize(
    ("row", "match"),
    [
        ([0.1, 0.2, 0.5, 0.5], r"row 2 \(line 3\): field columns: expected 5 values, got 4"),
        ([0.1, "nan", 0.3, 0.5, 0.5], r"row 2 \(line 3\): field action\[1\]: not finite"),
        ([0.1, 0.2, 1.5, 0.5, 0.5], r"row 2 \(line 3\): field action\[2\]: 1.5 outside \[-1, 1\]"),
        ([0.1, 0.2, 0.3, 0.5, -3.0], r"row 2 \(line 3\): field outcome\[1\]: -3.0 outside"),
        ([0.1, "abc", 0.3, 0.5, 0.5], r"row 2 \(line 3\): field action\[1\]: not a number"),
        ([0.1, 0.2, 0.3, "inf", 0.5], r"row 2 \(line 3\): field outcome\[0\]: not finite"),
    ],
)
def test_bad_csv_rows_are_rejected_naming_file_row_and_field(
    tmp_path: Path, row: list[object], match: str
) -> None:
    p = _write_csv(tmp_path / "bad.csv", [_good_rows()[0], row, _good_rows()[1]])
    with pytest.raises(ConfigError, match=r"bad\.csv: " + match):
        load_demonstrations(p, A3, Y2)


@pytest.mark.parametrize(
    ("item", "match"),
    [
        ({"action": [0.1, 0.2], "outcome": [0.0, 0.0]}, r"field action: expected 3 values, got 2"),
        ({"action": [0.1, 0.2, 0.3], "outcome": [0.0]}, r"field outcome: expected 2 values, got 1"),
        ({"action": [0.1, None, 0.3], "outcome": [0.0, 0.0]}, r"field action\[1\]: not a number"),
        ({"action": [0.1, 0.2, 0.3]}, r"field outcome: missing"),
        ({"action": [0.1, 0.2, -1.01], "outcome": [0, 0]}, r"field action\[2\]: -1.01 outside"),
    ],
)
def test_bad_json_rows_are_rejected(tmp_path: Path, item: dict[str, object], match: str) -> None:
    p = tmp_path / "bad.json"
    p.write_text(
        json.dumps({"demonstrations": [{"action": GOOD[0][0], "outcome": GOOD[0][1]}, item]})
    )
    with pytest.raises(ConfigError, match=r"bad\.json: row 2 \(demonstrations\[1\]\): " + match):
        load_demonstrations(p, A3, Y2)


def test_json_nan_is_rejected(tmp_path: Path) -> None:
    p = tmp_path / "nan.json"
    p.write_text('[{"action": [0.1, NaN, 0.3], "outcome": [0, 0]}]')
    with pytest.raises(ConfigError, match=r"row 1 \(\[0\]\): field action\[1\]: not finite"):
        load_demonstrations(p, A3, Y2)


def test_outcome_tolerance_widens_the_outcome_bounds(tmp_path: Path) -> None:
    p = _write_csv(tmp_path / "d.csv", [[0.0, 0.0, 0.0, 1.05, 0.0]])
    with pytest.raises(ConfigError, match="outcome"):
        load_demonstrations(p, A3, Y2)
    _, y = load_demonstrations(p, A3, Y2, outcome_tolerance=0.1)
    np.testing.assert_array_equal(y, [[1.05, 0.0]])  # recorded outcomes are kept as they are


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "empty file"),
        ("a0,a1,y0,y1\n", "missing column"),
        ("a0,a1,a2,y0,y1\n", "no demonstrations"),
    ],
)
def test_bad_csv_files(tmp_path: Path, text: str, match: str) -> None:
    p = tmp_path / "f.csv"
    p.write_text(text)
    with pytest.raises(ConfigError, match=match):
        load_demonstrations(p, A3, Y2)


def test_missing_and_malformed_files(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="file not found"):
        load_demonstrations(tmp_path / "nope.csv", A3, Y2)
    (tmp_path / "m.json").write_text("{")
    with pytest.raises(ConfigError, match="malformed JSON"):
        load_demonstrations(tmp_path / "m.json", A3, Y2)


# ----------------------------------------------------------------------------- make_teacher
def test_make_teacher_for_learners_without_teacher() -> None:
    env = make_env("arm3")
    rng = np.random.default_rng(0)
    assert TEACHING_LEARNERS == {"sgim-d", "demos-only"}
    assert make_teacher("sagg-riac", {}, env, rng) is None
    with pytest.raises(ConfigError, match="takes no teacher"):
        make_teacher("sagg-riac", {"period": 10}, env, rng)


def test_make_teacher_scripted_defaults_use_the_shipped_set() -> None:
    env = make_env("rare")
    t = make_teacher("sgim-d", {}, env, np.random.default_rng(0))
    assert isinstance(t, ScriptedTeacher)
    assert (t.period, t.first, t.choice) == (150, 0, "unreached")
    assert t.teaching.actions.shape[1] == 5 and len(t.teaching) >= 20


def test_make_teacher_file(tmp_path: Path) -> None:
    env = make_env("arm3")
    p = _write_csv(tmp_path / "d.csv", _good_rows())
    t = make_teacher(
        "demos-only", {"kind": "file", "file": str(p), "period": 40}, env, np.random.default_rng(0)
    )
    assert isinstance(t, FileTeacher)
    assert (t.period, t.choice, len(t)) == (40, "cycle", 2)
    # default radius: half-diagonal of a 13 x 8 cell over the outcome box [-1, 1]^2
    assert t.radius[0] == pytest.approx(np.hypot(2 / 13, 2 / 8) / 2)


@pytest.mark.parametrize(
    ("params", "match"),
    [
        ({"period": 0}, "period must be >= 1"),
        ({"first": -1}, "first must be >= 0"),
        ({"kind": "file"}, "file: required"),
        ({"file": "x.csv"}, "only for kind = 'file'"),
        ({"choice": "best"}, r"teacher\.choice: invalid value 'best'"),
        ({"colour": 1}, r"teacher\.colour: unknown parameter"),
        ({"radius": -0.1}, "radius must be > 0"),
        ({"teaching_set": "/nonexistent/t.json"}, "teacher.teaching_set: file not found"),
    ],
)
def test_make_teacher_rejects_bad_params(params: dict[str, object], match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        make_teacher("sgim-d", params, make_env("arm3"), np.random.default_rng(0))


def test_make_teacher_rejects_a_teaching_set_of_other_dimensions(tmp_path: Path) -> None:
    _teaching(n_a=4).save(tmp_path / "t.json")
    with pytest.raises(ConfigError, match="actions of 4 and outcomes of 2 dimensions"):
        make_teacher(
            "sgim-d",
            {"teaching_set": str(tmp_path / "t.json")},
            make_env("arm3"),
            np.random.default_rng(0),
        )
