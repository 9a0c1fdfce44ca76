"""``sgim reproduce`` and ``sgim report``: the paper's experiment over seeds and conditions.

``register(app)`` adds both commands to a typer app (``sgim.cli.app`` mounts them). Bad input
raises ``ConfigError`` (exit 2 through ``sgim.cli.main``). ``reproduce`` exits with code 1 when
some runs failed (they are listed in ``<out>/sweep.json`` and in the report; rerunning the
command retries them).
"""

from __future__ import annotations

import contextlib
import time
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.table import Table

from sgim.config import ConfigError, load_toml, merge, parse_assignments

console = Console()
err_console = Console(stderr=True)


def _split(text: str | None, field: str) -> list[str] | None:
    if text is None:
        return None
    items = [t.strip() for t in text.split(",") if t.strip()]
    if not items:
        raise ConfigError(f"{field}: expected a comma-separated list, got {text!r}")
    return items


def resolve_preset(
    preset: str,
    *,
    config: Path | None = None,
    assignments: list[str] | None = None,
    **overrides: Any,
) -> Any:
    """The preset named ``preset``, then the TOML ``config``, then explicit options, then
    ``--set key=value`` assignments (each later source wins)."""
    from sgim.sweep.preset import PRESETS, Preset

    if preset not in PRESETS:
        raise ConfigError(f"preset: unknown preset {preset!r}; choose one of {', '.join(PRESETS)}")
    d = PRESETS[preset].to_dict()
    if config is not None:
        d = merge(d, load_toml(config))
    d = merge(d, {k: v for k, v in overrides.items() if v is not None})
    d = merge(d, parse_assignments(assignments or []))
    return Preset.from_dict(d)


def reproduce_command(
    preset: Annotated[
        str,
        typer.Option(
            help="Protocol: quick (minutes), paper (algorithms §8), teachers (rare-hidden), "
            "teachers-rare or teachers-fishing (docs/sgim_acts.md); quick-as-written and "
            "paper-as-written use the paper's low level read literally."
        ),
    ] = "quick",
    out: Annotated[Path, typer.Option("--out", "-o", help="Sweep directory.")] = Path("results"),
    workers: Annotated[
        int | None, typer.Option(help="Worker processes (default: CPU count).")
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(help="Dask scheduler address, e.g. tcp://host:8786 or tls://host:8786."),
    ] = None,
    tls_ca_file: Annotated[
        Path | None, typer.Option(help="TLS: CA certificate of the cluster (with tls://).")
    ] = None,
    tls_cert: Annotated[Path | None, typer.Option(help="TLS: this client's certificate.")] = None,
    tls_key: Annotated[Path | None, typer.Option(help="TLS: this client's private key.")] = None,
    local_cluster: Annotated[
        bool, typer.Option("--local-cluster", help="Run on a dask LocalCluster of --workers.")
    ] = False,
    seeds: Annotated[int | None, typer.Option(help="Repetitions per condition.")] = None,
    movements: Annotated[int | None, typer.Option(help="Movements per run.")] = None,
    eval_every: Annotated[int | None, typer.Option(help="Evaluate every N movements.")] = None,
    demo_every: Annotated[
        int | None, typer.Option(help="Movements between demonstrations.")
    ] = None,
    env: Annotated[
        str | None, typer.Option(help="Environment (fishing, arm3, arm50, ...).")
    ] = None,
    learners: Annotated[
        str | None, typer.Option(help="Comma-separated learners (default: the preset's).")
    ] = None,
    task_spaces: Annotated[str | None, typer.Option(help="Comma-separated: small,large.")] = None,
    root_seed: Annotated[int | None, typer.Option(help="Root of every run's seed.")] = None,
    config: Annotated[
        Path | None, typer.Option("--config", "-c", help="TOML file of preset fields.")
    ] = None,
    assignments: Annotated[
        list[str] | None,
        typer.Option(
            "--set", help="Override a preset field, e.g. learner_params.sgim-d.epsilon=0.1"
        ),
    ] = None,
    report: Annotated[bool, typer.Option(help="Build report.html and summary.csv.")] = True,
    quiet: Annotated[bool, typer.Option(help="No progress display.")] = False,
) -> None:
    """Run a preset's learners x task spaces x seeds, then the report."""
    from sgim.io import writable_dir_problem
    from sgim.sweep.executors import check_scheduler_address, dask_executor, tls_security
    from sgim.sweep.runner import run_sweep

    p = resolve_preset(
        preset,
        config=config,
        assignments=assignments,
        seeds=seeds,
        movements=movements,
        eval_every=eval_every,
        demo_every=demo_every,
        env=env,
        learners=_split(learners, "learners"),
        task_spaces=_split(task_spaces, "task_spaces"),
        root_seed=root_seed,
    )
    if scheduler is not None and local_cluster:
        raise ConfigError("scheduler: give --scheduler or --local-cluster, not both")
    if scheduler is not None:
        check_scheduler_address(scheduler)
    security = tls_security(
        *(str(f) if f is not None else None for f in (tls_ca_file, tls_cert, tls_key))
    )
    if security is not None and scheduler is None:
        raise ConfigError("tls: the TLS options are for --scheduler tls://host:port")
    if workers is not None and workers < 1:
        raise ConfigError(f"workers: must be >= 1, got {workers}")
    problem = writable_dir_problem(out)
    if problem is not None:
        raise ConfigError(f"out: {problem}")
    n_runs = len(p.conditions) * p.seeds
    console.print(
        f"[bold]{escape(p.name)}[/]: {len(p.conditions)} conditions x {p.seeds} seeds = "
        f"{n_runs} runs of {p.movements} movements on {escape(p.env)} -> {escape(str(out))}",
        soft_wrap=True,
        highlight=False,
    )
    with contextlib.ExitStack() as stack:
        if scheduler is not None or local_cluster:
            executor, label = stack.enter_context(
                dask_executor(
                    scheduler, local_cluster=local_cluster, workers=workers, security=security
                )
            )
        else:
            executor, label = None, None
        progress = None if quiet else stack.enter_context(_progress())
        task = progress.add_task("runs", total=n_runs) if progress is not None else None

        def on_event(event: str, state: Any, result: Any) -> None:
            if progress is not None and task is not None and event != "start":
                done = result.count("done") + result.count("skipped")
                failed = result.count("failed")
                progress.update(
                    task,
                    completed=done + failed,
                    description=f"runs ({done} ok, {failed} failed)",
                )
            if event == "failed":
                err_console.print(
                    f"[red]failed[/] {escape(f'{state.key}: {state.error}')}",
                    highlight=False,
                    soft_wrap=True,
                )

        t0 = time.perf_counter()
        result = run_sweep(
            p, out, executor, workers=workers, executor_label=label, on_event=on_event
        )
        wall = time.perf_counter() - t0
    console.print(
        f"{result.count('done')} runs done, {result.count('skipped')} already done, "
        f"{result.count('failed')} failed in {wall:.1f} s",
        soft_wrap=True,
    )
    if report:
        _report(out)
    if result.failed:
        err_console.print(
            f"[red]{len(result.failed)} runs failed[/]; errors in {escape(str(out))}/sweep.json; "
            "rerun the same command to retry them",
            soft_wrap=True,
            highlight=False,
        )
        raise typer.Exit(1)


def report_command(
    results: Annotated[Path, typer.Argument(help="A sweep directory (sgim reproduce --out).")] = (
        Path("results")
    ),
    html: Annotated[
        Path | None, typer.Option("--html", help="Where to write the report (default: inside).")
    ] = None,
) -> None:
    """Rebuild report.html, summary.csv and claims.json from the saved runs only."""
    _report(results, html)


def _report(results: Path, html: Path | None = None) -> None:
    from sgim.analysis.report import build_report
    from sgim.io import writable_dir_problem

    if html is not None:
        problem = writable_dir_problem(html.parent)
        if problem is not None or html.is_dir():
            raise ConfigError(f"html: cannot write {html} ({problem or 'a directory'})")
    rep = build_report(results, html_path=html)
    table = Table(title="claims")
    for col in ("claim", "verdict", "numbers"):
        table.add_column(col, overflow="fold")
    colours = {"held": "green", "not held": "red", "not tested": "dim"}
    for c in rep.claims:
        table.add_row(escape(c.id), f"[{colours[c.verdict]}]{c.verdict}[/]", escape(c.summary))
    console.print(table)
    console.print(
        escape(f"report: {rep.html_path}\nsummary: {rep.summary_path}"),
        soft_wrap=True,
        highlight=False,
    )


def _progress() -> Progress:
    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=err_console,
    )


def register(app: typer.Typer) -> None:
    """Add ``reproduce`` and ``report`` to ``app``."""
    app.command("reproduce")(reproduce_command)
    app.command("report")(report_command)


__all__ = ["register", "reproduce_command", "report_command", "resolve_preset"]
