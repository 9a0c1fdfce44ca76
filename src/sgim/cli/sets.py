"""``sgim sets``: build the benchmark and teaching sets of an environment (algorithms §5).

``sgim sets build --env fishing --out DIR --seed S`` pools random and SAGG-RIAC runs into an
apparent reachable space, draws the benchmark set (26 x 16 grid) and selects the teaching set
(13 x 8 grid, most reproducible known action per cell), then writes ``benchmark.json``,
``teaching.json``, ``reachable.npz`` and ``provenance.json`` into ``DIR``. The same seed gives the
same files. Copy them to ``src/sgim/data/<env>/`` to make them the environment's defaults.
"""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from sgim.config import ConfigError, load_toml, parse_assignments

sets_app = typer.Typer(
    name="sets",
    help="Benchmark and teaching sets over the apparent reachable space (algorithms §5).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
_console = Console(stderr=True)


@sets_app.callback()
def _sets() -> None:
    """Benchmark and teaching sets over the apparent reachable space (algorithms §5)."""


def _grid(text: str, field: str) -> tuple[int, ...]:
    try:
        shape = tuple(int(s) for s in text.lower().split("x"))
    except ValueError:
        raise ConfigError(f"{field}: expected e.g. 26x16, got {text!r}") from None
    if len(shape) < 1 or any(s < 1 for s in shape):
        raise ConfigError(f"{field}: cells per dimension must be >= 1, got {text!r}")
    return shape


@sets_app.command("build")
def build_command(
    out: Annotated[Path, typer.Option("--out", "-o", help="Directory to write the sets into.")],
    env: Annotated[
        str, typer.Option(help="Environment (arm, arm3, arm7, arm50, fishing, rare).")
    ] = "fishing",
    seed: Annotated[int, typer.Option(help="Seed of everything random in the sets.")] = 0,
    random_runs: Annotated[int, typer.Option(help="Random-babbling runs pooled.")] = 4,
    sagg_runs: Annotated[int, typer.Option(help="SAGG-RIAC runs pooled.")] = 4,
    movements: Annotated[int, typer.Option(help="Movements per pooled run.")] = 5000,
    oracle_points: Annotated[
        int, typer.Option(help="Extra points from env.sample_reachable (purpose-built envs only).")
    ] = 0,
    repeats: Annotated[int, typer.Option(help="Executions of each teaching candidate.")] = 10,
    max_candidates: Annotated[int, typer.Option(help="Candidates tried per teaching cell.")] = 20,
    benchmark_grid: Annotated[
        str, typer.Option(help="Benchmark grid, cells per dimension.")
    ] = "26x16",
    teaching_grid: Annotated[
        str, typer.Option(help="Teaching grid, cells per dimension.")
    ] = "13x8",
    workers: Annotated[int, typer.Option(help="Processes running the pooled runs.")] = 1,
    env_config: Annotated[
        Path | None, typer.Option("--env-config", help="TOML file of environment parameters.")
    ] = None,
    assignments: Annotated[
        list[str] | None, typer.Option("--set", help="Environment parameter, e.g. noise=0.01.")
    ] = None,
    no_actions: Annotated[
        bool, typer.Option("--no-actions", help="Leave the actions out of reachable.npz.")
    ] = False,
    force: Annotated[bool, typer.Option(help="Overwrite existing set files in --out.")] = False,
) -> None:
    """Pool runs, draw the benchmark set, select the teaching set, write them with provenance."""
    from sgim.io import writable_dir_problem
    from sgim.sets.building import build_sets, write_sets
    from sgim.sets.data import BENCHMARK_FILE, TEACHING_FILE

    problem = writable_dir_problem(out)
    if problem is not None:
        raise ConfigError(f"out: {problem}")
    env_params = load_toml(env_config) if env_config is not None else {}
    env_params.update(parse_assignments(assignments or []))
    bgrid = _grid(benchmark_grid, "benchmark_grid")
    tgrid = _grid(teaching_grid, "teaching_grid")
    if not force and any((out / f).exists() for f in (BENCHMARK_FILE, TEACHING_FILE)):
        raise ConfigError(f"out: {out} already holds sets; pass --force to overwrite them")
    command = (
        f"sgim sets build --env {env} --out {shlex.quote(str(out))} --seed {seed} "
        f"--random-runs {random_runs} --sagg-runs {sagg_runs} --movements {movements} "
        f"--oracle-points {oracle_points} --repeats {repeats} --max-candidates {max_candidates} "
        f"--benchmark-grid {benchmark_grid} --teaching-grid {teaching_grid}"
        + (f" --env-config {shlex.quote(str(env_config))}" if env_config is not None else "")
        + "".join(f" --set {shlex.quote(a)}" for a in assignments or [])
        + (" --no-actions" if no_actions else "")
    )
    try:
        built = build_sets(
            env,
            seed=seed,
            env_params=env_params,
            random_runs=random_runs,
            sagg_runs=sagg_runs,
            movements=movements,
            oracle_points=oracle_points,
            repeats=repeats,
            max_candidates=max_candidates,
            benchmark_grid=bgrid,
            teaching_grid=tgrid,
            workers=workers,
            command=command,
            log=lambda m: _console.print(escape(m), highlight=False),
        )
    except ConfigError:
        raise
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    files = write_sets(out, built, actions=not no_actions)
    prov = built.provenance
    table = Table(title=escape(f"sets of {env} (seed {seed})"), show_header=False)
    table.add_row("pooled outcomes", str(prov["pool_points"]))
    table.add_row("benchmark goals", str(prov["benchmark_goals"]))
    table.add_row("teaching demonstrations", str(prov["teaching_demonstrations"]))
    table.add_row("teaching executions", str(prov["teaching_executions"]))
    table.add_row(
        "wall time (s)",
        f"pool {prov['wall_s']['pool']:.1f}, teaching {prov['wall_s']['teaching']:.1f}",
    )
    table.add_row("files", escape(", ".join(str(f) for f in files)))
    Console().print(table)


__all__ = ["sets_app"]
