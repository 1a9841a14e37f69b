"""The worker pool: NLPs built once in the parent and inherited by forked workers."""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, replace

import pytest

from quadgym.optim.multistart import pool_map
from quadgym.optim.solve import CONTINUATIONS, SolverSettings
from quadgym.optim.transcription import NLPStructure, build_nlp

TINY = NLPStructure(2, 2, "penalty", False)


@dataclass(frozen=True)
class BuildProbe:
    """A task that reports whether its NLP was already built when the worker got it."""

    structure: NLPStructure

    def structures(self) -> tuple[NLPStructure, ...]:
        return (self.structure,)


def was_built(task: BuildProbe) -> tuple[int, bool]:
    before = build_nlp.cache_info()
    build_nlp(task.structure)
    return os.getpid(), build_nlp.cache_info().hits > before.hits


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="workers fork on Linux only")
def test_forked_workers_inherit_the_nlps_their_tasks_name():
    build_nlp.cache_clear()
    results: list[tuple[int, bool]] = []
    pool_map(was_built, [BuildProbe(TINY)] * 4, jobs=2, on_result=results.append)
    assert len(results) == 4
    assert all(pid != os.getpid() for pid, _ in results)  # solved in workers
    assert all(hit for _, hit in results)  # and each found the NLP built


def test_one_job_runs_in_this_process():
    results: list[tuple[int, bool]] = []
    pool_map(was_built, [BuildProbe(TINY)], jobs=2, on_result=results.append)
    assert [pid for pid, _ in results] == [os.getpid()]


@pytest.mark.parametrize(("name", "count"), [("fine", 2), ("coarse", 4)])
def test_settings_name_every_structure_a_solve_builds(name, count):
    settings = SolverSettings(stages=CONTINUATIONS[name])
    structures = settings.structures()
    stages = [stage.structure(settings.degree) for stage in settings.stages]
    assert set(stages) <= set(structures)
    assert len(set(structures)) == len(structures)
    # the relaxed stages start from the unrelaxed structure of stage 1
    first = NLPStructure(settings.stages[0].intervals, settings.degree, "penalty", False)
    assert first in structures
    warm = settings.warm()
    assert warm.structures()[0] == replace(first, intervals=warm.stages[0].intervals)
    # and only they: the later relaxed stages start from relaxed strides
    assert not any(s.intervals > first.intervals and not s.relaxed for s in structures)
    assert len(structures) == count
    assert settings.refine_structure(48) == NLPStructure(48, settings.degree, "penalty", True)
