"""One multistart job: solve from one seeded random guess, validate, analyse, store."""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np

from quadgym.gait import analyse_gait
from quadgym.morphology import Condition, Morphology
from quadgym.optim.guess import Guess, random_guess
from quadgym.optim.record import PolishOrigin, SolveRecord
from quadgym.optim.solution_file import save_solution
from quadgym.optim.solve import SolverSettings, StrideSolution, solve_stride
from quadgym.optim.store import ResultStore
from quadgym.optim.stride_trajectory import ContactOverlapError, to_trajectory
from quadgym.optim.transcription import NLPStructure
from quadgym.optim.validate import Tolerances, validate

__all__ = ["Job", "run_job", "store_solution"]


@dataclass(frozen=True)
class Job:
    """Everything a worker needs to solve one guess and store it.

    Attributes:
        morphology, condition: the problem.
        seed: seed of the random guess (the record's key in the store).
        store: folder of the results store.
        settings: solver settings; tolerances: validity thresholds.
        contact_threshold: force above which a limb is in contact, for gait analysis [m g].
        guess: an initial guess to use instead of the seeded random one.
    """

    morphology: Morphology
    condition: Condition
    seed: int
    store: str
    settings: SolverSettings = field(default_factory=SolverSettings)
    tolerances: Tolerances = field(default_factory=Tolerances)
    contact_threshold: float = 0.01
    guess: Guess | None = None

    def structures(self) -> tuple[NLPStructure, ...]:
        """The NLP structures this job's solve builds (for :func:`pool_map` to build first)."""
        return self.settings.structures()


def run_job(job: Job) -> SolveRecord:
    """Solve, validate and store one guess; returns the stored record."""
    start = time.perf_counter()
    m, c = job.morphology, job.condition
    guess = job.guess or random_guess(
        np.random.default_rng(job.seed),
        c.stride_length,
        (m.hind_leg_length, m.fore_leg_length),
        job.settings.bounds,
    )
    solution = solve_stride(m, c, guess, job.settings)
    guess_kind = "given" if job.guess is not None else "random"
    return store_solution(job, ResultStore(job.store), solution, start, guess=guess_kind)


def store_solution(
    job: Job,
    store: ResultStore,
    solution: StrideSolution,
    start: float,
    guess: str | None = None,
    polished_from: PolishOrigin | None = None,
    relaxation_scale: float = 1.0,
) -> SolveRecord:
    """Validate and analyse ``solution``, write its record and solution file to ``store``.

    ``start`` is the job's :func:`time.perf_counter` at its start; ``guess``,
    ``polished_from`` and ``relaxation_scale`` are the record's
    (:class:`~quadgym.optim.record.SolveRecord`).

    A stride that loads a limb through both footholds at once is no trajectory
    (:class:`~quadgym.optim.stride_trajectory.ContactOverlapError`): it is stored invalid, with
    no gait and no dense per-limb arrays.
    """
    m, c = job.morphology, job.condition
    validity = validate(solution, m, c, job.tolerances)
    try:
        trajectory = to_trajectory(solution.stride, m, c, tolerance=job.tolerances.overlap)
    except ContactOverlapError:
        trajectory = None
    gait = None if trajectory is None else analyse_gait(trajectory, threshold=job.contact_threshold)
    record = SolveRecord(
        seed=job.seed,
        validity=validity,
        gait=gait,
        mesh_intervals=solution.structure.intervals,
        collocation_degree=solution.structure.degree,
        stages=tuple(solution.reports),
        seconds=time.perf_counter() - start,
        guess=guess,
        polished_from=polished_from,
        relaxation_scale=relaxation_scale,
    )
    meta = {
        "morphology": asdict(m),
        "condition": asdict(c),
        "force_rate_coefficient": c.force_rate_coefficient(m),
        **record.to_dict(),
    }
    save_solution(
        store.solution_path(job.seed), solution.stride, trajectory, meta, solution.multipliers
    )
    store.write(record)
    return record
