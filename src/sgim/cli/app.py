"""The ``sgim`` command line (typer).

Errors in what the user asked for print one line naming the field and value and exit with
code 2; set ``SGIM_DEBUG=1`` to see tracebacks of unexpected errors. Every user-given text is
escaped (``rich.markup.escape``) before Rich prints it. SIGTERM stops a command like Ctrl-C
(checkpoint kept, locks released, pool workers ended) and exits with code 143.
"""

from __future__ import annotations

import json
import os
import signal
import sys
from pathlib import Path
from types import FrameType
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from sgim.cli.sets import sets_app
from sgim.cli.sweep import register
from sgim.config import ConfigError, load_toml, merge, parse_assignments
from sgim.envs import ENV_NAMES  # the help lists the names the code accepts
from sgim.learners.registry import LEARNERS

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
    env: Annotated[str | None, typer.Option(help=f"Environment: {', '.join(ENV_NAMES)}.")] = None,
    learner: Annotated[str | None, typer.Option(help=f"Learner: {', '.join(LEARNERS)}.")] = None,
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
        name = escape(f"{cfg.learner} on {cfg.env}")
        task = bar.add_task(name, total=cfg.movements)

        shown: list[bool] = []

        def on_progress(done: int, total: int, ev: Any) -> None:
            if not shown:  # shown from the first movement on, i.e. once the config is valid
                bar.start()
                shown.append(True)
            bar.update(task, completed=done)
            if ev is not None:
                label = f"{name}  error {ev.mean_error:.3f}"
                bar.update(task, description=label)

        try:
            result = run(cfg, out, resume=resume, progress=on_progress)
        finally:
            if shown:
                bar.stop()
    final = result["final"]
    console.print(
        f"[bold]{escape(str(out))}[/]: {cfg.movements} movements, "
        f"mean error {final['mean_error']:.4f}, coverage {final['coverage']:.2f}",
        highlight=False,
        soft_wrap=True,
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
    from sgim.experiment.rundir import CONFIG_FILE, load_run

    if not (run_dir / CONFIG_FILE).is_file():
        fail(f"run_dir: {run_dir} is not an sgim run directory (no {CONFIG_FILE})")
    try:
        data = load_run(run_dir)
    except (OSError, UnicodeDecodeError, ValueError, KeyError, ConfigError) as exc:
        fail(f"run_dir: {run_dir} holds an unreadable run ({exc})")
    cfg = data["record"]["config"]
    head = Table(title=escape(f"run {run_dir}"), show_header=False)
    for key in ("env", "learner", "movements", "eval_every", "seed", "task_space"):
        head.add_row(key, escape(str(cfg.get(key, "?"))))
    for key in ("env_params", "learner_params", "teacher"):  # as given: what the run changed
        if cfg.get(key):
            head.add_row(key, escape(json.dumps(cfg[key], sort_keys=True)))
    if data["problem"] is None:
        status = "complete"
    elif data["result"] is None:
        status = "incomplete (resume with --resume)"
    else:
        status = f"damaged: {data['problem']} (repair with --resume: it runs again)"
    head.add_row("status", escape(status))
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
    if data["problem"] is None:
        t = data["result"].get("timing_s") or {}
        try:
            times = ", ".join(f"{escape(str(k))} {float(v):.2f}" for k, v in t.items())
        except (TypeError, ValueError, AttributeError):
            times = "unreadable"
        console.print("time (s): " + times, highlight=False)
        b = data["result"].get("budget")
        if isinstance(b, dict):
            try:
                used = ", ".join(
                    f"{escape(str(k))} {float(v):.1%}" for k, v in b.items() if k != "exact_replays"
                )
                console.print(
                    f"budget: {used}; exact replays {float(b['exact_replays']):.1%} "
                    "of inverse-model movements",
                    highlight=False,
                )
            except (TypeError, ValueError, KeyError):
                console.print("budget: unreadable", highlight=False)
        summary = data["result"].get("learner")
        summary = summary if isinstance(summary, dict) else {}
        refused, names = summary.get("refused_teachers"), summary.get("teachers")
        if isinstance(refused, list) and refused:
            console.print(
                "out of budget: " + ", ".join(_teacher_label(names, i) for i in refused),
                highlight=False,
            )


def _teacher_label(names: object, index: object) -> str:
    """``teacher 1 (B)``: a teacher by its index in ``result.json``'s ``learner.teachers``."""
    if (
        isinstance(names, list)
        and isinstance(index, int)
        and not isinstance(index, bool)
        and 0 <= index < len(names)
    ):
        return escape(f"teacher {index} ({names[index]})")
    return escape(f"teacher {index}")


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
    if seed < 0:
        fail(f"seed: must be >= 0, got {seed}")
    if out.suffix.lower() not in (".gif", ".png"):
        fail(f"out: expected a .gif or .png file, got {str(out)!r}")
    try:
        raw = json.loads(action_file.read_text())
    except FileNotFoundError:
        fail(f"action_file: file not found: {action_file}")
    except (OSError, UnicodeDecodeError) as exc:
        fail(f"action_file: cannot read {action_file} ({exc})")
    except (ValueError, RecursionError) as exc:  # JSONDecodeError is a ValueError
        fail(f"action_file: {action_file} is not valid JSON ({exc})")
    values = raw.get("action") if isinstance(raw, dict) else raw
    try:
        action = np.asarray(values, dtype=float)
    except (TypeError, ValueError, OverflowError):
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
    console.print(f"wrote {escape(str(path))}", highlight=False, soft_wrap=True)


app.add_typer(sets_app, name="sets")
register(app)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the main thread is, so it unwinds like Ctrl-C."""


def _on_sigterm(signum: int, frame: FrameType | None) -> None:
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # one unwinding is enough
    global _terminated
    _terminated = True
    raise Terminated


_terminated = False


def _interrupted_hint() -> str:
    command = next((a for a in sys.argv[1:] if not a.startswith("-")), "")
    if command == "run":
        return "continue with the same command and --resume"
    if command == "reproduce":
        return "rerun the same command to continue (finished runs are kept)"
    return "rerun the same command"


def print_error(message: str) -> None:
    """One line on stderr: ``error: message`` (``message`` is printed literally)."""
    err_console.print(f"[red]error:[/] {escape(message)}", highlight=False, soft_wrap=True)


def main() -> None:
    """Console entry point: user errors exit 2 with one line, never a traceback.

    Typer runs in standalone mode: its own usage errors print and exit with code 2 and Ctrl-C
    exits with 130 (SIGTERM: 143); sgim's ``ConfigError``/``UserError`` are caught here.
    """
    signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        app(standalone_mode=True)
    except (ConfigError, UserError) as exc:
        print_error(str(exc))
        sys.exit(2)
    except SystemExit as exc:
        if exc.code == 130:
            what = "terminated" if _terminated else "interrupted"
            err_console.print(f"{what}; {_interrupted_hint()}", highlight=False)
            if _terminated:
                sys.exit(143)
        raise
    except KeyboardInterrupt:
        what = "terminated" if _terminated else "interrupted"
        err_console.print(f"{what}; {_interrupted_hint()}", highlight=False)
        sys.exit(143 if _terminated else 130)
    except Exception as exc:  # noqa: BLE001 - last line of defence for users
        if os.environ.get("SGIM_DEBUG"):
            raise
        err_console.print(
            f"[red]internal error:[/] {escape(f'{type(exc).__name__}: {exc}')} "
            "(set SGIM_DEBUG=1 for details)",
            highlight=False,
            soft_wrap=True,
        )
        sys.exit(1)
