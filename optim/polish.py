"""Polishing: re-solve the best local optima of a multistart on a finer mesh.

The multistart explores on a mesh chosen for speed (24 intervals); there J_tot is converged to
about 2 % (measured: a Dalmatian singlefoot walk gave 0.1961, 0.1948, 0.1925, 0.1922 at 24,
32, 48, 64 intervals), comparable to the cost gaps between competing gaits. So the ``top``
valid solutions are re-solved on ``intervals`` (:data:`POLISH_INTERVALS`) with
:func:`quadgym.optim.solve.refine` and the pseudo-global optimum is chosen among those. By
default the intervals go where the coarse solve's discretisation error is (``mesh="error"``)
and the re-solve starts from the multipliers stored with the coarse solve
(:mod:`quadgym.optim.multipliers`). Solves that fail only the mesh-error check are polished
too (:func:`polishable`). Results go to ``refined/`` in the store, one record per seed,
written as each completes, skipped when present (resumable).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

from tqdm import tqdm

from quadgym.optim.job import Job, store_solution
from quadgym.optim.multistart import pool_map
from quadgym.optim.record import Refinement, SolveRecord
from quadgym.optim.solution_file import load_multipliers, load_stride
from quadgym.optim.solve import refine
from quadgym.optim.store import ResultStore
from quadgym.optim.transcription import NLPStructure
from quadgym.optim.validate import validate

__all__ = [
    "POLISH_INTERVALS",
    "PolishJob",
    "polish",
    "polish_jobs",
    "polish_seeds",
    "run_polish",
    "top_polishable",
]

REFINED = "refined"

#: Mesh intervals of a polishing re-solve. Measured on the best five of 50-guess runs, each
#: started from its carried multipliers (J_tot; seconds on one core): Dalmatian singlefoots
#: 0.1923-0.1929 on 48 error-driven intervals (1-4 s), 0.1916-0.1924 on 72 (3-8 s),
#: 0.1911-0.1918 on 96 (7-16 s); Labrador trots 0.4400, 0.4398-0.4400, 0.4384-0.4391 (3, 7-11,
#: 12-19 s). Each refinement still lowers J_tot by 0.2-0.5 %, so the finest of those.
POLISH_INTERVALS = 96


@dataclass(frozen=True)
class PolishJob:
    """Refine the stored solve of ``job.seed`` on ``intervals`` mesh intervals.

    A re-solve that fails only the mesh-error check is refined again on twice the intervals,
    while that stays within ``max_intervals`` (measured: the Dalmatian's singlefoot optimum
    at c'_1D = 3e-5 has J_tot 0.0848 and mesh error 1.07e-3 on 48 intervals, 0.0845 and
    1.7e-4 on 96). ``mesh``: where the intervals go, ``"error"`` (where the coarse solve's
    discretisation error is) or ``"uniform"`` (:func:`quadgym.optim.solve.refine`).
    """

    job: Job
    intervals: int = POLISH_INTERVALS
    max_intervals: int = 96
    mesh: str = "error"

    def structures(self) -> tuple[NLPStructure, ...]:
        """The NLP structure of the first re-solve (for :func:`pool_map` to build first)."""
        return (self.job.settings.refine_structure(self.intervals),)


def run_polish(task: PolishJob) -> SolveRecord:
    """Refine one stored solution, validate, analyse and store it under refined/."""
    start = time.perf_counter()
    job = task.job
    path = ResultStore(job.store).solution_path(job.seed)
    stride, multipliers = load_stride(path), load_multipliers(path)
    coarse = ResultStore(job.store).records_by_seed()[job.seed]
    intervals = task.intervals
    while True:
        solution = refine(
            stride,
            job.morphology,
            job.condition,
            intervals,
            job.settings,
            task.mesh,
            multipliers,
        )
        if 2 * intervals > task.max_intervals or not _fails_only_mesh_error(job, solution):
            break
        intervals *= 2
    origin = Refinement(coarse.mesh_intervals, coarse.cost_of_transport)
    return store_solution(
        job, ResultStore(job.store, REFINED), solution, start, refined_from=origin
    )


def polish(
    template: Job,
    top: int = 5,
    intervals: int = POLISH_INTERVALS,
    jobs: int = 1,
    progress: bool = False,
) -> list[SolveRecord]:
    """Refine the ``top`` polishable solves of lowest J_tot in ``template.store``.

    Returns the refined records (stored in ``refined/``), lowest J_tot first.
    """
    todo = polish_jobs(template, top, intervals)
    with tqdm(total=len(todo), desc="polishing", unit="solve", disable=not progress) as bar:
        pool_map(run_polish, todo, jobs, lambda record: bar.update())
    done = ResultStore(template.store, REFINED).records_by_seed()
    return sorted((done[s] for s in _top_seeds(template, top)), key=_cost)


def polish_seeds(
    template: Job, seeds, intervals: int = POLISH_INTERVALS, jobs: int = 1
) -> dict[int, SolveRecord]:
    """Refine the stored solves of ``seeds`` in ``template.store`` that are not yet refined.

    Returns the refined records of ``seeds`` (stored in ``refined/``), keyed by seed.
    """
    wanted = set(seeds)
    refined = ResultStore(template.store, REFINED).completed()
    todo = [PolishJob(replace(template, seed=s), intervals) for s in sorted(wanted - refined)]
    pool_map(run_polish, todo, jobs)
    done = ResultStore(template.store, REFINED).records_by_seed()
    return {s: r for s, r in done.items() if s in wanted}


def polish_jobs(template: Job, top: int = 5, intervals: int = POLISH_INTERVALS) -> list[PolishJob]:
    """The re-solves :func:`polish` runs: the ``top`` best polishable seeds not yet refined."""
    refined = ResultStore(template.store, REFINED).completed()
    return [
        PolishJob(replace(template, seed=s), intervals)
        for s in _top_seeds(template, top)
        if s not in refined
    ]


def _fails_only_mesh_error(job: Job, solution) -> bool:
    validity = validate(solution, job.morphology, job.condition, job.tolerances)
    return not validity.valid and all(r.startswith("mesh_error") for r in validity.reasons)


def polishable(record: SolveRecord) -> bool:
    """Valid, or failing only the discretisation-error check, which refinement is there to cure
    (at low force-rate penalties the forces are near impulsive, and every solve on the
    multistart's mesh fails that check alone: measured for the Dalmatian at c'_1D = 3e-5)."""
    return record.valid or all(r.startswith("mesh_error") for r in record.validity.reasons)


def _top_seeds(template: Job, top: int) -> list[int]:
    """Seeds of the ``top`` polishable solves of lowest J_tot in ``template.store``."""
    if not (isinstance(top, int) and top >= 0):
        raise ValueError(f"top must be an integer >= 0, got {top!r}")
    return top_polishable(ResultStore(template.store).records(), top)


def top_polishable(records: list[SolveRecord], top: int) -> list[int]:
    """Seeds of the ``top`` :func:`polishable` ``records`` of lowest J_tot (ties: seed order)."""
    candidates = sorted(filter(polishable, records), key=_cost)
    return [r.seed for r in candidates[:top]]


def _cost(record: SolveRecord) -> float:
    """J_tot (Eq 19), the order of polishing."""
    return record.cost_of_transport
