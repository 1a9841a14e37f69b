"""Random multistart on all local cores, resumable, with a progress bar.

Before the workers start, this process builds the CasADi problems the tasks solve (their
``structures()``; ``build_nlp`` is cached per process) and, on Linux, forks the workers from
itself, so they inherit the built problems and start solving at once; elsewhere workers are
spawned and build their own. Each worker solves guesses one at a time and writes each finished
solve to the results store itself, so a solve survives its parent being killed. On Linux,
workers die with their parent (``PR_SET_PDEATHSIG``): after a kill no orphan goes on solving a
guess that the restarted run would solve again. A restart skips the seeds already in the
store, so every guess is solved exactly once.
"""

from __future__ import annotations

import contextlib
import contextvars
import ctypes
import multiprocessing as mp
import os
import signal
import sys
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import replace
from pathlib import Path
from typing import TypeVar

from tqdm import tqdm

from quadgym.optim.guess import Guess
from quadgym.optim.job import Job, run_job
from quadgym.optim.record import SolveRecord
from quadgym.optim.store import ResultStore, RunDescription
from quadgym.optim.summary import Summary, summarise
from quadgym.optim.transcription import prebuild

__all__ = ["mapped_by", "multistart", "pool_map", "solve_guesses", "write_summary"]

T = TypeVar("T")
R = TypeVar("R")


#: The mapper that :func:`pool_map` hands its tasks to while :func:`mapped_by` is in force.
_MAPPER: contextvars.ContextVar[Callable | None] = contextvars.ContextVar("mapper", default=None)


@contextlib.contextmanager
def mapped_by(mapper: Callable):
    """Within this context every :func:`pool_map` calls ``mapper(function, tasks, on_result)``
    instead of running its own worker processes (e.g. the Ray backend's map:
    :meth:`quadgym.optim.backends.Backend.session`)."""
    token = _MAPPER.set(mapper)
    try:
        yield
    finally:
        _MAPPER.reset(token)


def _die_with_parent() -> None:
    """Worker initialiser: ask Linux to SIGKILL this process when its parent dies."""
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        pr_set_pdeathsig = 1
        libc.prctl(pr_set_pdeathsig, signal.SIGKILL)


def pool_map(
    function: Callable[[T], R],
    tasks: list[T],
    jobs: int,
    on_result: Callable[[R], None] | None = None,
) -> None:
    """Run ``function`` on each task, in this process (``jobs`` = 1) or in ``jobs`` workers.

    Tasks that have a ``structures()`` method (:class:`quadgym.optim.job.Job`,
    :class:`quadgym.optim.polish.PolishJob`) get those NLPs built here first; on Linux the
    workers are forked from this process and inherit them (measured: a spawned worker spent
    2-4 s building the four stage NLPs before its first solve). Workers die with their parent
    and use one BLAS thread each (they already fill the cores; MUMPS inside IPOPT would
    otherwise start a thread per core in every worker). ``on_result`` sees each result as it
    completes. Within :func:`mapped_by` the tasks go to its mapper instead.
    """
    handle = on_result or (lambda result: None)
    mapper = _MAPPER.get()
    if mapper is not None:
        mapper(function, tasks, handle)
        return
    if jobs == 1 or len(tasks) <= 1:
        for task in tasks:
            handle(function(task))
        return
    for variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ.setdefault(variable, "1")  # inherited by the workers
    fork = sys.platform.startswith("linux")
    if fork:
        prebuild(dict.fromkeys(s for task in tasks for s in _structures(task)))
    context = mp.get_context("fork" if fork else "spawn")
    with ProcessPoolExecutor(jobs, mp_context=context, initializer=_die_with_parent) as pool:
        for future in as_completed([pool.submit(function, task) for task in tasks]):
            handle(future.result())


def _structures(task) -> tuple:
    """The NLP structures ``task`` will solve, if it says."""
    structures = getattr(task, "structures", None)
    return tuple(structures()) if callable(structures) else ()


def multistart(
    template: Job, guesses: int, first_seed: int = 0, jobs: int = 1, progress: bool = True
) -> Summary:
    """Solve seeds ``first_seed .. first_seed + guesses - 1`` not yet in the store.

    Args:
        template: the job; its ``seed`` is replaced by each guess's seed.
        guesses: number of random guesses, >= 1.
        first_seed: seed of the first guess.
        jobs: worker processes, >= 1.
        progress: show a progress bar.

    Returns:
        The run summary (also written to ``summary.json`` after every solve).
    """
    if not (isinstance(guesses, int) and guesses >= 1):
        raise ValueError(f"guesses must be an integer >= 1, got {guesses!r}")
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ValueError(f"jobs must be an integer >= 1, got {jobs!r}")
    store = ResultStore(template.store)
    tasks = random_tasks(template, guesses, first_seed)
    bar = tqdm(
        total=guesses,
        initial=guesses - len(tasks),
        desc="guesses",
        unit="solve",
        disable=not progress,
    )

    def finish(record: SolveRecord) -> None:
        bar.update()
        summary = write_summary(store)
        if summary.best:
            bar.set_postfix(
                valid_guesses=summary.valid_guesses,
                cost_of_transport=f"{summary.best.cost_of_transport:.4f}",
            )

    pool_map(run_job, tasks, jobs, finish)
    bar.close()
    return write_summary(store)


def random_tasks(template: Job, guesses: int, first_seed: int = 0) -> list[Job]:
    """The jobs of seeds ``first_seed .. first_seed + guesses - 1`` not yet in the store
    (whose run.json is written, or checked against ``template``'s run)."""
    store = ResultStore(template.store)
    store.check_run(RunDescription.of(template))
    done = store.completed()
    seeds = range(first_seed, first_seed + guesses)
    return [replace(template, seed=s) for s in seeds if s not in done]


def interleave(first: Sequence[T], second: Sequence[T]) -> list[T]:
    """``first[0], second[0], first[1], second[1], ...``, then the rest of the longer one."""
    merged: list[T] = []
    for i in range(max(len(first), len(second))):
        merged += [*first[i : i + 1], *second[i : i + 1]]
    return merged


def solve_guesses(template: Job, guesses: Mapping[int, Guess | None], jobs: int = 1) -> None:
    """Solve each ``seed: guess`` not yet in ``template.store``, resumably.

    A given guess is a warm start: solved with ``template.settings.warm()`` (no first
    continuation stage); ``None`` is the seeded random guess of that seed, solved with every
    stage.
    """
    done = ResultStore(Path(template.store)).completed()
    tasks = [
        replace(template, seed=seed, guess=guess)
        if guess is None
        else replace(template, seed=seed, guess=guess, settings=template.settings.warm())
        for seed, guess in guesses.items()
        if seed not in done
    ]
    pool_map(run_job, tasks, jobs)


def write_summary(store: ResultStore) -> Summary:
    """Summarise the store's solves (and polished solves) into summary.json."""
    summary = summarise(store.records(), store.polished.records())
    store.write_json(store.root / "summary.json", summary.to_dict())
    return summary
