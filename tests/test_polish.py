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
