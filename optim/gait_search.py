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
      run.json, solves/, refined/    the random multistart (an ordinary store)
      <method>/                      the warm starts of one method: run.json, solves/,
                                     refined/, summary.json (seed i: its i-th guess)
      summary.json                   the random multistart's summary, with "methods" (each
                                     method's solves, valid solves, best J_tot, gait and note)
                                     and "agreement"; "best" is the optimum over every method,
                                     its "method" and "folder" (relative to out) say where

Every solve is stored as it completes, so calling again with the same arguments resumes, and a
larger ``guesses`` extends the search.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from quadgym.checks import check_count
from quadgym.morphology import Condition, Morphology, preset
from quadgym.optim.guess import Guess
from quadgym.optim.job import Job
from quadgym.optim.multistart import multistart, run_description, solve_guesses, write_summary
from quadgym.optim.polish import POLISH_INTERVALS
from quadgym.optim.polish import polish as polish_store
from quadgym.optim.solution_file import load_trajectory
from quadgym.optim.solve import SolverSettings
from quadgym.optim.store import ResultStore
from quadgym.optim.summary import gait_table
from quadgym.optim.validate import Tolerances
from quadgym.trajectory import Trajectory

__all__ = ["AGREEMENT", "RANDOM", "WARM_POLISH", "GaitSearch", "problem_job", "search_gait"]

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
    """The outcome of :func:`search_gait`: the store and its summary.

    Attributes:
        morphology, condition: the problem solved.
        out: the results store (``summary.json``, ``solves/``, ``refined/``).
        summary: the search's summary (as in ``summary.json``); ``summary["best"]`` is the
            pseudo-global optimum over every method, None when no solve was valid;
            ``summary["agreement"]`` the methods whose best lies within :data:`AGREEMENT` of it.
        contact_threshold: force above which a limb is in contact in the gait readout [m g].
    """

    morphology: Morphology
    condition: Condition
    out: Path
    summary: dict
    contact_threshold: float

    @property
    def best(self) -> dict | None:
        """The pseudo-global optimum's summary entry (J_tot, gait, lags, duty factors, the
        method that found it), or None."""
        return self.summary["best"]

    @property
    def agreement(self) -> list[str]:
        """The methods whose own best valid J_tot lies within :data:`AGREEMENT` of the
        optimum's (a lone method is a lone answer)."""
        return list(self.summary.get("agreement", []))

    def table(self) -> str:
        """The optimum's gait as a Markdown table (what ``quadgym solve`` prints)."""
        return gait_table(self.summary)

    def methods_table(self) -> str:
        """Each method's solves, valid solves, best J_tot and gait, and whether it agrees
        with the optimum (within :data:`AGREEMENT`), as a Markdown table."""
        rows = ["| method | solves | valid | best J_tot | gait | within 1 % | note |"]
        rows.append("| --- | --- | --- | --- | --- | --- | --- |")
        for method, entry in self.summary.get("methods", {}).items():
            cot = entry.get("cost_of_transport")
            rows.append(
                f"| {method} | {entry['solves']} | {entry['valid']} | "
                f"{'' if cot is None else f'{cot:.4f}'} | {entry.get('gait') or ''} | "
                f"{'yes' if entry.get('agrees') else 'no'} | {entry.get('note', '')} |"
            )
        return "\n".join(rows)

    def trajectory(self) -> Trajectory:
        """The optimum's stride as a trajectory (dense samples of the collocation solution).

        Raises:
            ValueError: if no solve was valid.
        """
        if self.best is None:
            raise ValueError(f"no valid solve in {self.out}: there is no optimum to show")
        store = ResultStore(self.out, self.best["folder"])
        return load_trajectory(store.solution_path(self.best["seed"]))

    def save_figures(self, folder: str | Path | None = None, title: str = "") -> list[Path]:
        """Gait diagram, ground reaction forces, stick figures and force-length loops of the
        optimum as PNGs in ``folder`` (default ``out/figures``); returns their paths."""
        from quadgym.plots import save_gait_figures  # matplotlib only when figures are drawn

        best = self.best
        if not title and best is not None:
            title = (
                f"U'_H = {self.condition.speed}: {best['gait']}, "
                f"J_tot = {best['cost_of_transport']:.4f}"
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
            intervals, and choose the optimum among them (0: no polishing).
        seed: seed of the first guess, >= 0.
        out: folder of the results store; a rerun resumes where it stopped.
        jobs: worker processes (default: all cores).
        settings, tolerances: solver settings and validity thresholds (defaults as
            ``quadgym solve``'s).
        contact_threshold: force above which a limb is in contact, for the gait readout [m g].
        progress: show progress bars.

    Raises:
        ValueError: for a count out of range, a method named ``"random"`` among the warm
            starts, no guesses at all, or an ``out`` that holds another run.
    """
    for name, value, low in (
        ("guesses", guesses, 0),
        ("polish", polish, 0),
        ("polish_intervals", polish_intervals, 2),
        ("seed", seed, 0),
    ):
        check_count(name, value, low)
    warm_starts = dict(warm_starts or {})
    if RANDOM in warm_starts:
        raise ValueError(f"warm_starts may not name the method {RANDOM!r} (the multistart's)")
    if guesses == 0 and not any(warm_starts.values()):
        raise ValueError("guesses must be >= 1 when no method proposes warm starts")
    job = problem_job(morphology, condition, out, settings, tolerances, contact_threshold, seed)
    morphology, condition = job.morphology, job.condition
    jobs = jobs or os.cpu_count() or 1
    warm_jobs = {}
    for method, starts in warm_starts.items():
        warm = replace(job, store=str(Path(out) / method), settings=job.settings.warm())
        store = ResultStore(warm.store)
        store.check_run({**run_description(warm), "method": method, "warm_starts": len(starts)})
        solve_guesses(warm, dict(enumerate(starts)), jobs)
        warm_jobs[method] = warm
    if guesses:
        multistart(job, guesses, first_seed=seed, jobs=jobs, progress=progress)
    if polish:
        for warm in warm_jobs.values():
            polish_store(warm, top=min(polish, WARM_POLISH), intervals=polish_intervals, jobs=jobs)
        polish_store(job, top=polish, intervals=polish_intervals, jobs=jobs, progress=progress)
    summary = portfolio_summary(Path(out), list(warm_starts), dict(notes or {}))
    return GaitSearch(morphology, condition, Path(out), summary, contact_threshold)


def portfolio_summary(out: Path, methods: Sequence[str], notes: Mapping[str, str]) -> dict:
    """The summary of a search (written to ``out/summary.json``): the random multistart's
    (:func:`~quadgym.optim.multistart.write_summary`) with ``methods`` (per method: solves,
    valid solves, best J_tot, gait, note), ``agreement`` (the methods within
    :data:`AGREEMENT` of the best) and ``best``, the optimum over every method with the
    ``method`` that found it and its ``folder`` relative to ``out``."""
    root = ResultStore(out)
    summaries = {RANDOM: write_summary(root)} if root.completed() else {}
    for method in methods:
        summaries[method] = write_summary(ResultStore(out / method))
    summary = dict(summaries.get(RANDOM) or write_summary(root))
    entries = {}
    for method, own in summaries.items():
        top = own["best"]
        entries[method] = {
            "solves": own["guesses"],
            "valid": own["valid_guesses"],
            "cost_of_transport": top["cost_of_transport"] if top else None,
            "gait": top["gait"] if top else None,
            "note": notes.get(method, ""),
        }
    for method in methods:
        entries.setdefault(method, {"solves": 0, "valid": 0, "note": notes.get(method, "")})
    found = {m: s["best"] for m, s in summaries.items() if s["best"] is not None}
    best_method = min(found, key=lambda m: found[m]["cost_of_transport"], default=None)
    if best_method is not None:
        top = found[best_method]
        prefix = "" if best_method == RANDOM else f"{best_method}/"
        summary["best"] = {**top, "method": best_method, "folder": prefix + top["folder"]}
        limit = top["cost_of_transport"] * (1 + AGREEMENT)
        summary["agreement"] = [m for m, t in found.items() if t["cost_of_transport"] <= limit]
    else:
        summary["best"], summary["agreement"] = None, []
    for method, entry in entries.items():
        cot = entry.get("cost_of_transport")
        entry["agrees"] = cot is not None and method in summary["agreement"]
        entry["excess"] = (
            cot / summary["best"]["cost_of_transport"] - 1
            if cot is not None and summary["best"]
            else math.nan
        )
    summary["methods"] = entries
    root.write_json(out / "summary.json", summary)
    return summary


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
