"""Carrying an optimum's multipliers onto another mesh, and polishing that starts from them."""

from dataclasses import replace

import numpy as np
import pytest

from quadgym.optim.collocated_stride import CollocatedStride
from quadgym.optim.multipliers import Multipliers, carry
from quadgym.optim.transcription import NLPStructure, build_nlp

STRUCTURE = NLPStructure(6, relaxed=True)


def _stride(widths) -> CollocatedStride:
    widths = np.asarray(widths, float) / np.sum(widths)
    n_points = widths.size * 3
    return CollocatedStride(
        widths, 3, np.zeros((16, n_points + 1)), np.zeros((31, n_points)), np.zeros(4)
    )


def _density(t):
    return 2.0 + 0.5 * np.sin(2 * np.pi * t)


def _smooth_multipliers(stride: CollocatedStride, structure: NLPStructure) -> Multipliers:
    """Multipliers that are a smooth density times each Radau point's weight h_k B_j (B_j alone
    for the collocation defects), distinct constants on the stride-wide rows and endpoints."""
    t = stride.control_times
    weights = np.outer(stride.widths, stride.scheme.weights).ravel()
    b = np.tile(stride.scheme.weights, stride.widths.size)
    tr = build_nlp(structure)
    states = np.full((16, t.size + 1), 7.0)
    states[:, 1:-1] = (_density(t) * weights)[:-1]
    controls = np.tile(_density(t) * weights, (structure.n_controls, 1))
    bounds = tr.pack(states, controls, np.arange(4.0))
    constraints = np.zeros(tr.constraint_bounds()[0].size)
    for name, (rows, _, _) in tr.constraint_blocks.items():
        if name in ("periodic", "continuity", "symmetry"):
            constraints[rows] = np.arange(rows.stop - rows.start) + 0.5
        else:
            scale = b if name == "collocation" else weights
            per_row = (rows.stop - rows.start) // t.size
            constraints[rows] = np.tile(_density(t) * scale, (per_row, 1)).ravel(order="F")
    return Multipliers(bounds, constraints)


def test_carrying_onto_the_same_mesh_gives_the_same_multipliers():
    stride = _stride([1, 2, 1, 3, 1, 2])
    rng = np.random.default_rng(0)
    tr = build_nlp(STRUCTURE)
    given = Multipliers(rng.normal(size=tr.nlp["x"].numel()), rng.normal(size=tr.nlp["g"].numel()))
    same = carry(given, stride, STRUCTURE, stride, STRUCTURE)
    np.testing.assert_allclose(same.bounds, given.bounds, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(same.constraints, given.constraints, rtol=1e-13, atol=1e-15)


def test_a_smooth_multiplier_density_is_carried_onto_a_finer_mesh():
    """Hand-made multipliers of a known density on a non-uniform 6-interval mesh, carried onto
    a uniform 10-interval one: the density times the new weights, within the linear
    interpolation's error; stride-wide rows, footfall bounds and endpoint states unchanged."""
    source, target = _stride([1, 2, 1, 3, 1, 2]), _stride(np.ones(10))
    fine = replace(STRUCTURE, intervals=10)
    carried = carry(_smooth_multipliers(source, STRUCTURE), source, STRUCTURE, target, fine)
    expected = _smooth_multipliers(target, fine)
    tr = build_nlp(fine)
    for name, (rows, _, _) in tr.constraint_blocks.items():
        np.testing.assert_allclose(
            carried.constraints[rows], expected.constraints[rows], rtol=0.03, err_msg=name
        )
    states, controls, footfalls = tr.unpack(carried.bounds)
    want_states, want_controls, _ = tr.unpack(expected.bounds)
    np.testing.assert_array_equal(footfalls, np.arange(4.0))
    np.testing.assert_array_equal(states[:, [0, -1]], 7.0)
    # (held constant past the old mesh's last interior point)
    np.testing.assert_allclose(states[:, 1:-1], want_states[:, 1:-1], rtol=0.06)
    np.testing.assert_allclose(controls, want_controls, rtol=0.03)


def test_multipliers_of_another_nlp_are_refused():
    stride = _stride(np.ones(6))
    good = _smooth_multipliers(stride, STRUCTURE)
    with pytest.raises(ValueError, match="relaxed differs"):
        carry(good, stride, STRUCTURE, stride, replace(STRUCTURE, relaxed=False))
    with pytest.raises(ValueError, match="do not belong"):
        carry(
            Multipliers(good.bounds[:-1], good.constraints),
            stride,
            STRUCTURE,
            stride,
            STRUCTURE,
        )


def _small_problem(seed=2):
    """The Dalmatian, a small mesh schedule (8, 8, 8, 12) and one seeded random guess."""
    from quadgym import preset
    from quadgym.optim.guess import random_guess
    from quadgym.optim.solve import SolverSettings

    p = preset("dalmatian")
    m, c = p.morphology, p.condition()
    settings = SolverSettings().with_mesh((8, 8, 8, 12))
    guess = random_guess(
        np.random.default_rng(seed),
        c.stride_length,
        (m.hind_leg_length, m.fore_leg_length),
        settings.bounds,
    )
    return m, c, settings, guess


@pytest.fixture(scope="module")
def small_solve():
    """A Dalmatian optimum of :func:`_small_problem` (seed 2: of seeds 0-5, all solved, its
    24-interval re-solve changes J_tot least, by 2.1 %; up to 2.8 % for the others, as 12
    intervals are coarse)."""
    from quadgym.optim.solve import solve_stride

    m, c, settings, guess = _small_problem(2)
    return m, c, settings, solve_stride(m, c, guess, settings)


def test_stages_on_a_new_mesh_start_from_the_carried_multipliers(monkeypatch):
    """With the coarse-redistributed continuation (stage 3
    redistributed once): the redistribution of stage 3 and
    stage 4 (12 intervals) start from the previous optimum's multipliers carried onto their
    mesh, with the stage_start options; stage 3 (the NLP of stage 2) from stage 2's own, with
    the warm_start options. Three guesses solved from the resampled strides alone
    (carry_multipliers False) take more iterations there (measured: about twice as many; on one
    guess alone either may take more)."""
    import quadgym.optim.solve as solve

    m, c, settings, guess = _small_problem()
    settings = replace(settings, stages=solve.COARSE_REDISTRIBUTED_STAGES).with_mesh((8, 8, 8, 12))
    carried = solve.solve_stride(m, c, guess, settings)
    starts = []  # per IPOPT call: (multipliers used, the IPOPT options of that start)
    real = solve._solve_on_mesh

    def recording(index, stage, stride, morphology, condition, settings, warm=None, **kwargs):
        used = warm is not None and warm.structure == stage.structure(settings.degree)
        starts.append((used, kwargs.get("warm_options")))
        return real(index, stage, stride, morphology, condition, settings, warm, **kwargs)

    monkeypatch.setattr(solve, "_solve_on_mesh", recording)
    again = solve.solve_stride(m, c, guess, settings)
    assert [r.stage for r in again.reports] == [1, 2, 3, 3, 4]
    from_carried = (True, settings.stage_start)
    assert starts == [(False, None), (False, None), (True, None), from_carried, from_carried]
    assert again.iterations == carried.iterations
    monkeypatch.undo()
    later = {True: 0, False: 0}
    for seed in (0, 1, 2):
        start = _small_problem(seed)[3]
        for carrying in later:
            solved = solve.solve_stride(m, c, start, replace(settings, carry_multipliers=carrying))
            assert all(r.success for r in solved.reports)
            later[carrying] += sum(r.iterations for r in solved.reports[3:])
    assert later[True] < later[False]


def test_polishing_from_carried_multipliers_converges_in_one_short_solve(small_solve):
    """The same optimum on 24 intervals (J_tot within 3 % of the 12-interval optimum's, the
    footfalls within 0.03 l_B of its), valid, in one solve of fewer IPOPT iterations than the
    two from the stride alone (which may wander to another optimum, better or worse)."""
    from quadgym.optim.solve import refine
    from quadgym.optim.validate import validate

    m, c, settings, coarse = small_solve
    assert coarse.success and coarse.multipliers is not None
    warm = refine(coarse.stride, m, c, 24, settings, "error", coarse.multipliers)
    cold = refine(coarse.stride, m, c, 24, settings, "error")
    assert len(warm.reports) == 1 and warm.success
    assert warm.iterations < cold.iterations
    warm_validity, cold_validity = validate(warm, m, c), validate(cold, m, c)
    assert warm_validity.valid, warm_validity.reasons
    coarse_cost = validate(coarse, m, c).cost.total
    assert abs(warm_validity.cost.total / coarse_cost - 1) < 0.03
    np.testing.assert_allclose(warm.stride.footfalls, coarse.stride.footfalls, atol=0.03)
    assert cold_validity.solver_success
    assert warm.multipliers is not None


def test_a_solution_file_keeps_the_multipliers(small_solve, tmp_path):
    from quadgym.optim.solution_file import load_multipliers, save_solution

    _, _, _, coarse = small_solve
    save_solution(tmp_path / "a.npz", coarse.stride, None, {}, coarse.multipliers)
    back = load_multipliers(tmp_path / "a.npz")
    np.testing.assert_array_equal(back.bounds, coarse.multipliers.bounds)
    np.testing.assert_array_equal(back.constraints, coarse.multipliers.constraints)
    save_solution(tmp_path / "b.npz", coarse.stride, None, {})
    assert load_multipliers(tmp_path / "b.npz") is None


def test_a_failed_carried_start_falls_back_to_the_stride_alone(small_solve, monkeypatch):
    """Should the solve from carried multipliers fail, refine re-solves from the stride alone
    (footfalls held, then freed) and reports all three solves."""
    import quadgym.optim.solve as solve

    m, c, settings, coarse = small_solve
    calls = []
    real = solve._solve_on_mesh

    def failing_first(*args, **kwargs):
        iterate, report = real(*args, **kwargs)
        calls.append(kwargs.get("warm_options") is not None)
        if len(calls) == 1:
            report = replace(report, success=False, status="Maximum_Iterations_Exceeded")
        return iterate, report

    monkeypatch.setattr(solve, "_solve_on_mesh", failing_first)
    result = solve.refine(coarse.stride, m, c, 16, settings, "error", coarse.multipliers)
    assert calls == [True, False, False]
    assert [r.status for r in result.reports][0] == "Maximum_Iterations_Exceeded"
    assert len(result.reports) == 3 and result.success
