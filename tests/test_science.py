"""Slow scientific checks against the paper (run with ``python -m pytest -m slow``).

Each runs real multistarts or fine meshes and takes minutes on 2 cores; docs/results.md,
"Against the paper", has the figures of 50-guess runs at the same conditions.
"""

import os

import numpy as np
import pytest

from quadgym import preset
from quadgym.optim.guess import random_guess
from quadgym.optim.job import Job
from quadgym.optim.multistart import multistart, write_summary
from quadgym.optim.polish import POLISH_INTERVALS, polish
from quadgym.optim.solve import refine, solve_stride
from quadgym.optim.store import ResultStore
from quadgym.optim.transcription import Bounds
from quadgym.optim.validate import validate

pytestmark = pytest.mark.slow
JOBS = os.cpu_count() or 1


def _first_valid_solve(morphology, condition, seeds=range(8)):
    """The default solve of the first of ``seeds`` whose guess ends valid (fails the test if
    none does)."""
    for seed in seeds:
        guess = random_guess(
            np.random.default_rng(seed),
            condition.stride_length,
            (morphology.hind_leg_length, morphology.fore_leg_length),
            Bounds(),
        )
        solution = solve_stride(morphology, condition, guess)
        if validate(solution, morphology, condition).valid:
            return solution
    pytest.fail(f"none of seeds {list(seeds)} ended valid")


@pytest.mark.parametrize("name", ["dalmatian", "labrador"])
def test_refining_the_mesh_changes_cost_by_less_than_one_percent(name):
    # The multistart's 24-interval optimum is within about 2 % of the fine-mesh cost; the
    # optimum polished as by default (96 error-driven intervals, from the carried multipliers)
    # moves by less than 1 % on a further refinement to 144.
    p = preset(name)
    m, c = p.morphology, p.condition()
    coarse = _first_valid_solve(m, c)
    polished = refine(
        coarse.stride, m, c, POLISH_INTERVALS, mesh="error", multipliers=coarse.multipliers
    )
    finer = refine(
        polished.stride,
        m,
        c,
        3 * POLISH_INTERVALS // 2,
        mesh="error",
        multipliers=polished.multipliers,
    )
    figures = [validate(s, m, c) for s in (coarse, polished, finer)]
    assert all(f.valid for f in figures), [f.reasons for f in figures]
    j24, j96, j144 = (f.cost.total for f in figures)
    assert abs(j96 / j24 - 1) < 0.03
    assert abs(j144 / j96 - 1) < 0.01


def fifty_guesses(name, store):
    """Summary of a 50-guess multistart at the preset's condition, its best 5 polished."""
    p = preset(name)
    job = Job(p.morphology, p.condition(), seed=0, store=str(store))
    multistart(job, guesses=50, jobs=JOBS, progress=False)
    polish(job, top=5, jobs=JOBS)
    return write_summary(ResultStore(store))


def test_dalmatian_optimum_is_a_singlefoot_walk(tmp_path):
    summary = fifty_guesses("dalmatian", tmp_path)
    best = summary.best
    # Some guesses end invalid, most for loading a limb through both footholds at once
    # (docs/results.md, "Against the paper").
    assert summary.valid_guesses >= 20
    assert best.gait == "singlefoot"
    assert 0.18 <= best.pair_lag <= 0.32
    assert all(0.55 <= df <= 0.72 for df in best.duty_factor.values())
    assert best.grf_humps["fore"] == 2


def test_labrador_optimum_is_a_single_hump_trot(tmp_path):
    summary = fifty_guesses("labrador", tmp_path)
    best = summary.best
    assert summary.valid_guesses >= 35
    assert best.mechanics == "run"
    assert best.grf_humps == {"fore": 1, "hind": 1}
    # The trots among the Labrador's optima have pair lags from 0.44 to 0.55 (docs/results.md,
    # "Against the paper"), near the edges of the trot class (7/16, 9/16].
    assert best.gait == "trot"
