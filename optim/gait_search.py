"""The main job as a library call: the energetically optimal gait of one quadruped at one speed.

:func:`find_optimal_gait` runs what ``quadgym solve`` runs: random multistart from seeded guesses
(:func:`~quadgym.optim.multistart.multistart`), polishing of the best valid solves on a finer
mesh (:func:`~quadgym.optim.polish.polish`), and the summary of the store; the returned
:class:`GaitSearch` holds the pseudo-global optimum (the valid solve of lowest J_tot, Eq 19) and
draws its figures. Every solve is stored in ``out`` as it completes, so calling again with the
same arguments resumes, and a larger ``guesses`` extends the search::

    import quadgym
    search = quadgym.find_optimal_gait("dalmatian", guesses=8, out="runs/dalmatian")
    print(search.table())
    search.save_figures()
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from quadgym.checks import check_count, check_range
from quadgym.morphology import Condition, Morphology, preset
from quadgym.optim.job import Job
from quadgym.optim.multistart import multistart, write_summary
from quadgym.optim.polish import POLISH_INTERVALS
from quadgym.optim.polish import polish as polish_store
from quadgym.optim.record import SolveRecord
from quadgym.optim.solution_file import load_trajectory
from quadgym.optim.solve import SolverSettings
from quadgym.optim.store import ResultStore
from quadgym.optim.summary import Summary, gait_table
from quadgym.optim.validate import Tolerances
from quadgym.trajectory import Trajectory

__all__ = ["GaitSearch", "find_optimal_gait", "problem_job"]


@dataclass(frozen=True)
class GaitSearch:
    """The outcome of :func:`find_optimal_gait`: the store, its summary and its optimum.

    Attributes:
        morphology, condition: the problem solved.
        out: the results store (``summary.json``, ``solves/``, ``polished/``).
        summary: the store's summary (``summary.json``).
        best: the pseudo-global optimum (:func:`quadgym.optim.record.best`: the valid solve of
            lowest J_tot, polished re-solves first), None when no solve was valid.
        contact_threshold: force above which a limb is in contact in the gait readout [m g].
    """

    morphology: Morphology
    condition: Condition
    out: Path
    summary: Summary
    best: SolveRecord | None
    contact_threshold: float

    def table(self) -> str:
        """The optimum's gait as a Markdown table (what ``quadgym solve`` prints)."""
        return gait_table(self.summary)

    def trajectory(self) -> Trajectory:
        """The optimum's stride as a trajectory (dense samples of the collocation solution).

        Raises:
            ValueError: if no solve was valid.
        """
        if self.best is None:
            raise ValueError(f"no valid solve in {self.out}: there is no optimum to show")
        store = ResultStore(self.out).store_of(self.best)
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


def find_optimal_gait(
    morphology: Morphology | str = "dalmatian",
    condition: Condition | None = None,
    *,
    guesses: int = 8,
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
    """Find the energetically optimal gait by random multistart trajectory optimisation.

    Args:
        morphology: a :class:`Morphology` or the name of a Table 2 preset (``"dalmatian"``,
            ``"labrador"``, ``"malinois"``, ``"ridgeback_mix"``).
        condition: speed U'_H (Eq 28), stride length D' and force-rate coefficient; default:
            the preset's measured condition (required with a custom ``Morphology``).
        guesses: seeded random initial guesses, >= 1 (guess i uses seed ``seed + i``).
        polish: re-solve this many of the lowest-cost valid solves on ``polish_intervals``
            mesh intervals and choose the optimum among them (0: the multistart's own).
        seed: seed of the first guess, >= 0.
        out: folder of the results store; a rerun resumes where it stopped.
        jobs: worker processes, >= 1 (default: all cores).
        settings, tolerances: solver settings and validity thresholds (defaults as
            ``quadgym solve``'s).
        contact_threshold: force above which a limb is in contact, for the gait readout [m g],
            in (0, 10).
        progress: show progress bars.

    Raises:
        ValueError: naming the parameter, for a bad count, threshold or problem.
    """
    for name, value, low in (
        ("guesses", guesses, 1),
        ("polish", polish, 0),
        ("polish_intervals", polish_intervals, 2),
        ("seed", seed, 0),
        ("jobs", 1 if jobs is None else jobs, 1),
    ):
        check_count(name, value, low)
    check_range("contact_threshold (m g)", contact_threshold, 0.0, 10.0)
    job = problem_job(morphology, condition, out, settings, tolerances, contact_threshold, seed)
    morphology, condition = job.morphology, job.condition
    jobs = jobs or os.cpu_count() or 1
    multistart(job, guesses, first_seed=seed, jobs=jobs, progress=progress)
    polish_store(job, top=polish, intervals=polish_intervals, jobs=jobs, progress=progress)
    store = ResultStore(out)
    summary = write_summary(store)
    return GaitSearch(morphology, condition, Path(out), summary, store.best(), contact_threshold)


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
