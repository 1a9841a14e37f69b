"""Which solves polishing re-solves, on which mesh, and how it tightens the relaxation."""

import shutil
from dataclasses import replace
from pathlib import Path

import pytest
from solve_records import solve_record

from quadgym import Condition, Morphology
from quadgym.optim.job import Job
from quadgym.optim.polish import (
    curable,
    needs_polishing,
    polish_seeds,
    polishable,
    top_polishable,
)
from quadgym.optim.record import SolveRecord
from quadgym.optim.solution_file import read_metadata
from quadgym.optim.solve import tighten
from quadgym.optim.store import ResultStore

DATA = Path(__file__).parent / "data"


def _record(valid, reasons):
    return solve_record(0, 0.2, valid=valid, reasons=reasons)


def test_valid_solves_and_those_failing_only_the_mesh_error_are_polished():
    assert polishable(_record(True, []))
    assert polishable(_record(False, ["mesh_error 2.56e-03 > 1e-03"]))
    assert not polishable(_record(False, ["solver: Maximum_Iterations_Exceeded"]))
    assert not polishable(
        _record(False, ["mesh_error 6.18e-01 > 1e-03", "constraint 9.20e+00 > 1e-05"])
    )


def test_solves_failing_only_what_a_re_solve_cures_are_polished_below_every_polishable_one():
    reach = ["reach 1.25e-03 > 1e-03"]
    assert curable(_record(False, [*reach, "pq 1.3e-03 > 1e-03", "mesh_error 2e-03 > 1e-03"]))
    assert not curable(_record(False, [*reach, "solver: Maximum_Iterations_Exceeded"]))
    assert not curable(_record(False, ["reach 1.55e-01 > 1e-03", "ventral 1.78e-01 > 1e-03"]))
    assert curable(_record(False, ["reach 1.00e-02 > 1e-03"]))  # CURABLE_EXCESS x the tolerance
    records = [
        solve_record(0, 0.50),
        solve_record(1, 0.52, valid=False, reasons=["mesh_error 2e-03 > 1e-03"]),
        solve_record(2, 0.47, valid=False, reasons=reach),
        solve_record(3, 0.49, valid=False, reasons=["order 3e-03 > 1e-03"]),
        solve_record(4, 0.51, valid=False, reasons=reach),  # above seed 0: not taken
        solve_record(5, 0.40, valid=False, reasons=["constraint 1e-02 > 1e-05"]),
        solve_record(6, 0.48, valid=False, reasons=["ventral 2e-03 > 1e-03"]),
        solve_record(7, 0.30, valid=False, reasons=["reach 1.5e-01 > 1e-03"]),  # far past it
    ]
    assert top_polishable(records, 2) == [2, 6, 0, 1]  # never in place of seeds 0 and 1
    assert top_polishable(records, 1) == [2, 0]
    assert top_polishable(records, 0) == []
    assert top_polishable(records[2:], 2) == [2, 6]  # no polishable one: the cheapest curable


def test_a_re_solve_failing_only_the_mesh_error_is_refined_on_twice_the_intervals(monkeypatch):
    import quadgym.optim.polish as polish
    from quadgym import preset

    p = preset("dalmatian")
    job = Job(p.morphology, p.condition(), seed=3, store="unused")
    meshes = []
    records = {3: solve_record(3, 0.2)}
    monkeypatch.setattr(polish, "load_stride", lambda path: "stride")
    monkeypatch.setattr(polish, "load_multipliers", lambda path: "multipliers")
    monkeypatch.setattr(
        polish.ResultStore,
        "records_by_seed",
        lambda self: records if self.solves.name == "solves" else {},
    )

    def refine(stride, m, c, n, settings, mesh, multipliers):
        assert (stride, mesh, multipliers) == ("stride", "error", "multipliers")
        return meshes.append(n) or n

    monkeypatch.setattr(polish, "refine", refine)
    monkeypatch.setattr(polish, "_failed_checks", lambda job, n: ("mesh_error",) * (n < 96))
    monkeypatch.setattr(polish, "store_solution", lambda job, store, solution, *a, **k: solution)
    assert polish.run_polish(polish.PolishJob(job, 48)) == 96
    assert meshes == [48, 96]
    meshes.clear()
    assert polish.run_polish(polish.PolishJob(job, 48, max_intervals=48)) == 48
    assert meshes == [48]


def test_an_error_driven_re_solve_puts_intervals_where_the_error_is():
    """Refining the stored Dalmatian optimum onto 24 error-driven intervals: finer where its
    own discretisation error is large, the same gait (footfalls within 0.03 l_B of its), J_tot
    within 2 % (measured: 1.4 % above the 48-interval optimum, from the stride alone on this
    coarse mesh; within 1 % before the hand-over term of deviation 13)."""
    import numpy as np

    from quadgym.optim.discretisation_error import discretisation_errors
    from quadgym.optim.solution_file import load_stride
    from quadgym.optim.solve import FINE_STAGES, parameter_vector, refine
    from quadgym.optim.transcription import NLPStructure
    from quadgym.optim.validate import validate

    path = DATA / "dalmatian_singlefoot.npz"
    meta = read_metadata(path)
    m, c = Morphology(**meta["morphology"]), Condition(**meta["condition"])
    stride = load_stride(path)
    errors = discretisation_errors(
        stride,
        NLPStructure(len(stride.widths)),
        parameter_vector(m, c, FINE_STAGES[-1], stride.widths),
    )
    solution = refine(stride, m, c, 24, mesh="error")
    widths = solution.stride.widths
    assert abs(widths.sum() - 1) < 1e-12
    assert widths.max() > 2 * widths.min()
    # The interval holding the largest coarse error is narrower than the mean.
    worst = stride.interval_starts[np.argmax(errors)] + stride.widths[np.argmax(errors)] / 2
    k = np.searchsorted(solution.stride.interval_starts, worst) - 1
    assert widths[k] < 1 / 24
    validity = validate(solution, m, c)
    assert validity.valid, validity.reasons
    assert abs(validity.cost.total / meta["cost_of_transport"] - 1) < 0.02
    np.testing.assert_allclose(solution.stride.footfalls, stride.footfalls, atol=0.03)


def _refined(reasons, scale=1.0, valid=False):
    record = solve_record(0, 0.2, valid=valid, reasons=reasons, polished_from=0.21)
    return replace(record, relaxation_scale=scale)


def test_a_re_solve_failing_only_relaxed_checks_is_polished_again_until_tightened_most():
    assert needs_polishing(None)
    assert not needs_polishing(_refined([], valid=True))
    assert needs_polishing(_refined(["reach 1.15e-03 > 1e-03"]))
    assert needs_polishing(_refined(["reach 1.2e-03 > 1e-03", "ventral 2e-03 > 1e-03"], 4.0))
    assert not needs_polishing(_refined(["reach 1.15e-03 > 1e-03"], 8.0))
    assert not needs_polishing(_refined(["reach 1.15e-03 > 1e-03"]), tightening=())
    # Eq 21 (p q) is cured by a tighter complementarity tolerance, with or without c_3 raised.
    assert needs_polishing(_refined(["reach 1.29e-03 > 1e-03", "pq 1.79e-03 > 1e-03"]))
    assert needs_polishing(_refined(["pq 1.30e-03 > 1e-03"]))
    assert not needs_polishing(_refined(["pq 1.30e-03 > 1e-03"], 8.0))
    assert not needs_polishing(_refined(["mesh_error 2.56e-03 > 1e-03"]))
    assert not needs_polishing(_refined(["overlap 2.1e-02 > 1e-02", "reach 1.2e-03 > 1e-03"]))


def test_polishing_tightens_a_re_solve_that_fails_only_eq_7(tmp_path):
    """The polished Malinois trot at U'_H = 2.8, stored before polishing tightened the
    relaxation: it fails Eq 7 by 1.15e-3 at the paper's c_3. Polishing its seed again re-solves
    it with c_3 x 2 from its stored multipliers: valid, the Eq 7 product and the overlength
    (from the dense trajectory, not the NLP) lower, J_tot up by less than 2 %, its origin and
    earlier stages kept; then the seed is finished."""
    before, after = _polish_stored(tmp_path, "malinois_trot_2p8.npz")
    assert before.validity.reasons == ("reach 1.15e-03 > 1e-03",)
    assert after.valid, after.validity.reasons
    assert after.relaxation_scale == 2.0
    assert after.validity.reach < 0.7 * before.validity.reach
    assert after.validity.overlength < before.validity.overlength
    assert before.cost_of_transport < after.cost_of_transport < 1.02 * before.cost_of_transport
    assert after.polished_from == before.polished_from
    assert after.stages[: len(before.stages)] == before.stages
    assert len(after.stages) == len(before.stages) + 1
    assert after.seconds > before.seconds
    stored = SolveRecord.read(ResultStore(tmp_path).polished.record_path(before.seed))
    assert stored == after
    assert not needs_polishing(after)


def _polish_stored(tmp_path, name):
    """Store the polished record and stride of ``DATA / name`` in a fresh store under
    ``tmp_path`` and polish its seed again; returns the record before and after."""
    path = DATA / name
    meta = read_metadata(path)
    before = SolveRecord.from_dict(meta)
    polished = ResultStore(tmp_path).polished
    polished.write(before)
    shutil.copy(path, polished.solution_path(before.seed))
    job = Job(Morphology(**meta["morphology"]), Condition(**meta["condition"]), 0, str(tmp_path))
    return before, polish_seeds(job, [before.seed])[before.seed]


def test_polishing_cures_eq_21_with_a_tighter_complementarity_tolerance(tmp_path):
    """A polished Malinois trot at U'_H = 2.8 that IPOPT left with p q = 1.3e-3 (p = 3.9e-4
    where q = 3.37, within IPOPT's default complementarity tolerance): re-solved at the same
    weights with COMPLEMENTARITY_TOLERANCE, Eq 21 holds to 1e-4 and the NLP objective falls
    by less than 1 %;
    Eq 7 then fails just (1.02e-3), so c_3 x 2 follows: valid, J_tot up by less than 2 %, one
    stage per re-solve appended."""
    before, after = _polish_stored(tmp_path, "malinois_trot_2p8_pq.npz")
    assert before.validity.reasons == ("pq 1.30e-03 > 1e-03",)
    assert after.valid, after.validity.reasons
    assert after.validity.pq < 1e-4
    assert after.relaxation_scale == 2.0
    assert len(after.stages) == len(before.stages) + 2
    cured = after.stages[len(before.stages)]  # the re-solve at the paper's weights
    assert 0.99 * before.stages[-1].objective < cured.objective < before.stages[-1].objective
    assert before.cost_of_transport < after.cost_of_transport < 1.02 * before.cost_of_transport


def test_tighten_refuses_a_factor_below_one():
    with pytest.raises(ValueError, match=r"factor must lie in \[1.0, inf\)"):
        tighten(None, None, None, 0.5)
