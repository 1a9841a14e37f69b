"""A converged solve that fails the discretisation-error check alone is refined, not discarded."""

import numpy as np
import pytest

from quadgym import preset
from quadgym.optim.guess import random_guess
from quadgym.optim.job import Job, refined_intervals, run_job
from quadgym.optim.solve import SolverSettings, solve_stride
from quadgym.optim.transcription import Bounds
from quadgym.optim.validate import Tolerances, validate

PRESET = preset("dalmatian")
MORPH, COND = PRESET.morphology, PRESET.condition()
SMALL = SolverSettings().with_mesh((6, 6, 8, 16))
#: Tighter than the 16-interval optimum of seed 0's error (5.1e-4), looser than a refined one's.
TIGHT = Tolerances(mesh_error=2.5e-4)


def test_refined_intervals_follow_the_error_order():
    # error 16x the tolerance, degree 3: h must shrink by 16^(1/4) = 2, times the 1.25 margin
    assert refined_intervals(16, 16e-4, 1e-4, 3) == 40
    assert refined_intervals(16, 1.0001e-4, 1e-4, 3) == 21  # 1.25 x 16 rounded up
    assert refined_intervals(4, 0.5e-4, 1e-4, 3) == 5  # never fewer than N + 1


@pytest.fixture(scope="module")
def coarse():
    guess = random_guess(
        np.random.default_rng(0),
        COND.stride_length,
        (MORPH.hind_leg_length, MORPH.fore_leg_length),
        Bounds(),
    )
    return solve_stride(MORPH, COND, guess, SMALL)


def test_a_solve_failing_only_the_mesh_error_is_refined_and_judged_there(coarse, tmp_path):
    before = validate(coarse, MORPH, COND, TIGHT)
    assert before.solver_success and len(before.reasons) == 1
    assert before.reasons[0].startswith("mesh_error")  # the precondition: this fault alone
    job = Job(MORPH, COND, seed=0, store=str(tmp_path), settings=SMALL, tolerances=TIGHT)
    record = run_job(job)
    assert record.mesh_intervals > 16
    assert record.validity.mesh_error < before.mesh_error
    assert record.valid, record.validity.reasons
    # the refinement's solve follows the continuation's stages in the record
    assert [s.stage for s in record.stages][:4] == [1, 2, 3, 4] and len(record.stages) > 4
    assert abs(record.cost_of_transport - before.cost.total) < 0.02 * before.cost.total


def test_a_valid_solve_is_not_refined(tmp_path):
    job = Job(MORPH, COND, seed=0, store=str(tmp_path), settings=SMALL)
    record = run_job(job)
    assert record.valid and record.mesh_intervals == 16 and len(record.stages) == 4
