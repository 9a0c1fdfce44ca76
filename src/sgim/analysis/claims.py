"""Statistics for the paper's claims C1-C6 (algorithms §8) and C7-C8 (the active learner, beyond the
paper), computed from a sweep's saved runs.

Every comparison between two conditions is a one-sided Welch t-test (the statistic and
Welch-Satterthwaite degrees of freedom of ``scipy.stats.ttest_ind(equal_var=False)``, p from
``scipy.stats.t``; exact when a sample is constant) on one number per run, with the difference
of means, its percentile bootstrap 95% interval (runs resampled with replacement within each
condition, from an explicit ``numpy.random.Generator``) and Hedges' ``g``. A claim *holds* when
all of its tests reject at ``alpha`` (default 0.05) in the direction the paper states and its
stated thresholds are met; it is *not tested* when a condition it needs has fewer than 2
complete runs.

Measures (``n_occ`` occupied benchmark cells, the estimate of the reachable space, algorithms §5):

- concentration (C1): the share of a run's outcomes within the disc of radius ``r`` around the
  peak of the pooled random outcomes, ``r`` chosen so the disc covers ``area_fraction`` (0.1) of
  the reachable area ``n_occ * cell_area``; the peak is the occupied cell centre with the most
  pooled random outcomes within ``r``. Uniform exploration of the reachable space would give the
  share ``u`` = fraction of occupied cell centres inside the disc; C1 holds when the mean share is
  significantly above ``c1_min_ratio * u`` (default twice uniform; one-sample t-test).
- uniformity (C2): normalised entropy ``H = -Σ p_c log p_c / log n_occ`` of a run's outcomes over
  the occupied cells (1: uniform); coverage: the last evaluation's coverage (algorithms §6).
- isolated region (C3): the candidate regions are the teaching set's demonstrated outcomes
  ``y_demo`` (the places a teacher can show; if the teaching set is not given, the demonstrations
  recorded in the teaching runs' traces); the isolated one is the candidate with the fewest
  *held-out* random outcomes within ``c3_radius`` (default: the teaching cell's half-diagonal,
  the teacher's own "reached" tolerance; without a teaching set the larger side of a benchmark
  cell). Held-out = the random runs of the task spaces not tested
  (random babbling ignores the task space, so ``random-large`` is an independent sample of the same
  process); with no such runs the tested random runs are used and the claim says so. Per run: the
  share of its outcomes within ``c3_radius`` of that centre.
- errors (C4, C5): the mean benchmark error at the last evaluation. C5's second part is the
  contrast ``(SAGG_L - SGIM_L) - (SAGG_S - SGIM_S) > 0`` with a Welch-Satterthwaite t-test.
- demonstrations and error (C7, beyond the paper): per task space, the SGIM-D condition
  (``learner = sgim-d``, any teacher) of lowest mean final error is the best single teacher. C7
  holds when, in every task space with both, the active learner's demonstrations (per run, the
  number received) are significantly below half of that condition's mean (one-sample t-test) and
  its final error is non-inferior: ``err_acts - c7_margin * mean(err_sgimd) < err_sgimd`` (Welch,
  one-sided, margin 10% of SGIM-D's error).
- teacher choice (C8): for each specialist (a teacher with a ``region`` in the active runs'
  configuration), per run the share of its requests made after movement ``c8_after`` (1000)
  whose goal lies in that region and that went to that specialist; held when, in every task
  space with runs, for every specialist the mean share is significantly above ``c8_share``
  (0.7; one-sample t-test). Runs with no request in a region are left out (their number is
  reported).
- goals (C6): the share of self-generated goals (``goal_mode`` 1-3, i.e. not imitation) whose
  benchmark cell is occupied. Held when SGIM-D's share is significantly above SAGG-RIAC's, SGIM-D's
  mean share is at least ``c6_min_fraction`` (0.5, "most goals") and SAGG-RIAC's below it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from sgim.analysis.measures import (
    cell_counts,
    concentration_disc,
    demonstration_outcomes,
    demonstrations_used,
    in_reachable,
    normalised_entropy,
    request_shares,
    self_generated_goals,
    share_within,
    specialist_regions,
)
from sgim.analysis.statistics import (
    Alternative,
    Comparison,
    mean_ci,
    one_sample,
    welch,
    welch_contrast,
)
from sgim.sets.data import BenchmarkSet, TeachingSet
from sgim.sweep.records import RunRecord, group_runs
from sgim.types import DEMOS_ONLY, GOAL_RANDOM, RANDOM, SAGG_RIAC, SGIM_ACTS, SGIM_D, FloatArray

Verdict = Literal["held", "not held", "not tested"]

#: claim id -> the paper's statement (algorithms §8)
CLAIMS: dict[str, str] = {
    "C1": "random actions concentrate around one natural outcome",
    "C2": "SAGG-RIAC explores more, and more uniformly, than random",
    "C3": "SGIM-D reaches an isolated region that random and SAGG-RIAC miss",
    "C4": "small task space: SGIM-D error < SAGG-RIAC and < demonstrations-only",
    "C5": "error grows with the task space size, and SGIM-D's advantage over SAGG-RIAC is larger "
    "in the large space",
    "C6": "large task space: SGIM-D's goals concentrate in the reachable space, SAGG-RIAC's do not",
    # beyond the paper: what goal babbling and curiosity add (the goal-random ablation)
    "L1": "SAGG-RIAC error < goal-random error < random babbling error, in each task space",
    "C7": "the active learner (sgim-acts) reaches the final error of SGIM-D with its best single "
    "teacher using at most half as many demonstrations",
    "C8": "the active learner asks the right teacher: in each specialist's region, >= 70% of its "
    "requests after the first 1000 movements go to that specialist",
}

#: the active learner's label in a sweep (``sgim reproduce --preset teachers``)
ACTIVE = SGIM_ACTS


@dataclass(frozen=True)
class StatsOptions:
    """The significance level, the bootstrap size and the claims' thresholds."""

    alpha: float = 0.05
    n_boot: int = 5000
    #: C1: the disc around the peak covers this fraction of the reachable area
    area_fraction: float = 0.1
    #: C1: the disc's share must exceed this multiple of the uniform share
    c1_min_ratio: float = 2.0
    #: C3: radius of the isolated region; None = the larger side of a benchmark cell
    c3_radius: float | None = None
    #: C6: "most goals" threshold
    c6_min_fraction: float = 0.5
    #: C7: non-inferiority margin on the final error, relative to SGIM-D's mean
    c7_margin: float = 0.1
    #: C8: share of a region's requests that must go to its specialist, and from which movement
    c8_share: float = 0.7
    c8_after: int = 1000

    def __post_init__(self) -> None:
        if not 0 < self.alpha < 1:
            raise ValueError(f"alpha must be in (0, 1), got {self.alpha}")
        if self.n_boot < 100:
            raise ValueError(f"n_boot must be >= 100, got {self.n_boot}")
        if not 0 < self.area_fraction < 1:
            raise ValueError(f"area_fraction must be in (0, 1), got {self.area_fraction}")
        if self.c3_radius is not None and not self.c3_radius > 0:
            raise ValueError(f"c3_radius must be > 0, got {self.c3_radius}")


@dataclass(frozen=True)
class Claim:
    """A claim's verdict with its tests and the numbers behind it."""

    id: str
    statement: str
    verdict: Verdict
    summary: str
    tests: tuple[Comparison, ...] = ()
    numbers: dict[str, float | str] = field(default_factory=dict)


@dataclass(frozen=True)
class ConditionSummary:
    """Final error and coverage of one condition, mean and 95% t-interval over runs."""

    learner: str
    task_space: str
    n: int
    error_mean: float
    error_ci: tuple[float, float]
    coverage_mean: float
    coverage_ci: tuple[float, float]


def _fmt(x: float) -> str:
    return f"{x:.3g}"


def _p(t: Comparison) -> str:
    return f"p={t.p_value:.2g}"


class _Groups:
    """Complete runs by condition, with what every claim needs."""

    def __init__(
        self,
        runs: Sequence[RunRecord],
        bench: BenchmarkSet,
        opt: StatsOptions,
        rng: np.random.Generator,
        teaching: TeachingSet | None,
    ) -> None:
        self.by = group_runs([r for r in runs if r.complete])
        self.bench, self.opt, self.rng, self.teaching = bench, opt, rng, teaching

    def get(self, learner: str, task_space: str) -> list[RunRecord]:
        return self.by.get((learner, task_space), [])

    def missing(self, *needs: tuple[str, str]) -> list[str]:
        return [f"{lr}-{ts}" for lr, ts in needs if len(self.get(lr, ts)) < 2]

    # the claims' tests draw their bootstrap from the claims' generator, in the claims' order
    def welch(
        self,
        a: Sequence[float] | FloatArray,
        b: Sequence[float] | FloatArray,
        alternative: Alternative,
        description: str,
    ) -> Comparison:
        """:func:`~sgim.analysis.statistics.welch` with the options' ``n_boot`` and ``rng``."""
        return welch(
            a,
            b,
            alternative=alternative,
            rng=self.rng,
            n_boot=self.opt.n_boot,
            description=description,
        )

    def one_sample(
        self,
        a: Sequence[float] | FloatArray,
        reference: float,
        alternative: Alternative,
        description: str,
    ) -> Comparison:
        """:func:`~sgim.analysis.statistics.one_sample` with the options' ``n_boot`` and ``rng``."""
        return one_sample(
            a,
            reference,
            alternative=alternative,
            rng=self.rng,
            n_boot=self.opt.n_boot,
            description=description,
        )


def _not_tested(cid: str, missing: list[str]) -> Claim:
    return Claim(
        cid, CLAIMS[cid], "not tested", f"needs >= 2 complete runs of {', '.join(missing)}"
    )


def _verdict(ok: bool) -> Verdict:
    return "held" if ok else "not held"


def claim_c1(g: _Groups) -> Claim:
    bench, opt = g.bench, g.opt
    space = "small" if len(g.get(RANDOM, "small")) >= 2 else "large"
    if miss := g.missing((RANDOM, space)):
        return _not_tested("C1", miss)
    runs = g.get(RANDOM, space)
    outcomes = [np.asarray(r.trace["outcomes"]) for r in runs]
    peak, radius, uniform = concentration_disc(np.concatenate(outcomes), bench, opt.area_fraction)
    shares = [share_within(y, peak, radius) for y in outcomes]
    ent = [normalised_entropy(cell_counts(y, bench)) for y in outcomes]
    t = g.one_sample(
        shares,
        opt.c1_min_ratio * uniform,
        "greater",
        f"share of random outcomes near the peak > {opt.c1_min_ratio:g} x uniform",
    )
    ratio = t.mean_a / uniform if uniform > 0 else math.inf
    summary = (
        f"{_fmt(t.mean_a)} of random outcomes lie within r={_fmt(radius)} of "
        f"({peak[0]:.2f}, {peak[1]:.2f}), {_fmt(ratio)}x the uniform share "
        f"{_fmt(uniform)} ({_p(t)}); normalised entropy {_fmt(float(np.mean(ent)))}"
    )
    return Claim(
        "C1",
        CLAIMS["C1"],
        _verdict(t.significant(opt.alpha)),
        summary,
        (t,),
        {
            "peak_x": float(peak[0]),
            "peak_y": float(peak[1]),
            "radius": radius,
            "uniform_share": uniform,
            "share": t.mean_a,
            "ratio": ratio,
            "entropy": float(np.mean(ent)),
            "task_space": space,
        },
    )


def claim_c2(g: _Groups) -> Claim:
    bench, opt = g.bench, g.opt
    if miss := g.missing((RANDOM, "small"), (SAGG_RIAC, "small")):
        return _not_tested("C2", miss)
    rnd, sr = g.get(RANDOM, "small"), g.get(SAGG_RIAC, "small")
    cov = g.welch(
        [r.final_coverage for r in sr],
        [r.final_coverage for r in rnd],
        "greater",
        "final coverage: SAGG-RIAC > random (small)",
    )

    def ent(runs: list[RunRecord]) -> list[float]:
        return [
            normalised_entropy(cell_counts(np.asarray(r.trace["outcomes"]), bench)) for r in runs
        ]

    uni = g.welch(
        ent(sr), ent(rnd), "greater", "normalised outcome entropy: SAGG-RIAC > random (small)"
    )
    ok = cov.significant(opt.alpha) and uni.significant(opt.alpha)
    summary = (
        f"coverage {_fmt(cov.mean_a)} vs {_fmt(cov.mean_b)} ({_p(cov)}); entropy "
        f"{_fmt(uni.mean_a)} vs {_fmt(uni.mean_b)} ({_p(uni)})"
    )
    return Claim("C2", CLAIMS["C2"], _verdict(ok), summary, (cov, uni))


def claim_c3(g: _Groups) -> Claim:
    bench, opt = g.bench, g.opt
    if miss := g.missing((RANDOM, "small"), (SAGG_RIAC, "small"), (SGIM_D, "small")):
        return _not_tested("C3", miss)
    if g.teaching is not None:
        candidates = np.asarray(g.teaching.outcomes, dtype=float)
        default_radius = g.teaching.cell_half_diagonal
    else:
        taught = [r for (lr, _), rs in g.by.items() if lr in (SGIM_D, DEMOS_ONLY) for r in rs]
        candidates = demonstration_outcomes(taught)
        default_radius = float(np.max(bench.grid.box.size / np.asarray(bench.grid.shape)))
    if len(candidates) == 0:
        return Claim("C3", CLAIMS["C3"], "not tested", "no demonstrations in the teaching runs")
    held_out = [r for (lr, ts), rs in g.by.items() if lr == RANDOM and ts != "small" for r in rs]
    circular = not held_out
    reference = np.concatenate(
        [np.asarray(r.trace["outcomes"]) for r in (held_out or g.get(RANDOM, "small"))]
    )
    radius = opt.c3_radius or default_radius
    density = [share_within(reference, c, radius) for c in candidates]
    lowest = np.flatnonzero(np.asarray(density) == min(density))
    far = np.linalg.norm(candidates[lowest] - reference.mean(axis=0), axis=1)
    centre = candidates[int(lowest[np.argmax(far)])]

    def hits(learner: str) -> list[float]:
        return [
            share_within(np.asarray(r.trace["outcomes"]), centre, radius)
            for r in g.get(learner, "small")
        ]

    def reached(learner: str) -> float:
        return float(np.mean([h > 0 for h in hits(learner)]))

    sg = hits(SGIM_D)
    t_r = g.welch(
        sg,
        hits(RANDOM),
        "greater",
        "share of outcomes in the isolated region: SGIM-D > random (small)",
    )
    t_s = g.welch(
        sg,
        hits(SAGG_RIAC),
        "greater",
        "share of outcomes in the isolated region: SGIM-D > SAGG-RIAC (small)",
    )
    ok = t_r.significant(opt.alpha) and t_s.significant(opt.alpha)
    summary = (
        f"region ({centre[0]:.2f}, {centre[1]:.2f}) r={_fmt(radius)}"
        f"{' (defined on the tested random runs)' if circular else ''}: share of outcomes "
        f"SGIM-D {_fmt(t_r.mean_a)}, random {_fmt(t_r.mean_b)} ({_p(t_r)}), SAGG-RIAC "
        f"{_fmt(t_s.mean_b)} ({_p(t_s)}); runs reaching it {reached(SGIM_D):.0%} / "
        f"{reached(RANDOM):.0%} / {reached(SAGG_RIAC):.0%}"
    )
    return Claim(
        "C3",
        CLAIMS["C3"],
        _verdict(ok),
        summary,
        (t_r, t_s),
        {
            "centre_x": float(centre[0]),
            "centre_y": float(centre[1]),
            "radius": radius,
            "reference_share": float(min(density)),
            "candidates": float(len(candidates)),
            "reference": "tested random runs" if circular else "held-out random runs",
        },
    )


def _errors(runs: list[RunRecord]) -> list[float]:
    return [r.final_error for r in runs]


def claim_c4(g: _Groups) -> Claim:
    opt = g.opt
    if miss := g.missing((SGIM_D, "small"), (SAGG_RIAC, "small"), (DEMOS_ONLY, "small")):
        return _not_tested("C4", miss)
    sg = _errors(g.get(SGIM_D, "small"))
    t1 = g.welch(
        sg, _errors(g.get(SAGG_RIAC, "small")), "less", "final error: SGIM-D < SAGG-RIAC (small)"
    )
    t2 = g.welch(
        sg,
        _errors(g.get(DEMOS_ONLY, "small")),
        "less",
        "final error: SGIM-D < demonstrations-only (small)",
    )
    ok = t1.significant(opt.alpha) and t2.significant(opt.alpha)
    summary = (
        f"final error SGIM-D {_fmt(t1.mean_a)}, SAGG-RIAC {_fmt(t1.mean_b)} ({_p(t1)}), "
        f"demos-only {_fmt(t2.mean_b)} ({_p(t2)})"
    )
    return Claim("C4", CLAIMS["C4"], _verdict(ok), summary, (t1, t2))


def claim_l1(g: _Groups) -> Claim:
    """L1: one-sided Welch tests of the final errors, SAGG-RIAC < goal-random and goal-random <
    random, in each task space that has all three (random ignores the task space: its small-space
    runs stand for both when it has no large-space runs)."""
    opt = g.opt
    tests: list[Comparison] = []
    parts = []
    for space in ("small", "large"):
        rnd_space = space if g.get(RANDOM, space) else "small"
        need = ((SAGG_RIAC, space), (GOAL_RANDOM, space), (RANDOM, rnd_space))
        if g.missing(*need):
            continue
        sr, gr = _errors(g.get(SAGG_RIAC, space)), _errors(g.get(GOAL_RANDOM, space))
        rnd = _errors(g.get(RANDOM, rnd_space))
        for a, b, what in ((sr, gr, "SAGG-RIAC < goal-random"), (gr, rnd, "goal-random < random")):
            tests.append(g.welch(a, b, "less", f"final error: {what} ({space})"))
        t1, t2 = tests[-2], tests[-1]
        parts.append(
            f"{space}: SAGG-RIAC {_fmt(t1.mean_a)}, goal-random {_fmt(t1.mean_b)} ({_p(t1)}), "
            f"random {_fmt(t2.mean_b)} ({_p(t2)})"
        )
    if not tests:
        need_small = ((SAGG_RIAC, "small"), (GOAL_RANDOM, "small"), (RANDOM, "small"))
        return _not_tested("L1", g.missing(*need_small))
    ok = all(t.significant(opt.alpha) for t in tests)
    return Claim("L1", CLAIMS["L1"], _verdict(ok), "; ".join(parts), tuple(tests))


def claim_c5(g: _Groups) -> Claim:
    opt, rng = g.opt, g.rng
    needs = [(lr, ts) for lr in (SAGG_RIAC, SGIM_D) for ts in ("small", "large")]
    if miss := g.missing(*needs):
        return _not_tested("C5", miss)
    e = {k: _errors(g.get(*k)) for k in needs}
    grow_sr = g.welch(
        e[SAGG_RIAC, "large"],
        e[SAGG_RIAC, "small"],
        "greater",
        "SAGG-RIAC final error: large > small",
    )
    grow_sg = g.welch(
        e[SGIM_D, "large"], e[SGIM_D, "small"], "greater", "SGIM-D final error: large > small"
    )
    inter = welch_contrast(
        [
            e[SAGG_RIAC, "large"],
            e[SGIM_D, "large"],
            e[SAGG_RIAC, "small"],
            e[SGIM_D, "small"],
        ],
        [1.0, -1.0, -1.0, 1.0],
        alternative="greater",
        rng=rng,
        n_boot=opt.n_boot,
        description="(SAGG-RIAC - SGIM-D) error: large - small > 0",
    )
    tests = (grow_sr, grow_sg, inter)
    ok = all(t.significant(opt.alpha) for t in tests)
    adv_s = float(np.mean(e[SAGG_RIAC, "small"]) - np.mean(e[SGIM_D, "small"]))
    adv_l = float(np.mean(e[SAGG_RIAC, "large"]) - np.mean(e[SGIM_D, "large"]))
    summary = (
        f"SAGG-RIAC {_fmt(grow_sr.mean_b)} -> {_fmt(grow_sr.mean_a)} ({_p(grow_sr)}), "
        f"SGIM-D {_fmt(grow_sg.mean_b)} -> {_fmt(grow_sg.mean_a)} ({_p(grow_sg)}); "
        f"SGIM-D's advantage {_fmt(adv_s)} small, {_fmt(adv_l)} large ({_p(inter)})"
    )
    return Claim(
        "C5",
        CLAIMS["C5"],
        _verdict(ok),
        summary,
        tests,
        {"advantage_small": adv_s, "advantage_large": adv_l},
    )


def claim_c6(g: _Groups) -> Claim:
    bench, opt = g.bench, g.opt
    if miss := g.missing((SGIM_D, "large"), (SAGG_RIAC, "large")):
        return _not_tested("C6", miss)

    def shares(learner: str) -> list[float]:
        out = []
        for r in g.get(learner, "large"):
            goals = self_generated_goals(r.trace)
            out.append(float(in_reachable(goals, bench).mean()) if len(goals) else 0.0)
        return out

    t = g.welch(
        shares(SGIM_D),
        shares(SAGG_RIAC),
        "greater",
        "share of self-generated goals in the reachable space: SGIM-D > SAGG-RIAC (large)",
    )
    ok = t.significant(opt.alpha) and t.mean_a >= opt.c6_min_fraction > t.mean_b
    summary = (
        f"self-generated goals in the reachable space: SGIM-D {_fmt(t.mean_a)}, SAGG-RIAC "
        f"{_fmt(t.mean_b)} ({_p(t)}; 'most' = >= {opt.c6_min_fraction:g})"
    )
    return Claim(
        "C6",
        CLAIMS["C6"],
        _verdict(ok),
        summary,
        (t,),
        {"sgim_share": t.mean_a, "sagg_share": t.mean_b},
    )


def claim_c7(g: _Groups) -> Claim:
    opt = g.opt
    tests: list[Comparison] = []
    parts: list[str] = []
    numbers: dict[str, float | str] = {}
    for space in ("small", "large"):
        acts = g.get(ACTIVE, space)
        sgim = {
            lr: rs
            for (lr, ts), rs in g.by.items()
            if ts == space and len(rs) >= 2 and rs[0].learner == SGIM_D
        }
        if len(acts) < 2 or not sgim:
            continue
        best = min(sgim, key=lambda lr: float(np.mean(_errors(sgim[lr]))))
        err_best = _errors(sgim[best])
        demos_best = float(np.mean([demonstrations_used(r) for r in sgim[best]]))
        margin = opt.c7_margin * float(np.mean(err_best))
        t_d = g.one_sample(
            [demonstrations_used(r) for r in acts],
            0.5 * demos_best,
            "less",
            f"demonstrations: {ACTIVE} < half of {best}'s ({space})",
        )
        t_e = g.welch(
            np.asarray(_errors(acts)) - margin,
            err_best,
            "less",
            f"final error: {ACTIVE} - margin {margin:.3g} < {best} ({space})",
        )
        tests += [t_d, t_e]
        parts.append(
            f"{space}: {ACTIVE} error {_fmt(float(np.mean(_errors(acts))))} with "
            f"{_fmt(t_d.mean_a)} demonstrations vs best SGIM-D ({best}) {_fmt(t_e.mean_b)} "
            f"with {_fmt(demos_best)} ({_p(t_d)} demonstrations, {_p(t_e)} error)"
        )
        numbers[f"best_{space}"] = best
        numbers[f"demos_{space}"] = t_d.mean_a
        numbers[f"demos_best_{space}"] = demos_best
    if not tests:
        return _not_tested("C7", [f"{ACTIVE} and an sgim-d condition in one task space"])
    ok = all(t.significant(opt.alpha) for t in tests)
    return Claim("C7", CLAIMS["C7"], _verdict(ok), "; ".join(parts), tuple(tests), numbers)


def claim_c8(g: _Groups) -> Claim:
    opt = g.opt
    spaces = [s for s in ("small", "large") if len(g.get(ACTIVE, s)) >= 2]
    if not spaces:  # (named as before per-space judging, so such claims files keep their bytes)
        return _not_tested("C8", [f"{ACTIVE}-large"])
    specialists = specialist_regions(g.get(ACTIVE, spaces[0])[0])
    if not specialists:
        return Claim("C8", CLAIMS["C8"], "not tested", f"{ACTIVE} has no specialist teacher")
    tests: list[Comparison | None] = []
    parts: list[str] = []
    numbers: dict[str, float | str] = {}
    for space in spaces:  # judged in every task space with runs (the first: unsuffixed numbers)
        runs = g.get(ACTIVE, space)
        suffix = "" if space == spaces[0] else f"_{space}"
        here: list[str] = []
        for i, name, boxes in specialists:
            shares = [request_shares(r, i, boxes, opt.c8_after) for r in runs]
            have = [x for x in shares if not math.isnan(x)]
            numbers[f"share_{name}{suffix}"] = float(np.mean(have)) if have else math.nan
            numbers[f"runs_without_requests_{name}{suffix}"] = float(len(shares) - len(have))
            if len(have) < 2:
                here.append(f"{name}: {len(have)} runs with requests in its region")
                tests.append(None)
                continue
            t = g.one_sample(
                have,
                opt.c8_share,
                "greater",
                f"{space}: share of requests in {name}'s region going to {name} > {opt.c8_share:g}",
            )
            tests.append(t)
            here.append(
                f"{name}'s region: {_fmt(t.mean_a)} of requests to {name} ({_p(t)}, "
                f"{len(have)}/{len(shares)} runs asked there)"
            )
        parts.append(f"{space}: " + "; ".join(here) if len(spaces) > 1 else "; ".join(here))
    done = tuple(t for t in tests if t is not None)
    if len(done) < len(tests):
        return Claim("C8", CLAIMS["C8"], "not tested", " | ".join(parts), done, numbers)
    ok = all(t.significant(opt.alpha) for t in done)
    return Claim("C8", CLAIMS["C8"], _verdict(ok), " | ".join(parts), done, numbers)


def evaluate_claims(
    runs: Sequence[RunRecord],
    benchmark: BenchmarkSet,
    rng: np.random.Generator,
    options: StatsOptions | None = None,
    *,
    teaching: TeachingSet | None = None,
) -> list[Claim]:
    """C1-C6, L1 and C7-C8 from the complete runs (module docstring); bootstrap draws come
    from ``rng``.

    ``teaching``: the teaching set the scripted teacher used (C3's candidate regions and radius);
    without it the demonstrations recorded in the teaching runs' traces are used.
    """
    g = _Groups(runs, benchmark, options or StatsOptions(), rng, teaching)
    claims = (
        claim_c1,
        claim_c2,
        claim_c3,
        claim_c4,
        claim_c5,
        claim_c6,
        claim_l1,
        claim_c7,
        claim_c8,
    )
    return [f(g) for f in claims]


def summarise_conditions(runs: Sequence[RunRecord]) -> list[ConditionSummary]:
    """Per condition: final error and coverage, mean and 95% t-interval over complete runs."""
    out = []
    for (learner, space), rs in group_runs([r for r in runs if r.complete]).items():
        em, el, eh = mean_ci(_errors(rs))
        cm, cl, ch = mean_ci([r.final_coverage for r in rs])
        out.append(ConditionSummary(learner, space, len(rs), em, (el, eh), cm, (cl, ch)))
    return out


__all__ = [
    "ACTIVE",
    "CLAIMS",
    "Claim",
    "ConditionSummary",
    "StatsOptions",
    "evaluate_claims",
    "summarise_conditions",
]
