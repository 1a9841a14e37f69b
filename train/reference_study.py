"""A stored random-multistart study as the random side of a comparison: read, not re-solved.

A sweep folder written by ``quadgym sweep`` (:mod:`quadgym.optim.sweep`) holds each condition's
seeded random solves in ``ROOT/conditions/<key>/``. :func:`reuse_study` copies the solves of the
wanted seeds of one condition into the comparison's own random store (record and solution file,
each atomically, the solution first, as every store is written), and their polished re-solves
when the study polished on the same mesh, so that the comparison solves only the seeds the study
lacks and its folder stands on its own. The study must have solved the same problem with the same
settings (its ``run.json`` equal to the comparison's); the study itself is left untouched.
"""

from __future__ import annotations

import shutil
from collections.abc import Iterable
from pathlib import Path

from quadgym.optim.job import Job
from quadgym.optim.store import CONDITIONS, SWEEP, ResultStore, RunDescription, atomic_write

__all__ = ["read_study", "reuse_study"]


def _copy(source: ResultStore, target: ResultStore, seed: int) -> None:
    for src, dst in (
        (source.solution_path(seed), target.solution_path(seed)),
        (source.record_path(seed), target.record_path(seed)),
    ):
        if src.is_file():
            atomic_write(dst, lambda tmp, src=src: shutil.copyfile(src, tmp))


def read_study(study: str | Path) -> dict:
    """The sweep.json of the sweep folder ``study``.

    Raises:
        ValueError: if ``study`` is no sweep folder.
    """
    store = ResultStore(study)
    if store.kind != SWEEP:
        raise ValueError(f"reference {study} is not a quadgym sweep folder (no sweep.json)")
    return store.spec()


def reuse_study(
    study: str | Path, key: str, job: Job, seeds: Iterable[int], polish_intervals: int
) -> int:
    """Copy the study's solves of ``seeds`` at condition ``key`` into ``job.store``.

    Args:
        study: a sweep folder (sweep.json, conditions/).
        key: the condition's key (:attr:`quadgym.optim.sweep.SweepPoint.key`).
        job: the comparison's random-multistart job at that condition (its store receives).
        seeds: the seeds wanted.
        polish_intervals: the comparison's polishing mesh; the study's re-solves are copied
            when its sweep.json has the same.

    Returns:
        How many of ``seeds`` the study holds (now in ``job.store``); 0 where the study lacks
        the condition.

    Raises:
        ValueError: if ``study`` is no sweep folder, or solved the condition with another
            problem or settings.
    """
    spec = read_study(study)
    source = ResultStore(Path(study) / CONDITIONS / key)
    if source.run is None:
        return 0
    differ = source.differing(RunDescription.of(job))
    if differ:
        hint = (
            "it holds solves of another NLP formulation, made by another version of quadgym: "
            "run the sweep again with this one or leave out --reference"
            if "formulation" in differ
            else "give the settings of its sweep (--mesh, --mesh-tolerance, --threshold, "
            "--c1d) or leave out --reference"
        )
        raise ValueError(
            f"reference {source.root} was solved with another {', '.join(differ)} than this "
            f"comparison (see its run.json): {hint}"
        )
    seeds = set(seeds)
    target = ResultStore(job.store)
    pairs = [(source, target)]
    if spec.get("polish_intervals") == polish_intervals:
        pairs.append((source.polished, target.polished))
    for src, dst in pairs:
        for seed in sorted((src.completed() & seeds) - dst.completed()):
            _copy(src, dst, seed)
    return len(source.completed() & seeds)
