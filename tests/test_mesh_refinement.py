"""A converged solve that fails discretisation checks alone is refined, not discarded."""

import pytest
from seeded_guesses import seeded_guess

from quadgym import preset
from quadgym.optim.job import Job, discretisation_excess, refined_intervals, run_job
from quadgym.optim.solve import SolverSettings, solve_stride
from quadgym.optim.validate import Tolerances, validate

PRESET = preset("dalmatian")
MORPH, COND = PRESET.morphology, PRESET.condition()
SMALL = SolverSettings().with_mesh((6, 6, 8, 16))
#: Tighter than the 16-interval optimum of seed 0's error (5.8e-4), looser than a refined one's.
TIGHT = Tolerances(mesh_error=2.5e-4)


def test_refined_intervals_follow_the_error_order():
    # error 16x the tolerance, degree 3: h must shrink by 16^(1/4) = 2, times the 1.25 margin
    assert refined_intervals(16, 16.0, 3) == 40
    assert refined_intervals(16, 1.0001, 3) == 21  # 1.25 x 16 rounded up
    assert refined_intervals(4, 0.5, 3) == 5  # never fewer than N + 1


def test_the_excess_is_the_worst_discretisation_check(coarse):
    validity = validate(coarse, MORPH, COND)
    tolerances = Tolerances(mesh_error=1e-4, cost_gap=1e-4)
    excess = discretisation_excess(validity, tolerances)
    assert excess == max(validity.mesh_error, validity.cost_gap) / 1e-4
    assert discretisation_excess(validity, Tolerances()) < 1  # a valid solve has none


@pytest.fixture(scope="module")
def coarse():
    return solve_stride(MORPH, COND, seeded_guess(MORPH, COND, 0), SMALL)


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


def test_a_solve_failing_only_the_cost_gap_is_refined_and_judged_there(tmp_path):
    # seed 2's 16-interval optimum: its NLP quadrature of J_tot lies 8.4e-4 from its dense
    # recomputation, the refined optimum's 1.4e-4 from its own (the gap need not fall with
    # every refinement: it depends on where the contacts end between mesh points)
    loose_gap = Tolerances(cost_gap=6.5e-4)
    before = validate(
        solve_stride(MORPH, COND, seeded_guess(MORPH, COND, 2), SMALL), MORPH, COND, loose_gap
    )
    assert before.solver_success and [r.split()[0] for r in before.reasons] == ["cost_gap"]
    job = Job(MORPH, COND, seed=2, store=str(tmp_path), settings=SMALL, tolerances=loose_gap)
    record = run_job(job)
    assert record.mesh_intervals > 16 and len(record.stages) > 4
    assert record.valid, record.validity.reasons
    assert record.validity.cost_gap < 6.5e-4
    assert abs(record.cost_of_transport - before.cost.total) < 0.02 * before.cost.total


def test_a_solve_failing_another_check_is_not_refined(coarse, tmp_path):
    exact = Tolerances(constraint=1e-300)  # a fault of the solve, not of the mesh
    assert "constraint" in [r.split()[0] for r in validate(coarse, MORPH, COND, exact).reasons]
    job = Job(MORPH, COND, seed=0, store=str(tmp_path), settings=SMALL, tolerances=exact)
    record = run_job(job)
    assert not record.valid and record.mesh_intervals == 16 and len(record.stages) == 4


def test_a_valid_solve_is_not_refined(tmp_path):
    job = Job(MORPH, COND, seed=0, store=str(tmp_path), settings=SMALL)
    record = run_job(job)
    assert record.valid and record.mesh_intervals == 16 and len(record.stages) == 4
