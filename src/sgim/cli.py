"""The ``sgim`` command line (typer).

Errors in what the user asked for print one line naming the field and value and exit with
code 2; set ``SGIM_DEBUG=1`` to see tracebacks of unexpected errors.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from sgim.config import ConfigError, load_toml, merge, parse_assignments

app = typer.Typer(
    name="sgim",
    help="Curiosity- and teacher-driven learning of motor skills (SAGG-RIAC, SGIM-D).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
console = Console()
err_console = Console(stderr=True)


class UserError(Exception):
    """Raised for bad input; printed as one line, exit code 2."""


def fail(message: str) -> None:
    raise UserError(message)


@app.command("run")
def run_command(
    out: Annotated[Path, typer.Option("--out", "-o", help="Run directory to create or resume.")],
    env: Annotated[
        str | None, typer.Option(help="Environment: arm, arm3, arm7, arm50, fishing, rare.")
    ] = None,
    learner: Annotated[
        str | None, typer.Option(help="Learner: random, sagg-riac, sgim-d, demos-only, sgim-acts.")
    ] = None,
    movements: Annotated[int | None, typer.Option(help="Movement budget.")] = None,
    eval_every: Annotated[int | None, typer.Option(help="Evaluate every N movements.")] = None,
    seed: Annotated[int | None, typer.Option(help="Seed of the run.")] = None,
    task_space: Annotated[str | None, typer.Option(help="small or large (20x each side).")] = None,
    task_space_scale: Annotated[
        float | None,
        typer.Option(help="Side multiplier of the task space (overrides --task-space)."),
    ] = None,
    config: Annotated[Path | None, typer.Option("--config", "-c", help="TOML config file.")] = None,
    assignments: Annotated[
        list[str] | None,
        typer.Option("--set", help="Override a config key, e.g. learner_params.eps_sim=-0.1."),
    ] = None,
    resume: Annotated[bool, typer.Option(help="Continue an interrupted run in --out.")] = False,
    quiet: Annotated[bool, typer.Option(help="No progress bar.")] = False,
) -> None:
    """Run one experiment: a learner on an environment, evaluated on the benchmark set."""
    from sgim.experiment import RunConfig, run

    d: dict[str, Any] = load_toml(config) if config is not None else {}
    explicit = {
        "env": env,
        "learner": learner,
        "movements": movements,
        "eval_every": eval_every,
        "seed": seed,
        "task_space": task_space,
        "task_space_scale": task_space_scale,
    }
    d = merge(d, {k: v for k, v in explicit.items() if v is not None})
    d = merge(d, parse_assignments(assignments or []))
    cfg = RunConfig.from_dict(d)
    if quiet:
        result = run(cfg, out, resume=resume)
    else:
        bar = _progress()
        task = bar.add_task(f"{cfg.learner} on {cfg.env}", total=cfg.movements)

        def on_progress(done: int, total: int, ev: Any) -> None:
            bar.start()  # shown from the first movement on, i.e. once the config is valid
            bar.update(task, completed=done)
            if ev is not None:
                label = f"{cfg.learner} on {cfg.env}  error {ev.mean_error:.3f}"
                bar.update(task, description=label)

        try:
            result = run(cfg, out, resume=resume, progress=on_progress)
        finally:
            bar.stop()
    final = result["final"]
    console.print(
        f"[bold]{out}[/]: {cfg.movements} movements, mean error {final['mean_error']:.4f}, "
        f"coverage {final['coverage']:.2f}"
    )


def _progress() -> Progress:
    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeRemainingColumn(),
        console=err_console,
        transient=False,
    )


@app.command("show")
def show_command(
    run_dir: Annotated[Path, typer.Argument(help="A run directory.")],
) -> None:
    """Print a summary of a run: configuration, evaluations, timing."""
    from sgim.experiment import CONFIG_FILE, load_run

    if not (run_dir / CONFIG_FILE).is_file():
        fail(f"run_dir: {run_dir} is not an sgim run directory (no {CONFIG_FILE})")
    try:
        data = load_run(run_dir)
    except (OSError, UnicodeDecodeError, ValueError, KeyError) as exc:
        fail(f"run_dir: {run_dir} holds an unreadable run ({exc})")
    cfg = data["record"]["config"]
    head = Table(title=f"run {run_dir}", show_header=False)
    for key in ("env", "learner", "movements", "eval_every", "seed", "task_space"):
        head.add_row(key, str(cfg[key]))
    status = "complete" if data["result"] is not None else "incomplete (resume with --resume)"
    head.add_row("status", status)
    console.print(head)
    table = Table(title="evaluation")
    for col in ("movement", "mean_error", "median_error", "q1_error", "q3_error", "coverage"):
        table.add_column(col, justify="right")
    for row in data["evaluations"]:
        table.add_row(
            str(int(row["movement"])),
            *(f"{row[c]:.4f}" for c in ("mean_error", "median_error", "q1_error", "q3_error")),
            f"{row['coverage']:.2f}",
        )
    console.print(table)
    if data["result"] is not None:
        t = data["result"]["timing_s"]
        console.print("time (s): " + ", ".join(f"{k} {float(v):.2f}" for k, v in t.items()))


@app.command("render")
def render_command(
    action_file: Annotated[
        Path, typer.Option(help='JSON file: a list of 24 numbers, or {"action": [...]}.')
    ],
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Output .gif (animation) or .png (still).")
    ],
    env: Annotated[str, typer.Option(help="Environment to render (fishing).")] = "fishing",
    seed: Annotated[int, typer.Option(help="Seed of the control noise.")] = 0,
    noise: Annotated[bool, typer.Option(help="Apply the calibrated control noise.")] = False,
) -> None:
    """Render one cast of the fishing rod through MuJoCo's offscreen renderer."""
    import numpy as np

    if env != "fishing":
        fail(f"env: only 'fishing' can be rendered, got {env!r}")
    if out.suffix.lower() not in (".gif", ".png"):
        fail(f"out: expected a .gif or .png file, got {str(out)!r}")
    try:
        raw = json.loads(action_file.read_text())
    except FileNotFoundError:
        fail(f"action_file: file not found: {action_file}")
    except (OSError, UnicodeDecodeError) as exc:
        fail(f"action_file: cannot read {action_file} ({exc})")
    except json.JSONDecodeError as exc:
        fail(f"action_file: {action_file} is not valid JSON ({exc})")
    values = raw.get("action") if isinstance(raw, dict) else raw
    try:
        action = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        fail(f"action_file: expected a list of numbers, got {values!r}")
    from sgim.envs import make_env
    from sgim.envs.fishing.render import RenderError, render_cast

    fishing = make_env("fishing", **({} if noise else {"noise": 0.0}))
    try:
        path = render_cast(action, out, env=fishing, rng=np.random.default_rng(seed))
    except ValueError as exc:
        fail(f"action_file: {exc}")
    except RenderError as exc:
        fail(str(exc))
    console.print(f"wrote {path}")


def _mount_subcommands() -> None:
    from sgim.cli_sets import sets_app
    from sgim.cli_sweep import register

    app.add_typer(sets_app, name="sets")
    register(app)


_mount_subcommands()


def main() -> None:
    """Console entry point: user errors exit 2 with one line, never a traceback.

    Typer runs in standalone mode: its own usage errors print and exit with code 2 and Ctrl-C
    exits with 130; sgim's ``ConfigError``/``UserError`` are caught here.
    """
    try:
        app()
    except (ConfigError, UserError) as exc:
        err_console.print(f"[red]error:[/] {exc}", highlight=False, soft_wrap=True)
        sys.exit(2)
    except SystemExit as exc:
        if exc.code == 130:
            err_console.print("interrupted; continue with the same command and --resume")
        raise
    except KeyboardInterrupt:
        err_console.print("interrupted; continue with the same command and --resume")
        sys.exit(130)
    except Exception as exc:  # noqa: BLE001 - last line of defence for users
        if os.environ.get("SGIM_DEBUG"):
            raise
        err_console.print(
            f"[red]internal error:[/] {type(exc).__name__}: {exc} (set SGIM_DEBUG=1 for details)",
            highlight=False,
        )
        sys.exit(1)


if __name__ == "__main__":
    main()
