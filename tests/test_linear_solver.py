"""IPOPT's linear solvers: QDLDL through the PARDISO interface, checked against numpy on hand-made
KKT systems, on a textbook NLP with an indefinite Hessian, and on a stride solve."""

import argparse
import ctypes
import ctypes.util
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
from numpy.ctypeslib import ndpointer
from seeded_guesses import seeded_guess

from quadgym.app import arguments
from quadgym.morphology import preset
from quadgym.optim import solve
from quadgym.optim.linear_solver import (
    DEFAULT_LINEAR_SOLVER,
    LINEAR_SOLVERS,
    ipopt_options,
    qdldl_library,
)
from quadgym.optim.solve import SolverSettings, refine, solve_stride
from quadgym.optim.validate import Tolerances, validate

_INT = ndpointer(np.int32, flags="C")
_FLOAT = ndpointer(np.float64, flags="C")


class Pardiso:
    """The library's pardiso-project entry points, called as IPOPT calls them."""

    def __init__(self):
        self.lib = ctypes.CDLL(qdldl_library())
        int_p, handle = ctypes.POINTER(ctypes.c_int), ctypes.POINTER(ctypes.c_void_p)
        self.lib.pardisoinit.argtypes = [handle, int_p, int_p, _INT, _FLOAT, int_p]
        self.lib.pardiso.argtypes = [
            handle, *[ctypes.POINTER(ctypes.c_int)] * 4, ctypes.POINTER(ctypes.c_int),
            _FLOAT, _INT, _INT, ctypes.c_void_p, ctypes.POINTER(ctypes.c_int), _INT,
            ctypes.POINTER(ctypes.c_int), _FLOAT, _FLOAT, ctypes.POINTER(ctypes.c_int), _FLOAT,
        ]  # fmt: skip
        self.pt = (ctypes.c_void_p * 64)()
        self.iparm = np.zeros(64, np.int32)
        self.dparm = np.zeros(64)
        error = ctypes.c_int(1)
        self.lib.pardisoinit(
            self.pt, ctypes.byref(ctypes.c_int(-2)), ctypes.byref(ctypes.c_int(0)),
            self.iparm, self.dparm, ctypes.byref(error),
        )  # fmt: skip
        assert error.value == 0

    def __call__(self, phase: int, matrix, b=None) -> tuple[int, np.ndarray]:
        """Run ``phase`` on ``matrix`` (upper triangle, scipy-like CSR made here); error, x."""
        n = matrix.shape[0]
        rows, cols = np.nonzero(np.triu(matrix) != 0)
        ia = np.searchsorted(rows, np.arange(n + 1)).astype(np.int32) + 1
        ja = (cols + 1).astype(np.int32)
        a = np.ascontiguousarray(matrix[rows, cols], dtype=float)
        b = np.zeros(n) if b is None else np.array(b, dtype=float)
        x = np.zeros(n)
        error, one = ctypes.c_int(0), ctypes.c_int(1)
        self.lib.pardiso(
            self.pt, ctypes.byref(one), ctypes.byref(one), ctypes.byref(ctypes.c_int(-2)),
            ctypes.byref(ctypes.c_int(phase)), ctypes.byref(ctypes.c_int(n)), a, ia, ja, None,
            ctypes.byref(one), self.iparm, ctypes.byref(ctypes.c_int(0)), b, x,
            ctypes.byref(error), self.dparm,
        )  # fmt: skip
        return error.value, b

    def release(self):
        self(-1, np.eye(1))


def kkt(rng, primal: int, constraints: int) -> np.ndarray:
    """[H, J^T; J, -1e-8 I], H sparse, symmetric and indefinite, J sparse of full row rank."""
    h = np.diag(rng.uniform(-1, 3, primal))
    for _ in range(primal):
        i, j = rng.integers(primal, size=2)
        h[i, j] = h[j, i] = rng.normal()
    jac = np.zeros((constraints, primal))
    jac[np.arange(constraints), rng.permutation(primal)[:constraints]] = rng.uniform(1, 2)
    jac[rng.integers(constraints, size=primal), np.arange(primal)] += rng.normal(size=primal)
    return np.block([[h, jac.T], [jac, -1e-8 * np.eye(constraints)]])


@pytest.mark.parametrize("seed", range(4))
def test_solves_and_inertia_equal_numpys_on_kkt_systems(seed):
    rng = np.random.default_rng(seed)
    matrix = kkt(rng, 30, 12)
    b = rng.normal(size=matrix.shape[0])
    pardiso = Pardiso()
    error, x = pardiso(13, matrix, b)  # analyse, factorise, solve
    pardiso.release()
    assert error == 0
    np.testing.assert_allclose(x, np.linalg.solve(matrix, b), rtol=1e-8, atol=1e-10)
    eigenvalues = np.linalg.eigvalsh(matrix)
    assert (pardiso.iparm[21], pardiso.iparm[22]) == (
        np.sum(eigenvalues > 0),
        np.sum(eigenvalues < 0),
    )


def test_refactorising_new_values_of_one_structure_solves_each():
    rng = np.random.default_rng(7)
    matrix = kkt(rng, 20, 8)
    pardiso = Pardiso()
    assert pardiso(11, matrix)[0] == 0  # analyse once
    for scale in (1.0, 3.0):
        changed = matrix + scale * np.diag(np.r_[np.ones(20), np.zeros(8)])
        b = rng.normal(size=28)
        assert pardiso(22, changed)[0] == 0
        error, x = pardiso(33, changed, b)
        assert error == 0
        np.testing.assert_allclose(changed @ x, b, atol=1e-9)
    pardiso.release()


def test_the_refinement_steps_taken_are_reported():
    pardiso = Pardiso()
    # the regularisation (1e-9) is below 1e-14 of these pivots: the first solve is exact enough
    error, x = pardiso(13, np.diag([1e6, 2e6]), [1e6, 2e6])
    assert error == 0 and pardiso.iparm[6] == 0
    np.testing.assert_allclose(x, [1.0, 1.0], rtol=1e-14)
    # on a KKT system with a -1e-8 block it is not, and one step of refinement follows
    matrix = kkt(np.random.default_rng(3), 20, 8)
    error, x = pardiso(13, matrix, np.ones(28))
    assert error == 0 and pardiso.iparm[6] == 1
    pardiso.release()


def test_singular_matrices_are_reported_for_ipopt_to_perturb():
    pardiso = Pardiso()
    assert pardiso(12, np.array([[np.nan, 1.0], [1.0, 2.0]]))[0] == -4  # a non-finite pivot
    assert pardiso(12, np.array([[0.0, 1.0], [1.0, 0.0]]))[0] == -7  # no diagonal at all
    pardiso.release()


def test_binding_a_library_without_qdldl_is_refused():
    from quadgym.optim import _qdldl_pardiso

    qdldl_library()  # bound to the qdldl package
    with pytest.raises(ImportError, match="lacks QDLDL_etree"):
        _qdldl_pardiso.bind(ctypes.util.find_library("m"))
    assert _qdldl_pardiso.bound()  # an earlier binding survives a refused one


def test_ipopt_options_name_qdldl_through_pardiso():
    options = ipopt_options({"linear_solver": "qdldl", "tol": 1e-8})
    assert options["linear_solver"] == "pardiso" and options["tol"] == 1e-8
    assert options["pardisolib"] == qdldl_library()
    assert ipopt_options({"tol": 1e-8}) == {"tol": 1e-8}
    with pytest.raises(ValueError, match=r"linear_solver must be one of \['mumps', 'qdldl'\]"):
        ipopt_options({"linear_solver": "ma27"})


def test_settings_name_the_linear_solver():
    default = SolverSettings()
    assert DEFAULT_LINEAR_SOLVER == "qdldl"  # the interface is built where the tests run
    assert default.linear_solver == "qdldl" and ("linear_solver", "qdldl") in default.ipopt
    mumps = default.with_linear_solver("mumps")
    assert mumps.linear_solver == "mumps"
    assert not any(key == "linear_solver" for key, _ in mumps.ipopt)  # IPOPT's own default
    assert mumps.with_linear_solver("qdldl") == default
    with pytest.raises(ValueError, match="linear solver must be one of"):
        default.with_linear_solver("spral")
    assert set(LINEAR_SOLVERS) == {"mumps", "qdldl"}


def test_the_default_is_mumps_where_the_qdldl_interface_is_not_built(monkeypatch):
    import importlib
    import importlib.util

    from quadgym.optim import linear_solver

    find_spec = importlib.util.find_spec
    missing = "quadgym.optim._qdldl_pardiso"
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: None if name == missing else find_spec(name, *a),
    )
    try:
        assert importlib.reload(linear_solver).DEFAULT_LINEAR_SOLVER == "mumps"
    finally:
        monkeypatch.undo()
        assert importlib.reload(linear_solver).DEFAULT_LINEAR_SOLVER == "qdldl"


def test_the_command_line_flag_chooses_the_linear_solver():
    parser = argparse.ArgumentParser()
    arguments.solver_arguments(parser)
    chosen = arguments.solver_options(parser.parse_args(["--linear-solver", "qdldl"]))
    assert chosen["settings"].linear_solver == "qdldl"
    assert arguments.solver_options(parser.parse_args([]))["settings"] == SolverSettings()


def hs071(linear_solver: str) -> tuple[np.ndarray, float]:
    """Hock & Schittkowski problem 71 (IPOPT's own example: its Hessian is indefinite)."""
    x = ca.MX.sym("x", 4)
    nlp = {
        "x": x,
        "f": x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2],
        "g": ca.vertcat(x[0] * x[1] * x[2] * x[3], ca.sumsqr(x)),
    }
    options = ipopt_options({"linear_solver": linear_solver, "print_level": 0, "sb": "yes"})
    solver = ca.nlpsol("hs071", "ipopt", nlp, {"ipopt": options, "print_time": False})
    result = solver(x0=[1, 5, 5, 1], lbx=1, ubx=5, lbg=[25, 40], ubg=[ca.inf, 40])
    assert solver.stats()["success"]
    return np.array(result["x"]).ravel(), float(result["f"])


def test_hs071_reaches_its_published_optimum_with_either_solver():
    for name in LINEAR_SOLVERS:
        x, f = hs071(name)
        np.testing.assert_allclose(x, [1.0, 4.7429994, 3.8211503, 1.3794082], atol=1e-6)
        assert f == pytest.approx(17.0140173, abs=1e-6)


def test_a_mumps_optimum_is_an_optimum_for_qdldl_too():
    """A Labrador stride solved with MUMPS, re-solved with QDLDL on the same mesh from its
    optimum and multipliers, stays there: the same J_tot and stride. (From a random guess the
    two reach optima that may differ, as any change of rounding moves which basin a guess
    reaches.)"""
    p = preset("labrador")
    m, c = p.morphology, p.condition()
    small = SolverSettings().with_mesh((6, 6, 8, 14))
    mumps = solve_stride(m, c, seeded_guess(m, c, 2), small.with_linear_solver("mumps"))
    assert all(r.success for r in mumps.reports)
    qdldl = refine(mumps.stride, m, c, 14, small, "uniform", mumps.multipliers)
    assert [(r.linear_solver, r.success) for r in qdldl.reports] == [("qdldl", True)]
    loose = replace(Tolerances(), mesh_error=1e-2)
    costs = [validate(s, m, c, loose).cost.total for s in (mumps, qdldl)]
    assert costs[1] == pytest.approx(costs[0], rel=1e-5)
    np.testing.assert_allclose(qdldl.stride.states, mumps.stride.states, atol=1e-4)


def test_a_stage_failing_with_qdldl_is_solved_again_with_mumps(monkeypatch):
    """The first QDLDL solve of stage 2 is made to fail: MUMPS solves it again from the same
    start, both calls are reported, and the later stages go on with QDLDL."""
    real, starts = solve._solve_on_mesh, []

    def failing_once(index, stage, stride, *args, **kwargs):
        iterate, report = real(index, stage, stride, *args, **kwargs)
        starts.append(stride)
        if index == 2 and report.linear_solver == "qdldl" and len(starts) == 2:
            report = replace(report, success=False, status="Restoration_Failed")
        return iterate, report

    monkeypatch.setattr(solve, "_solve_on_mesh", failing_once)
    p = preset("labrador")
    m, c = p.morphology, p.condition()
    settings = SolverSettings().with_mesh((6, 6, 8, 14)).with_linear_solver("qdldl")
    solution = solve_stride(m, c, seeded_guess(m, c, 2), settings)
    called = [(r.stage, r.linear_solver, r.success) for r in solution.reports]
    assert called[:3] == [(1, "qdldl", True), (2, "qdldl", False), (2, "mumps", True)]
    assert all(name == "qdldl" for _, name, _ in called[3:]) and solution.success
    assert starts[2] is starts[1]  # the same start


def test_a_stage_that_does_not_retry_ends_the_run_at_its_qdldl_failure():
    """Stage 1 given ``retry_with_mumps=False`` and one iteration fails with QDLDL: the run
    stops there with that one report, where the retrying stage makes a second, MUMPS call."""
    p = preset("labrador")
    m, c = p.morphology, p.condition()
    settings = SolverSettings().with_mesh((6, 6, 8, 14)).with_linear_solver("qdldl")
    calls = {}
    for retry in (True, False):
        first = replace(settings.stages[0], max_iter=1, retry_with_mumps=retry)
        tried = replace(settings, stages=(first, *settings.stages[1:]))
        solution = solve_stride(m, c, seeded_guess(m, c, 2), tried)
        calls[retry] = [(r.stage, r.linear_solver, r.success) for r in solution.reports]
        assert not solution.success
    assert calls == {True: [(1, "qdldl", False), (1, "mumps", False)], False: [(1, "qdldl", False)]}
