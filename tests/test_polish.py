"""Which solves polishing re-solves."""

from optim.polish import polishable


def _record(valid, reasons):
    return {"valid": valid, "validity": {"reasons": reasons}}


def test_valid_solves_and_those_failing_only_the_mesh_error_are_polished():
    assert polishable(_record(True, []))
    assert polishable(_record(False, ["mesh_error 2.56e-03 > 1e-03"]))
    assert not polishable(_record(False, ["solver: Maximum_Iterations_Exceeded"]))
    assert not polishable(
        _record(False, ["mesh_error 6.18e-01 > 1e-03", "constraint 9.20e+00 > 1e-05"])
    )


def test_a_re_solve_failing_only_the_mesh_error_is_refined_on_twice_the_intervals(monkeypatch):
    import optim.polish as polish
    from optim.job import Job
    from quadgym import preset

    p = preset("dalmatian")
    job = Job(p.morphology, p.condition(), seed=3, store="unused")
    meshes = []
    records = {3: {"nlp": {"intervals": 24}, "cost_of_transport": 0.2}}
    monkeypatch.setattr(polish, "load_stride", lambda path: "stride")
    monkeypatch.setattr(polish.ResultStore, "records_by_seed", lambda self: records)
    monkeypatch.setattr(polish, "refine", lambda stride, m, c, n, s: meshes.append(n) or n)
    monkeypatch.setattr(polish, "_fails_only_mesh_error", lambda job, solution: solution < 96)
    monkeypatch.setattr(polish, "store_solution", lambda job, store, solution, t, x: solution)
    assert polish.run_polish(polish.PolishJob(job, 48)) == 96
    assert meshes == [48, 96]
    meshes.clear()
    assert polish.run_polish(polish.PolishJob(job, 48, max_intervals=48)) == 48
    assert meshes == [48]
