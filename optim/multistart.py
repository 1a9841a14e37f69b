"""Random multistart on all local cores, resumable, with a progress bar.

Each worker process builds its CasADi problems once (``build_nlp`` is cached per process) and
solves guesses one at a time; each finished solve is written to the results store by the worker
itself, so a solve survives its parent being killed. On Linux, workers die with their parent
(``PR_SET_PDEATHSIG``): after a kill no orphan goes on solving a guess that the restarted run
would solve again. A restart skips the seeds already in the store, so every guess is solved
exactly once.
"""

from __future__ import annotations

import ctypes
import multiprocessing as mp
import os
import signal
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, replace

from tqdm import tqdm

from optim.job import Job, run_job
from optim.store import ResultStore
from optim.summary import summarise

__all__ = ["multistart"]


def _die_with_parent() -> None:
    """Worker initialiser: ask Linux to SIGKILL this process when its parent dies."""
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        pr_set_pdeathsig = 1
        libc.prctl(pr_set_pdeathsig, signal.SIGKILL)


def multistart(
    template: Job, guesses: int, first_seed: int = 0, jobs: int = 1, progress: bool = True
) -> dict:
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
    store.check_run(
        {
            "morphology": asdict(template.morphology),
            "condition": asdict(template.condition),
            "settings": repr(template.settings),
            "tolerances": asdict(template.tolerances),
            "contact_threshold": template.contact_threshold,
        }
    )
    seeds = [s for s in range(first_seed, first_seed + guesses) if s not in store.completed()]
    bar = tqdm(
        total=guesses,
        initial=guesses - len(seeds),
        desc="guesses",
        unit="solve",
        disable=not progress,
    )

    def finish(record: dict) -> None:
        bar.update()
        summary = summarise(store.records())
        store.write_json(store.root / "summary.json", summary)
        best = summary["best"]
        if best:
            bar.set_postfix(valid=summary["valid"], best=f"{best['cost_of_transport']:.4f}")

    if jobs == 1:
        for seed in seeds:
            finish(run_job(replace(template, seed=seed)))
    else:
        # One BLAS thread per worker: the workers already fill the cores (MUMPS inside IPOPT
        # otherwise starts a thread per core in every worker). Children inherit the setting.
        for variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
            os.environ.setdefault(variable, "1")
        context = mp.get_context("spawn")
        with ProcessPoolExecutor(jobs, mp_context=context, initializer=_die_with_parent) as pool:
            futures = [pool.submit(run_job, replace(template, seed=s)) for s in seeds]
            for future in as_completed(futures):
                finish(future.result())
    bar.close()
    summary = summarise(store.records())
    store.write_json(store.root / "summary.json", summary)
    return summary
