"""Documentation that cannot rot: every example and every Python block of the docs runs.

- Each script in ``examples/`` runs in a subprocess with a short budget
  (``SGIM_EXAMPLE_BUDGET``), must exit 0, write its figure or print its table, and show the
  behaviour it teaches (the error falls; the learnt policy beats the random one).
- Each fenced ``python`` block of ``README.md`` and ``docs/**/*.md`` is executed, in a fresh
  namespace in a temporary directory. HTML comments on the lines just above a block adapt it:
  ``<!-- docs-test: sub OLD => NEW -->`` (a shorter budget; OLD must occur in the block) or
  ``<!-- docs-test: skip REASON -->`` (needs what a test machine lacks, e.g. a SLURM cluster);
  a skipped block must still compile and every name it imports from ``sgim`` must exist.
"""

from __future__ import annotations

import ast
import importlib
import os
import re
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
DOC_FILES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)
DIRECTIVE = re.compile(r"<!--\s*docs-test:\s*(sub|skip)\b(.*?)-->")


def _table(stdout: str, first: str) -> list[list[str]]:
    """The rows after the header line starting with ``first``, up to the first non-row."""
    lines = stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(first))
    rows = []
    for line in lines[start + 1 :]:
        cells = line.split()
        if not cells or not re.fullmatch(r"-?\d+(\.\d+)?", cells[-1]):
            break
        rows.append(cells)
    return rows


def _check_custom_env(out: Path, stdout: str) -> None:
    rows = _table(stdout, "movements")
    assert len(rows) == 11
    for j in (1, 2):  # SAGG-RIAC learns the catapult with either low level
        assert float(rows[-1][j]) < 0.6 * float(rows[0][j])


def _check_file_teacher(out: Path, stdout: str) -> None:
    assert stdout.startswith("16 demonstrations from")
    header = (out / "demos.csv").read_text().splitlines()[0]
    assert header == "a0,a1,a2,a3,a4,a5,a6,y0,y1"
    rows = _table(stdout, "movements")
    assert len(rows) == 6
    for j in (1, 2):  # SGIM-D, SAGG-RIAC
        assert float(rows[-1][j]) < 0.5 * float(rows[0][j])


def _check_sweep(out: Path, stdout: str) -> None:
    assert "6 runs done, 0 failed on dask LocalCluster (2 workers)" in stdout
    for name in ("report.html", "summary.csv", "claims.json", "figures/F2.png"):
        assert (out / "sweep" / name).stat().st_size > 0
    conditions = [r[0] for r in _table(stdout, "condition")]
    assert conditions == ["random-small", "sagg-riac-small", "sgim-d-small"]


def _check_gym(out: Path, stdout: str) -> None:
    rows = _table(stdout, "policy")
    assert [r[0] for r in rows] == ["random", "SAGG-RIAC"]
    random_reward, learnt_reward = float(rows[0][-3]), float(rows[1][-3])
    assert learnt_reward > random_reward + 0.2  # the inverse model aims; random casts do not


@dataclass(frozen=True)
class Example:
    budget: int
    check: Callable[[Path, str], None]
    files: tuple[str, ...] = field(default=())


#: every example, its short budget, what it must write and show
EXPECTED = {
    "01_custom_env.py": Example(200, _check_custom_env, ("custom_env_error.png",)),
    "02_sgim_d_file_teacher.py": Example(300, _check_file_teacher, ("sgim_d_file_teacher.png",)),
    "03_dask_sweep.py": Example(60, _check_sweep),
    "04_gymnasium.py": Example(30, _check_gym),
}


def test_every_example_is_tested_and_short() -> None:
    assert sorted(EXPECTED) == [p.name for p in EXAMPLES]
    for p in EXAMPLES:
        assert len(p.read_text().splitlines()) <= 65, f"{p.name} is longer than an example"


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_runs(name: str, tmp_path: Path) -> None:
    ex = EXPECTED[name]
    env = {**os.environ, "MPLBACKEND": "Agg", "SGIM_EXAMPLE_BUDGET": str(ex.budget)}
    env["SGIM_EXAMPLE_OUT"] = str(tmp_path)
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / name)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    for f in ex.files:
        assert (tmp_path / f).stat().st_size > 1000, f"{name} did not write {f}"
    ex.check(tmp_path, proc.stdout)


@dataclass(frozen=True)
class Block:
    path: Path
    line: int
    code: str
    skip: str | None

    @property
    def id(self) -> str:
        return f"{self.path.relative_to(ROOT)}:{self.line}"


def _blocks() -> list[Block]:
    blocks = []
    for path in DOC_FILES:
        text = path.read_text(encoding="utf-8")
        for m in FENCE.finditer(text):
            line = text.count("\n", 0, m.start()) + 1
            code, skip = m.group(1), None
            above = []  # the directive lines just above the fence
            for prev in reversed(text[: m.start()].rstrip("\n").split("\n")):
                if not DIRECTIVE.search(prev):
                    break
                above.append(prev)
            for kind, arg in DIRECTIVE.findall("\n".join(reversed(above))):
                if kind == "skip":
                    skip = arg.strip() or "no reason given"
                    continue
                old, sep, new = arg.strip().partition(" => ")
                assert sep and old in code, f"{path.name}:{line}: stale docs-test sub {old!r}"
                code = code.replace(old, new)
            blocks.append(Block(path, line, code, skip))
    return blocks


BLOCKS = _blocks()


def test_the_docs_have_python_blocks() -> None:
    assert any(b.path.name == "README.md" for b in BLOCKS)
    assert len(BLOCKS) >= 4


@pytest.mark.parametrize("block", BLOCKS, ids=[b.id for b in BLOCKS])
def test_doc_block_runs(block: Block, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    compiled = compile(block.code, block.id, "exec")
    if block.skip is not None:
        for node in ast.walk(ast.parse(block.code)):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("sgim"):
                module = importlib.import_module(node.module or "")
                for alias in node.names:
                    assert hasattr(module, alias.name), f"{node.module}.{alias.name} is gone"
        pytest.skip(block.skip)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    exec(compiled, {"__name__": "__main__"})


def _resolve(dotted: str) -> object:
    """The object at ``dotted`` (``pkg.module.Name.attr``): the longest importable module prefix,
    then attributes."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj: object = importlib.import_module(".".join(parts[:i]))
        except ModuleNotFoundError:
            continue
        for name in parts[i:]:
            obj = getattr(obj, name)
        return obj
    raise ModuleNotFoundError(dotted)


def test_api_reference_targets_exist() -> None:
    """Every ``::: target`` of docs/api resolves, so the reference cannot point at moved code
    (``mkdocs build --strict`` in CI checks the same, with the docs extra installed)."""
    targets = [
        (page.name, t)
        for page in sorted((ROOT / "docs" / "api").glob("*.md"))
        for t in re.findall(r"^::: (\S+)", page.read_text(), re.M)
    ]
    assert len(targets) >= 40
    for page, target in targets:
        try:
            _resolve(target)
        except (ImportError, AttributeError) as exc:
            pytest.fail(f"docs/api/{page}: ::: {target} does not resolve ({exc})")


def test_every_docs_page_is_in_the_site_nav() -> None:
    nav = (ROOT / "mkdocs.yml").read_text()
    for page in sorted((ROOT / "docs").rglob("*.md")):
        rel = page.relative_to(ROOT / "docs").as_posix()
        assert f": {rel}" in nav, f"docs/{rel} is not in mkdocs.yml's nav"
