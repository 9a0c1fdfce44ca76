"""A long SAGG-RIAC run: wall time, peak memory and the time a resumed run takes to start.

Runs ``sgim.experiment.run`` (the default learner) on the 7-joint ``arm7-classic`` arm with an
evaluation (and checkpoint) every ``--eval-every`` movements, in two sessions of one process:
the first is stopped right after the last checkpoint before the end, the second resumes it
(``resume=True``) and finishes. Printed and written to ``benchmarks/results/long_run.json``:

- ``wall_s``: both sessions together (the uninterrupted run's wall time plus one resume);
- the run's own breakdown (``result.json``'s ``timing_s``: learner, environment, evaluation, io);
- ``peak_rss_mb``: the process's peak resident memory (``getrusage``);
- ``resume_start_s``: from the resume call to its first movement done (configuration, checkpoint
  load, memory and interest model rebuilt from their state).

    python benchmarks/long_run.py --movements 1000000 --eval-every 100000
    python benchmarks/long_run.py --movements 200000 --eval-every 100000   # shorter
    python benchmarks/long_run.py --goals-per-ask 50 --out benchmarks/results/long_run_50.json

``--goals-per-ask B`` gives SAGG-RIAC ``learner_params.goals_per_ask = B`` (``B`` goals drawn
per ask, up to the run's ``batch`` of 50).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy (see sgim.memory)

import argparse  # noqa: E402
import platform  # noqa: E402
import resource  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

from sgim.experiment import RunConfig, run  # noqa: E402
from sgim.experiment.evaluation import Evaluation  # noqa: E402
from sgim.io import atomic_write_json  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "long_run.json"


class _Stop(Exception):
    """Raised by the progress callback to end the first session after a checkpoint."""


def long_run(
    env: str, movements: int, eval_every: int, seed: int, out: Path, goals_per_ask: int = 1
) -> dict[str, Any]:
    params = {} if goals_per_ask == 1 else {"goals_per_ask": goals_per_ask}
    config = RunConfig(
        env=env, movements=movements, eval_every=eval_every, seed=seed, learner_params=params
    )
    stop_at = (movements - 1) // eval_every * eval_every  # the last checkpoint before the end
    load_before = os.getloadavg()[0]
    c0 = time.process_time()
    t0 = time.perf_counter()

    def stop(movement: int, total: int, ev: Evaluation | None) -> None:
        if ev is not None and movement == stop_at:
            raise _Stop

    try:
        run(config, out, progress=stop)
    except _Stop:
        pass
    first = time.perf_counter() - t0
    started: list[float] = []

    def note(movement: int, total: int, ev: Evaluation | None) -> None:
        if not started:
            started.append(time.perf_counter())

    t1 = time.perf_counter()
    result = run(config, out, resume=True, progress=note)
    second = time.perf_counter() - t1
    return {
        "env": env,
        "goals_per_ask": goals_per_ask,
        "movements": movements,
        "eval_every": eval_every,
        "resumed_at": stop_at,
        "wall_s": first + second,
        "first_session_s": first,
        "second_session_s": second,
        "resume_start_s": started[0] - t1,
        "timing_s": result["timing_s"],
        "final": result["final"],
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        # CPU time of this process against the wall: on a shared machine wall time counts the
        # other work too; the load averages (1 min) say how much there was
        "cpu_s": time.process_time() - c0,
        "load_average": [load_before, os.getloadavg()[0]],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="arm7-classic")
    parser.add_argument("--movements", type=int, default=1_000_000)
    parser.add_argument("--eval-every", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--goals-per-ask", type=int, default=1)
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        r = long_run(
            args.env,
            args.movements,
            args.eval_every,
            args.seed,
            Path(tmp) / "run",
            args.goals_per_ask,
        )
    t = r["timing_s"]
    r["command"] = (
        f"python benchmarks/long_run.py --env {args.env} --movements {args.movements} "
        f"--eval-every {args.eval_every} --seed {args.seed}"
        + (f" --goals-per-ask {args.goals_per_ask}" if args.goals_per_ask != 1 else "")
        + (f" --out {args.out}" if args.out != RESULTS else "")
    )
    r["machine"] = {"python": platform.python_version(), "cores": os.cpu_count()}
    n = args.movements
    print(
        f"{args.env}, {n:,} movements (eval every {args.eval_every:,}): wall {r['wall_s']:.1f} s "
        f"(learner {t['learner']:.1f}, environment {t['environment']:.1f}, evaluation "
        f"{t['evaluation']:.1f}, io {t['io']:.1f}); learner {1e6 * t['learner'] / n:.1f} us per "
        f"movement; peak RSS {r['peak_rss_mb']:.0f} MB; resume at {r['resumed_at']:,} started "
        f"in {r['resume_start_s']:.2f} s; CPU {r['cpu_s']:.1f} s (load average "
        f"{r['load_average'][0]:.1f} -> {r['load_average'][1]:.1f})"
    )
    atomic_write_json(args.out, r)


if __name__ == "__main__":
    main()
