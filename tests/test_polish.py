"""Which solves polishing re-solves."""

from solve_records import solve_record

from quadgym.optim.polish import polishable


def _record(valid, reasons):
    return solve_record(0, 0.2, valid=valid, reasons=reasons)


def test_valid_solves_and_those_failing_only_the_mesh_error_are_polished():
    assert polishable(_record(True, []))
    assert polishable(_record(False, ["mesh_error 2.56e-03 > 1e-03"]))
    assert not polishable(_record(False, ["solver: Maximum_Iterations_Exceeded"]))
    assert not polishable(
        _record(False, ["mesh_error 6.18e-01 > 1e-03", "constraint 9.20e+00 > 1e-05"])
    )


def test_a_re_solve_failing_only_the_mesh_error_is_refined_on_twice_the_intervals(monkeypatch):
    import quadgym.optim.polish as polish
    from quadgym import preset
    from quadgym.optim.job import Job

    p = preset("dalmatian")
    job = Job(p.morphology, p.condition(), seed=3, store="unused")
    meshes = []
    records = {3: solve_record(3, 0.2)}
    monkeypatch.setattr(polish, "load_stride", lambda path: "stride")
    monkeypatch.setattr(polish, "load_multipliers", lambda path: "multipliers")
    monkeypatch.setattr(polish.ResultStore, "records_by_seed", lambda self: records)

    def refine(stride, m, c, n, settings, mesh, multipliers):
        assert (stride, mesh, multipliers) == ("stride", "error", "multipliers")
        return meshes.append(n) or n

    monkeypatch.setattr(polish, "refine", refine)
    monkeypatch.setattr(polish, "_fails_only_mesh_error", lambda job, solution: solution < 96)
    monkeypatch.setattr(
        polish, "store_solution", lambda job, store, solution, start, refined_from: solution
    )
    assert polish.run_polish(polish.PolishJob(job, 48)) == 96
    assert meshes == [48, 96]
    meshes.clear()
    assert polish.run_polish(polish.PolishJob(job, 48, max_intervals=48)) == 48
    assert meshes == [48]


def test_an_error_driven_re_solve_puts_intervals_where_the_error_is():
    """Refining the stored Dalmatian optimum onto 24 error-driven intervals: finer where its
    own discretisation error is large, the same gait and J_tot within 1 %."""
    from pathlib import Path

    import numpy as np

    from quadgym import Condition, Morphology
    from quadgym.optim.discretisation_error import discretisation_errors
    from quadgym.optim.solution_file import load_stride, read_metadata
    from quadgym.optim.solve import PAPER_STAGES, parameter_vector, refine
    from quadgym.optim.transcription import NLPStructure
    from quadgym.optim.validate import validate

    path = Path(__file__).parent / "data" / "dalmatian_singlefoot.npz"
    meta = read_metadata(path)
    m, c = Morphology(**meta["morphology"]), Condition(**meta["condition"])
    stride = load_stride(path)
    errors = discretisation_errors(
        stride,
        NLPStructure(len(stride.widths)),
        parameter_vector(m, c, PAPER_STAGES[-1], stride.widths),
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
    assert abs(validity.cost.total / meta["cost_of_transport"] - 1) < 0.01
