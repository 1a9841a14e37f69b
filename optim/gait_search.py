"""The search at one condition: random multistart beside warm starts of other methods.

:func:`search_gait` runs random multistart from seeded guesses
(:func:`~quadgym.optim.multistart.multistart`, the paper's method) and, beside it, the warm
starts that other methods propose (each method's guesses solved from the continuation's second
stage into a store of its own), polishes the best valid solves of each on a finer mesh
(:func:`~quadgym.optim.polish.polish`), and summarises them: the pseudo-global optimum (the
valid solve of lowest J_tot, Eq 19, over every method) and the **agreement**, the methods whose
own best lies within :data:`AGREEMENT` of it. :func:`quadgym.find_optimal_gait`
(:mod:`quadgym.train.portfolio`) is this search with the gait templates and the proposer's warm
starts. Layout of ``out``::

    out/
      run.json, solves/, polished/   the random multistart (an ordinary store)
      <method>/                      the warm starts of one method: run.json, solves/,
                                     polished/, summary.json (seed i: its i-th guess)
      summary.json                   the random multistart's summary, with "methods" (each
                                     method's solves, valid solves, best J_tot, gait and note)
                                     and "agreement"; "best" is the optimum over every method,
                                     its "method" and "folder" (relative to out) say where
                                     (:class:`~quadgym.optim.summary.Summary`)

Every solve is stored as it completes, so calling again with the same arguments resumes, and a
larger ``guesses`` extends the search.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from tqdm import tqdm

from quadgym.checks import check_count, check_range
from quadgym.morphology import Condition, Morphology, preset
from quadgym.optim.guess import Guess
from quadgym.optim.job import Job, run_job
from quadgym.optim.multistart import interleave, pool_map, random_tasks, write_summary
from quadgym.optim.polish import POLISH_INTERVALS, check_polish_intervals
from quadgym.optim.polish import polish as polish_store
from quadgym.optim.record import Entry, SolveRecord
from quadgym.optim.solution_file import load_trajectory
from quadgym.optim.solve import SolverSettings
from quadgym.optim.store import ResultStore, RunDescription
from quadgym.optim.summary import MethodSummary, Summary, gait_table
from quadgym.optim.validate import Tolerances
from quadgym.tables import markdown_table
from quadgym.trajectory import Trajectory

__all__ = [
    "AGREEMENT",
    "RANDOM",
    "WARM_POLISH",
    "GaitSearch",
    "check_search",
    "portfolio_summary",
    "problem_job",
    "search_gait",
    "warm_job",
]

#: A method agrees with a condition's answer when its own best valid J_tot lies within this
#: fraction of the best over every method.
AGREEMENT = 0.01
#: The name of the random multistart among the methods.
RANDOM = "random"
#: Polishing re-solves of each warm-start method's best valid solves (the random multistart's
#: count is the search's ``polish``).
WARM_POLISH = 2


@dataclass(frozen=True)
class GaitSearch:
    """The outcome of :func:`search_gait`: the store, its summary and its optimum.

    Attributes:
        morphology, condition: the problem solved.
        out: the results folder (layout: module docstring).
        summary: the search's summary (``summary.json``): the random multistart's counts,
            each method's line (``methods``), the ``agreement``, and as ``best`` the optimum
            over every method, its ``method`` and ``folder`` (relative to ``out``) saying
            where it lies.
        best: the pseudo-global optimum (the valid solve of lowest J_tot over every method,
            polished re-solves first within each), None when no solve was valid.
        contact_threshold: force above which a limb is in contact in the gait readout [m g].
    """

    morphology: Morphology
    condition: Condition
    out: Path
    summary: Summary
    best: SolveRecord | None
    contact_threshold: float

    @property
    def agreement(self) -> list[str]:
        """The methods whose own best valid J_tot lies within :data:`AGREEMENT` of the
        optimum's (a lone method is a lone answer)."""
        return list(self.summary.agreement)

    def table(self) -> str:
        """The optimum's gait as a Markdown table (what ``quadgym solve`` prints)."""
        return gait_table(self.summary)

    def methods_table(self) -> str:
        """Each method's solves, valid solves, best J_tot and gait, whether it agrees with the
        optimum (within :data:`AGREEMENT`) and its note, as a Markdown table."""
        return markdown_table(
            [
                {
                    "method": method,
                    "solves": line.solves,
                    "valid": line.valid,
                    "best J_tot": line.cost_of_transport,
                    "gait": line.gait,
                    "within 1 %": line.agrees,
                    "note": line.note,
                }
                for method, line in self.summary.methods.items()
            ]
        )

    def trajectory(self) -> Trajectory:
        """The optimum's stride as a trajectory (dense samples of the collocation solution).

        Raises:
            ValueError: if no solve was valid.
        """
        if self.best is None or self.summary.best is None:
            raise ValueError(f"no valid solve in {self.out}: there is no optimum to show")
        store = ResultStore(self.out).store_of(self.summary.best)
        return load_trajectory(store.solution_path(self.best.seed))

    def save_figures(self, folder: str | Path | None = None, title: str = "") -> list[Path]:
        """Gait diagram, ground reaction forces, stick figures and force-length loops of the
        optimum as PNGs in ``folder`` (default ``out/figures``); returns their paths."""
        from quadgym.plots import save_gait_figures  # matplotlib only when figures are drawn

        best = self.best
        if not title and best is not None and best.gait is not None:
            title = (
                f"U'_H = {self.condition.speed}: {best.gait.gait}, "
                f"J_tot = {best.cost_of_transport:.4f}"
            )
        return save_gait_figures(
            self.trajectory(),
            self.out / "figures" if folder is None else Path(folder),
            threshold=self.contact_threshold,
            title=title,
        )


def search_gait(
    morphology: Morphology | str = "dalmatian",
    condition: Condition | None = None,
    *,
    guesses: int = 8,
    warm_starts: Mapping[str, Sequence[Guess]] | None = None,
    notes: Mapping[str, str] | None = None,
    polish: int = 5,
    polish_intervals: int = POLISH_INTERVALS,
    seed: int = 0,
    out: str | Path = "runs/dalmatian",
    jobs: int | None = None,
    settings: SolverSettings | None = None,
    tolerances: Tolerances | None = None,
    contact_threshold: float = 0.01,
    progress: bool = True,
) -> GaitSearch:
    """Find the energetically optimal gait from random guesses and other methods' warm starts.

    Args:
        morphology: a :class:`Morphology` or the name of a Table 2 preset (``"dalmatian"``,
            ``"labrador"``, ``"malinois"``, ``"ridgeback_mix"``).
        condition: speed U'_H (Eq 28), stride length D' and force-rate coefficient; default:
            the preset's measured condition (required with a custom ``Morphology``).
        guesses: seeded random initial guesses, >= 0 (guess i uses seed ``seed + i``; 0: none,
            which needs warm starts).
        warm_starts: method name -> its initial guesses, each solved with
            ``settings.warm()`` (the continuation without its first stage) into ``out/<name>/``;
            a method with no guesses is listed in the summary with its note.
        notes: method name -> why it proposed what it did (e.g. outside a policy's range).
        polish: re-solve this many of the random multistart's lowest-cost valid solves, and
            up to :data:`WARM_POLISH` of each warm-start method's, on ``polish_intervals`` mesh
            intervals (2 to 1000), and choose the optimum among them (0: no polishing).
        seed: seed of the first guess, >= 0.
        out: folder of the results store; a rerun resumes where it stopped.
        jobs: worker processes, >= 1 (default: all cores).
        settings, tolerances: solver settings and validity thresholds (defaults as
            ``quadgym solve``'s).
        contact_threshold: force above which a limb is in contact, for the gait readout [m g],
            in (0, 10).
        progress: show progress bars.

    Raises:
        ValueError: naming the parameter, for a count or threshold out of range, a method
            named ``"random"`` among the warm starts, no guesses at all, a bad problem, or an
            ``out`` that holds another run.
    """
    check_search(guesses, polish, polish_intervals, seed, jobs, contact_threshold)
    warm_starts = dict(warm_starts or {})
    if RANDOM in warm_starts:
        raise ValueError(f"warm_starts may not name the method {RANDOM!r} (the multistart's)")
    if guesses == 0 and not any(warm_starts.values()):
        raise ValueError("guesses must be >= 1 when no method proposes warm starts")
    job = problem_job(morphology, condition, out, settings, tolerances, contact_threshold, seed)
    morphology, condition = job.morphology, job.condition
    jobs = jobs or os.cpu_count() or 1
    warm_jobs = [warm_job(job, method, len(starts)) for method, starts in warm_starts.items()]
    warm_tasks = []
    for warm, starts in zip(warm_jobs, warm_starts.values(), strict=True):
        done = ResultStore(warm.store).completed()
        warm_tasks += [
            replace(warm, seed=i, guess=g) for i, g in enumerate(starts) if i not in done
        ]
    tasks = interleave(random_tasks(job, guesses, seed) if guesses else [], warm_tasks)
    total = guesses + sum(len(starts) for starts in warm_starts.values())
    with tqdm(
        total=total, initial=total - len(tasks), desc="solves", unit="solve", disable=not progress
    ) as bar:
        pool_map(run_job, tasks, jobs, lambda record: bar.update())
    if polish:
        for warm in warm_jobs:
            polish_store(warm, top=min(polish, WARM_POLISH), intervals=polish_intervals, jobs=jobs)
        polish_store(job, top=polish, intervals=polish_intervals, jobs=jobs, progress=progress)
    out = Path(out)
    summary = portfolio_summary(out, list(warm_starts), dict(notes or {}))
    best = None if summary.best is None else ResultStore(out).record_of(summary.best)
    return GaitSearch(morphology, condition, out, summary, best, contact_threshold)


def check_search(
    guesses: int,
    polish: int,
    polish_intervals: int,
    seed: int,
    jobs: int | None,
    contact_threshold: float,
) -> None:
    """Refuse counts or a contact threshold of :func:`search_gait` out of range (its Args),
    before anything is solved.

    Raises:
        ValueError: naming the parameter and its allowed range.
    """
    for name, value, low in (
        ("guesses", guesses, 0),
        ("polish", polish, 0),
        ("seed", seed, 0),
        ("jobs", 1 if jobs is None else jobs, 1),
    ):
        check_count(name, value, low)
    check_polish_intervals(polish_intervals)
    check_range("contact_threshold (m g)", contact_threshold, 0.0, 10.0)


def warm_job(job: Job, method: str, count: int) -> Job:
    """The job template of one warm-start method's store below ``job.store``, solving with
    ``job.settings.warm()``; its run.json written (the run, the method, ``count`` guesses)."""
    warm = replace(job, store=str(Path(job.store) / method), settings=job.settings.warm())
    ResultStore(warm.store).check_run(RunDescription.of(warm, method=method, warm_starts=count))
    return warm


def portfolio_summary(out: Path, methods: Sequence[str], notes: Mapping[str, str]) -> Summary:
    """The summary of a search, written to ``out/summary.json``: the random multistart's
    (:func:`~quadgym.optim.multistart.write_summary`; each method's store gets its own) with
    ``methods`` (per method: solves, valid solves, best J_tot, gait, note, whether it agrees,
    its excess over the optimum), ``agreement`` (the methods within :data:`AGREEMENT` of the
    optimum) and as ``best`` the optimum over every method, with the ``method`` that found it
    and its ``folder`` relative to ``out``."""
    root = ResultStore(out)
    own = {RANDOM: write_summary(root)} if root.completed() else {}
    for method in methods:
        own[method] = write_summary(ResultStore(out / method))
    found = {m: s.best for m, s in own.items() if s.best is not None}
    optimum: Entry | None = None
    agreement: tuple[str, ...] = ()
    if found:
        method = min(found, key=lambda m: _cost(found[m]))
        top = found[method]
        folder = top.folder if method == RANDOM else f"{method}/{top.folder}"
        optimum = replace(top, method=method, folder=folder)
        limit = _cost(top) * (1 + AGREEMENT)
        agreement = tuple(m for m, entry in found.items() if _cost(entry) <= limit)
    lines = {}
    for method, summary in own.items():
        own_best = summary.best
        cost = None if own_best is None else own_best.cost_of_transport
        lines[method] = MethodSummary(
            solves=summary.guesses,
            valid=summary.valid_guesses,
            cost_of_transport=cost,
            gait=None if own_best is None else own_best.gait,
            note=notes.get(method, ""),
            agrees=cost is not None and method in agreement,
            excess=math.nan if cost is None or optimum is None else cost / _cost(optimum) - 1,
        )
    random = own.get(RANDOM) or write_summary(root)
    summary = replace(random, best=optimum, agreement=agreement, methods=lines)
    root.write_json(out / "summary.json", summary.to_dict())
    return summary


def _cost(entry: Entry) -> float:
    """An entry's J_tot, NaN where it has none (never for a valid solve's)."""
    return math.nan if entry.cost_of_transport is None else entry.cost_of_transport


def problem_job(
    morphology: Morphology | str,
    condition: Condition | None,
    store: str | Path,
    settings: SolverSettings | None = None,
    tolerances: Tolerances | None = None,
    contact_threshold: float = 0.01,
    seed: int = 0,
) -> Job:
    """The job template of a problem given as a preset name (its measured condition unless
    ``condition`` is given) or as a :class:`Morphology` with its :class:`Condition`."""
    if isinstance(morphology, str):
        case = preset(morphology)
        morphology, condition = case.morphology, condition or case.condition()
    elif condition is None:
        raise ValueError("condition is required with a custom Morphology (speed, stride length)")
    return Job(
        morphology,
        condition,
        seed=seed,
        store=str(store),
        settings=settings or SolverSettings(),
        tolerances=tolerances or Tolerances(),
        contact_threshold=contact_threshold,
    )
