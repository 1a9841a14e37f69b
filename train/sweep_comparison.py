"""Warm starts over a speed sweep, against random multistart and the cheap baselines.

``compare_sweep(...)`` (what ``quadgym compare --speeds`` runs) gives each method the same K
solves per speed (:data:`~quadgym.train.sweep_table.METHODS`):

- ``random``: N seeded random guesses (the paper's method, the reference side), and
  ``random_k``: its first K seeds;
- ``policy``: K proposals of a trained policy (:func:`~quadgym.train.compare.
  policy_warm_starts`), or of several proposing together (:func:`~quadgym.train.compare.
  proposer_warm_starts`), where one applies: a speed outside a speed-conditioned policy's range,
  a preset without a shipped policy or a policy that completes no stride there is reported as
  not available;
- ``continuation``: each speed warm-started from the best polished optima of its neighbours
  (:mod:`quadgym.optim.neighbour_starts`): the even guesses sweep up from the speed below, the odd
  ones down from the speed above, so the method runs speed by speed; where a sweep starts (the
  lowest speed upwards, the highest downwards) or a neighbour has no valid solve, a guess is
  the seeded random guess of its index;
- ``templates``: the gait templates (:func:`~quadgym.train.templates.template_guess`), the K
  best suited to the speed (:func:`~quadgym.train.templates.suited_templates`; at most the
  library's six).

Warm starts are solved without the first continuation stage (``SolverSettings.warm()``).
Each method's best solves are re-solved on the polishing mesh (``polish`` of them, and each
new best solve in the method's order until one comes within 1 % of the reference, to count
the solves it took: :mod:`quadgym.train.sweep_table`). Layout of ``out``::

    out/
      sweep_comparison.csv, .md, .png   the table (a row per speed) and its figure
      conditions/<key>/<method>/        one results store per speed and method (``key`` as in
                                        a sweep: quadgym.optim.sweep.SweepPoint.key); the
                                        policy's store also holds policy.json (its proposals'
                                        count and the policy folder of each, its own
                                        cost of transport in simulation)

Every solve and re-solve is stored as it completes; rerunning the same call solves nothing
stored. ``reference``: a ``quadgym sweep`` folder whose random solves of the same problem are
copied in rather than solved again (:mod:`quadgym.train.reference_study`).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

from tqdm import tqdm

from quadgym.checks import check_count, check_range
from quadgym.morphology import DALMATIAN_FORCE_RATE_COEFFICIENT
from quadgym.optim.job import Job
from quadgym.optim.multistart import solve_guesses, write_summary
from quadgym.optim.neighbour_starts import (
    continuation_guess,
    continuation_seeds,
    continuation_sources,
)
from quadgym.optim.polish import POLISH_INTERVALS, polish_seeds, top_polishable
from quadgym.optim.record import SolveRecord
from quadgym.optim.solve import SolverSettings
from quadgym.optim.store import ResultStore, RunDescription
from quadgym.optim.sweep import SweepPoint, SweepSpec, grid
from quadgym.optim.validate import Tolerances
from quadgym.train.compare import check_policy_slots, policy_folders
from quadgym.train.propose import NEIGHBOUR_STEP
from quadgym.train.reference_study import read_study, reuse_study
from quadgym.train.sweep_table import (
    METHODS,
    MethodAtSpeed,
    method_at_speed,
    settle_reference,
    solve_totals,
    sweep_rows,
    write_sweep_comparison,
)

__all__ = ["SweepComparison", "SweepComparisonSpec", "compare_sweep", "run_sweep_comparison"]

#: The method folders of a condition (random_k reads the random store).
STORES = ("random", "policy", "continuation", "templates")


@dataclass(frozen=True)
class SweepComparisonSpec:
    """A comparison over speeds: the conditions, the budgets and the solver settings.

    Attributes:
        sweep: the conditions (one preset, any speeds) with the random multistart's guesses N
            (``sweep.guesses``, seeds 0 ..), polishing count and mesh, solver settings,
            tolerances and contact threshold (:class:`quadgym.optim.sweep.SweepSpec`).
        warm: solves K of every method per speed, >= 1 (at most N).
        policy: trained policy folders proposing together
            (:func:`~quadgym.train.compare.proposer_warm_starts`), most often one; empty:
            :func:`quadgym.train.policies.default_policy` at each speed (the preset's shipped
            policy where it was trained at that speed, else the general proposer).
        reference: a ``quadgym sweep`` folder to read random solves from; None: none.
    """

    sweep: SweepSpec
    warm: int = 5
    policy: tuple[Path, ...] = ()
    reference: Path | None = None

    def __post_init__(self):
        check_count("warm", self.warm, 1)
        check_policy_slots(len(self.policy), self.warm)
        check_count("polish", self.sweep.polish, 1)
        if self.warm > self.sweep.guesses:
            raise ValueError(
                f"warm must lie in [1, random] = [1, {self.sweep.guesses}] (random_k takes the "
                f"first K random seeds), got {self.warm}"
            )
        if len({p.preset for p in self.sweep.points}) != 1:
            raise ValueError("a comparison over speeds takes one preset")
        speeds = [p.condition.speed for p in self.sweep.points]
        if speeds != sorted(speeds):
            raise ValueError(f"speeds must be increasing, got {speeds}")

    @property
    def points(self) -> tuple[SweepPoint, ...]:
        return self.sweep.points

    def job(self, point: SweepPoint, out: str | Path, method: str) -> Job:
        """The job template of ``method``'s store at ``point``."""
        job = self.sweep.job(point, out)
        return replace(job, store=str(Path(job.store) / method))


@dataclass(frozen=True)
class SweepComparison:
    """The outcome of :func:`compare_sweep`.

    Attributes:
        rows: the table's rows (sweep_comparison.csv), one per speed.
        results: per speed, each method's cells (:class:`~quadgym.train.sweep_table.
            MethodAtSpeed`).
        reused: per speed, the random solves read from the reference study.
        notes: what the table's notes say (methods not available, and why).
        out: the comparison folder.
    """

    rows: list[dict]
    results: list[dict[str, MethodAtSpeed]]
    reused: list[int]
    notes: list[str]
    out: Path

    def table(self) -> str:
        """sweep_comparison.md: one row per speed, columns named as in docs/names.md."""
        return (self.out / "sweep_comparison.md").read_text()


@dataclass
class _Speed:
    """What the comparison holds at one speed while it runs."""

    point: SweepPoint
    jobs: dict[str, Job]
    seeds: dict[str, range] = field(default_factory=dict)
    unavailable: dict[str, str] = field(default_factory=dict)
    policy_cost: float = math.nan
    reused: int = 0

    def records(self, method: str) -> list[SolveRecord]:
        """The method's solves at this speed (random_k: the first K of random's)."""
        if method in self.unavailable:
            return []
        store = "random" if method == "random_k" else method
        seeds = self.seeds[method]
        return [r for r in ResultStore(self.jobs[store].store).records() if r.seed in seeds]

    def polished(self, method: str) -> dict[int, SolveRecord]:
        """The method's polished re-solves at this speed, by seed."""
        store = "random" if method == "random_k" else method
        return ResultStore(self.jobs[store].store).polished.records_by_seed()


def _check(job: Job, **method) -> None:
    """Store (or check) the run description of ``job``'s store, with the ``method``'s entries."""
    ResultStore(job.store).check_run(RunDescription.of(job, **method))


def _random(spec: SweepComparisonSpec, speed: _Speed, jobs: int) -> None:
    job = speed.jobs["random"]
    _check(job)
    seeds = range(spec.sweep.guesses)
    if spec.reference is not None:
        speed.reused = reuse_study(
            spec.reference, speed.point.key, job, seeds, spec.sweep.polish_intervals
        )
    solve_guesses(job, dict.fromkeys(seeds), jobs)
    speed.seeds |= {"random": seeds, "random_k": range(spec.warm)}


def _policy_folders(spec: SweepComparisonSpec, point) -> tuple[Path, ...]:
    """The policies given, else the shipped one that applies at ``point``: the preset's where
    it was trained at the point's condition, otherwise the general proposer
    (:func:`quadgym.train.policies.default_policy`)."""
    from quadgym.train.policies import default_policy

    if spec.policy:
        return tuple(p.resolve() for p in spec.policy)
    return (default_policy(point.morphology, point.condition),)


def _policy(spec: SweepComparisonSpec, speed: _Speed, jobs: int, loader) -> None:
    job = speed.jobs["policy"]
    try:
        folders = _policy_folders(spec, speed.point)
    except ValueError as err:
        speed.unavailable["policy"] = str(err)
        return
    named = [str(f) for f in folders]
    _check(
        job,
        method="policy",
        policy=named[0] if len(named) == 1 else named,
        speed_step=NEIGHBOUR_STEP,
    )
    info_path = Path(job.store) / "policy.json"
    info = json.loads(info_path.read_text()) if info_path.is_file() else None
    done = ResultStore(job.store).completed()
    if info is None or info["warm"] != spec.warm or not set(range(info["proposals"])) <= done:
        try:
            starts = loader(folders, job)
        except ImportError as err:
            speed.unavailable["policy"] = f"needs the train extra ({err})"
            return
        except ValueError as err:
            info = {"warm": spec.warm, "proposals": 0, "reason": str(err)}
        else:
            guesses = {i: p.guess for i, p in enumerate(starts.proposals)}
            solve_guesses(job, guesses, jobs)
            info = {
                "warm": spec.warm,
                "proposals": len(starts.proposals),
                "reason": "",
                "policy_cost_of_transport": starts.policy_cost_of_transport,
                "policy_gait": starts.policy_gait,
                "sources": [str(f) for f in starts.sources],
            }
        ResultStore(job.store).write_json(info_path, info)
    if info["reason"]:
        speed.unavailable["policy"] = info["reason"]
        return
    speed.seeds["policy"] = range(info["proposals"])
    speed.policy_cost = info.get("policy_cost_of_transport") or math.nan


def _templates(spec: SweepComparisonSpec, speed: _Speed, jobs: int) -> None:
    try:
        from quadgym.train.templates import solve_templates
    except ImportError as err:
        speed.unavailable["templates"] = f"needs the env extra ({err})"
        return
    speed.seeds["templates"] = solve_templates(speed.jobs["templates"], spec.warm, jobs)


def _polished(job: Job, records: list[SolveRecord], top: int, intervals: int, jobs: int):
    return polish_seeds(job, top_polishable(records, top), intervals, jobs)


def _continue(spec, speeds: list[_Speed], i: int, upward: bool, jobs: int) -> None:
    """One sweep's guesses at speed ``i``, from its neighbour's solves (module docstring)."""
    job, seeds = speeds[i].jobs["continuation"], continuation_seeds(spec.warm, upward)
    todo = [s for s in seeds if s not in ResultStore(job.store).completed()]
    neighbour = i - 1 if upward else i + 1
    sources = []
    if todo and 0 <= neighbour < len(speeds):
        # upwards from the speed below's upward solves; downwards from all of the one above
        given = continuation_seeds(spec.warm, True) if upward else range(spec.warm)
        near = speeds[neighbour].jobs["continuation"]
        records = [r for r in ResultStore(near.store).records() if r.seed in given]
        polished = _polished(near, records, spec.sweep.polish, spec.sweep.polish_intervals, jobs)
        sources = continuation_sources(near.store, given, polished)
    guesses = {
        s: continuation_guess(
            sources[seeds.index(s)], job.condition, job.settings.bounds, job.contact_threshold
        )
        if seeds.index(s) < len(sources)
        else None
        for s in todo
    }
    solve_guesses(job, guesses, jobs)


def _continuation(spec, speeds: list[_Speed], jobs: int, bar) -> None:
    values = [s.point.condition.speed for s in speeds]
    for i, speed in enumerate(speeds):
        job = speed.jobs["continuation"]
        _check(
            job,
            method="continuation",
            warm=spec.warm,
            polish=spec.sweep.polish,
            polish_intervals=spec.sweep.polish_intervals,
            below=values[i - 1] if i > 0 else None,
            above=values[i + 1] if i + 1 < len(values) else None,
        )
        speed.seeds["continuation"] = range(spec.warm)
    order = [(i, True) for i in range(len(speeds))]
    if spec.warm > 1:
        order += [(i, False) for i in reversed(range(len(speeds)))]
    for i, upward in order:
        bar.set_postfix_str(f"continuation {'up' if upward else 'down'}, U'_H {values[i]}")
        _continue(spec, speeds, i, upward, jobs)
        if not upward or spec.warm == 1:
            bar.update()


def _count(spec: SweepComparisonSpec, speed: _Speed, jobs: int) -> float:
    """Polish each method's best solves, then the best solves its count needs; the reference."""
    methods = [m for m in METHODS if m not in speed.unavailable]
    for method in methods:
        store = "random" if method == "random_k" else method
        _polished(
            speed.jobs[store],
            speed.records(method),
            spec.sweep.polish,
            spec.sweep.polish_intervals,
            jobs,
        )

    def polish(method, seed):
        store = "random" if method == "random_k" else method
        polish_seeds(speed.jobs[store], [seed], spec.sweep.polish_intervals, jobs)

    return settle_reference(
        lambda: {m: (speed.records(m), speed.polished(m)) for m in methods}, polish
    )


def run_sweep_comparison(
    spec: SweepComparisonSpec, out: str | Path, jobs: int = 1, progress: bool = True
) -> SweepComparison:
    """Run every method at every speed of ``spec`` into ``out`` (resumable); write the table.

    Args:
        spec: the comparison.
        out: the comparison folder (layout: module docstring).
        jobs: worker processes, >= 1.
        progress: a progress bar over speeds x methods.
    """
    from quadgym.train.compare import proposer_warm_starts

    check_count("jobs", jobs, 1)
    if spec.reference is not None:
        read_study(spec.reference)  # a sweep folder, before anything is written
    out = Path(out)
    speeds = [_Speed(p, {m: spec.job(p, out, m) for m in STORES}) for p in spec.points]
    loaded = {}

    def load_once(folder: Path):
        if folder not in loaded:
            from quadgym.train.ppo import load_policy

            loaded[folder] = load_policy(folder)
        return loaded[folder]

    def load(folders: tuple[Path, ...], job: Job):
        return proposer_warm_starts(folders, job.morphology, job.condition, spec.warm, load_once)

    stages = (
        ("random", lambda s: _random(spec, s, jobs)),
        ("policy", lambda s: _policy(spec, s, jobs, load)),
        ("templates", lambda s: _templates(spec, s, jobs)),
    )
    total = len(speeds) * (len(stages) + 1)
    with tqdm(total=total, desc="speeds x methods", disable=not progress) as bar:
        for name, stage in stages:
            for speed in speeds:
                bar.set_postfix_str(f"{name}, U'_H {speed.point.condition.speed}")
                stage(speed)
                bar.update()
        _continuation(spec, speeds, jobs, bar)
    references = []
    for speed in tqdm(speeds, desc="polishing", disable=not progress):
        references.append(_count(spec, speed, jobs))
        for store in STORES:
            if ResultStore(speed.jobs[store].store).completed():
                write_summary(ResultStore(speed.jobs[store].store))
    results = [
        {
            m: method_at_speed(s.records(m), s.polished(m), ref)
            for m in METHODS
            if m not in s.unavailable
        }
        for s, ref in zip(speeds, references, strict=True)
    ]
    rows = sweep_rows(
        [s.point.condition.speed for s in speeds],
        [s.point.condition.stride_length for s in speeds],
        references,
        results,
        [s.policy_cost for s in speeds],
    )
    notes = [
        f"{method} not available at U'_H = {s.point.condition.speed}: {reason}"
        for s in speeds
        for method, reason in s.unavailable.items()
    ] + solve_totals(rows)
    write_sweep_comparison(out, rows, notes)
    return SweepComparison(rows, results, [s.reused for s in speeds], notes, out)


def compare_sweep(
    preset: str = "malinois",
    speeds: Sequence[float] = (0.3, 0.55, 0.8, 1.05, 1.3, 1.55, 1.8, 2.05, 2.3, 2.55, 2.8),
    *,
    random: int = 100,
    warm: int = 5,
    polish: int = 3,
    polish_intervals: int = POLISH_INTERVALS,
    policy: str | Path | Sequence[str | Path] | None = None,
    reference: str | Path | None = None,
    out: str | Path = "runs/compare-sweep/malinois",
    force_rate_coefficient_dalmatian: float = DALMATIAN_FORCE_RATE_COEFFICIENT,
    morphology: Mapping[str, float] | None = None,
    jobs: int | None = None,
    settings: SolverSettings | None = None,
    tolerances: Tolerances | None = None,
    contact_threshold: float = 0.01,
    progress: bool = True,
) -> SweepComparison:
    """Warm starts of a policy, continuation and gait templates against random multistart over
    speeds (module docstring); what ``quadgym compare --speeds`` runs.

    Args:
        preset: a Table 2 preset (morphology and D'(U'_H)).
        speeds: U'_H values, distinct, each in (0, 10]; solved in increasing order.
        random: random guesses N per speed, >= 1.
        warm: solves K per speed of every other method, in [1, N].
        polish: re-solve at least this many of each method's best solves, >= 1, on
            ``polish_intervals`` mesh intervals (2 to 1000).
        policy: trained policy folder, or several proposing together
            (:func:`~quadgym.train.compare.proposer_warm_starts`); default: the preset's
            shipped policy for a preset's body, else the shipped general proposer
            (:func:`quadgym.train.policies.default_policy`).
        reference: a ``quadgym sweep`` folder of the same problem and settings whose random
            solves are read instead of solved.
        out: the comparison folder; a rerun resumes.
        force_rate_coefficient_dalmatian: c'_1D of every condition.
        morphology: :class:`~quadgym.morphology.Morphology` fields to set (a custom morphology).
        jobs: worker processes (default: all cores).
        settings, tolerances, contact_threshold: as for
            :func:`quadgym.optim.gait_search.find_optimal_gait` [contact threshold: m g].
        progress: show progress bars.

    Raises:
        ValueError: naming the parameter, for a bad count, speed or reference.
    """
    for name, value, low in (
        ("random", random, 1),
        ("warm", warm, 1),
        ("polish", polish, 1),
        ("jobs", 1 if jobs is None else jobs, 1),
    ):
        check_count(name, value, low)
    speeds = list(speeds)
    if not speeds:
        raise ValueError("speeds must hold at least one U'_H value")
    for value in speeds:
        check_range("speeds (U'_H)", value, 0.0, 10.0, open_high=False)
    if len(set(speeds)) != len(speeds):
        raise ValueError(f"speeds must be distinct, got {speeds}")
    sweep = SweepSpec(
        grid([preset], sorted(speeds), [force_rate_coefficient_dalmatian], morphology),
        guesses=random,
        settings=settings or SolverSettings(),
        polish=polish,
        polish_intervals=polish_intervals,
        tolerances=tolerances or Tolerances(),
        contact_threshold=contact_threshold,
    )
    spec = SweepComparisonSpec(
        sweep,
        warm=warm,
        policy=policy_folders(policy),
        reference=None if reference is None else Path(reference),
    )
    return run_sweep_comparison(spec, out, jobs or os.cpu_count() or 1, progress)
