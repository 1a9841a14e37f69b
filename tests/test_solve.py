"""End-to-end solve on a small mesh with a fixed seed, checked against independent physics."""

import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import trapezoid
from seeded_guesses import seeded_guess

from quadgym import cost_of_transport, preset
from quadgym.dynamics import integrate_trunk
from quadgym.gait import analyse_gait
from quadgym.optim.solution_file import load_trajectory, read_metadata, save_solution
from quadgym.optim.solve import SolverSettings, solve_stride
from quadgym.optim.stride_trajectory import to_trajectory
from quadgym.optim.transcription import Bounds
from quadgym.optim.validate import Tolerances, validate

PRESET = preset("dalmatian")
MORPH, COND = PRESET.morphology, PRESET.condition()
SMALL = SolverSettings().with_mesh((6, 6, 8, 16))


@pytest.fixture(scope="module")
def solved():
    # a seed whose solve passes every check on this coarse mesh (mesh error 6.1e-4 < 1e-3),
    # so that the physics below is checked on a valid stride; seeds 0 and 2-4 all end valid,
    # the forward integration of their trunk within 2.1e-3 to 6.3e-3 l_B of it (2.1e-3 this one)
    solution = solve_stride(MORPH, COND, seeded_guess(MORPH, COND, 4), SMALL)
    return solution, to_trajectory(solution.stride, MORPH, COND)


def test_random_guess_is_reproducible_and_within_bounds():
    a, b = seeded_guess(MORPH, COND, 7), seeded_guess(MORPH, COND, 7)
    np.testing.assert_array_equal(a.states, b.states)
    np.testing.assert_array_equal(a.controls, b.controls)
    assert not np.array_equal(a.states, seeded_guess(MORPH, COND, 8).states)
    np.testing.assert_allclose(a.states[0], COND.stride_length * a.times)  # x' from 0 to D'
    assert np.all((a.states[6:13] >= 0) & (a.states[6:13] <= Bounds().max_force))


def test_every_stage_converges(solved):
    solution, _ = solved
    assert [r.success for r in solution.reports] == [True] * len(solution.reports)
    assert [r.stage for r in solution.reports] == [1, 2, 3, 4]


def test_trunk_matches_forward_integration_of_eq6(solved):
    _, trajectory = solved
    simulated = integrate_trunk(trajectory)
    position_error = np.abs(simulated[:, :2] - trajectory.trunk[:, :2]).max()
    pitch_error = np.abs(simulated[:, 2] - trajectory.trunk[:, 2]).max()
    assert position_error < 5e-3  # l_B, on this coarse mesh
    assert pitch_error < 5e-3  # rad


def test_periodic_stride_supports_the_body_weight(solved):
    _, tr = solved
    np.testing.assert_allclose(tr.trunk[-1, 1:], tr.trunk[0, 1:], atol=1e-6)  # Eq 11
    assert tr.trunk[-1, 0] - tr.trunk[0, 0] == pytest.approx(COND.stride_length)  # Eq 13-14
    grf = tr.grf.sum(axis=1)
    # Periodic velocity: the mean GRF over a stride is the weight, vertical, (independent of
    # the model's code: momentum balance).
    assert trapezoid(grf[:, 1], tr.time) == pytest.approx(1.0, abs=2e-3)
    assert trapezoid(grf[:, 0], tr.time) == pytest.approx(0.0, abs=2e-3)
    left, right = tr.grf[:, [0, 2]].sum(axis=1), tr.grf[:, [1, 3]].sum(axis=1)
    np.testing.assert_allclose(trapezoid(left - right, tr.time, axis=0), 0.0, atol=2e-3)  # Eq 16


def test_legs_push_only_and_only_when_not_overextended(solved):
    _, tr = solved
    assert np.all(tr.force >= 0)
    l_max = np.array([MORPH.hind_leg_length] * 2 + [MORPH.fore_leg_length] * 2)
    # Eq 7 on the dense samples, between collocation points too: (l_max - l) F >= -tolerance.
    assert np.min((l_max - tr.leg_length) * tr.force) > -Tolerances().reach


def test_validation_reports_each_figure_and_rejects_a_coarse_mesh(solved):
    solution, _ = solved
    strict = validate(solution, MORPH, COND, Tolerances(mesh_error=1e-4))
    assert strict.mesh_error > 1e-4 and not strict.valid
    assert [r.split(" ")[0] for r in strict.reasons] == ["mesh_error"]
    loose = validate(solution, MORPH, COND, Tolerances(mesh_error=1e-2))
    assert loose.valid, loose.reasons
    for figure in ("constraint", "reach", "order", "ventral", "pq"):
        assert getattr(loose, figure) <= getattr(Tolerances(), figure)
    # J_tot recomputed by the shared cost function agrees with the NLP's own quadrature.
    assert loose.cost.total == pytest.approx(loose.nlp_cost, rel=0.03)


def test_power_slack_is_what_the_nlp_counts_beyond_the_work(solved):
    """p and q raised by c together (p - q, the power of Eq 20, unchanged): the NLP's work term
    and its power slack both grow by 2 c / D' per contact, seven contacts; J_tot stays."""
    from dataclasses import replace

    solution, _ = solved
    before = validate(solution, MORPH, COND)
    c = 0.01
    controls = solution.stride.controls.copy()
    controls[7:21] += c  # p (rows 7-13) and q (rows 14-20) of every contact
    raised = replace(solution, stride=replace(solution.stride, controls=controls))
    after = validate(raised, MORPH, COND)
    added = 14 * c / COND.stride_length
    assert after.nlp_cost - before.nlp_cost == pytest.approx(added, rel=1e-9)
    slack = after.power_slack * after.nlp_cost - before.power_slack * before.nlp_cost
    assert slack == pytest.approx(added, rel=1e-9)
    assert after.cost.total == before.cost.total
    assert 0 <= before.power_slack < 0.01


def test_validation_catches_a_force_on_an_overextended_leg(solved):
    solution, _ = solved
    broken = solution.stride.states.copy()
    broken[6, :] += 0.5  # reference limb pushes all stride long, also while overextended
    from dataclasses import replace

    bad = replace(solution, stride=replace(solution.stride, states=broken))
    figures = validate(bad, MORPH, COND, Tolerances(mesh_error=1.0))
    assert not figures.valid
    assert figures.reach > 1e-3 and figures.constraint > 1e-3


def test_gait_of_the_solution_is_read(solved):
    _, tr = solved
    gait = analyse_gait(tr)
    assert set(gait.duty_factor) == {"LH", "RH", "LF", "RF"}
    assert all(0 <= v <= 1 for v in gait.duty_factor.values())
    assert cost_of_transport(tr).total > 0


def test_solution_file_round_trip(solved, tmp_path):
    solution, tr = solved
    path = tmp_path / "s.npz"
    save_solution(
        path,
        solution.stride,
        tr,
        {"morphology": MORPH.as_dict(), "condition": COND.__dict__, "seed": 2},
    )
    back = load_trajectory(path)
    np.testing.assert_array_equal(back.trunk, tr.trunk)
    np.testing.assert_array_equal(back.force, tr.force)
    assert read_metadata(path)["limbs"] == ["LH", "RH", "LF", "RF"]
    with np.load(path) as data:  # loadable without this package
        assert data["states"].shape[0] == 16 and data["footfalls"].shape == (4,)


_SOLVE_ONE_GUESS = """
import numpy as np
from quadgym import preset
from quadgym.optim.guess import random_guess
from quadgym.optim.solve import SolverSettings, solve_stride
from quadgym.optim.transcription import Bounds
p = preset("malinois")
m, c = p.morphology, p.condition(0.5)
rng = np.random.default_rng(1)
g = random_guess(rng, c.stride_length, (m.hind_leg_length, m.fore_leg_length), Bounds())
s = solve_stride(m, c, g, SolverSettings().with_mesh((6, 6, 8, 10)))
print([r.iterations for r in s.reports], repr(s.reports[-1].objective))
"""


def test_a_solve_repeats_whatever_blas_threads_the_environment_asks_for():
    """CasADi's OpenBLAS gets one thread whatever OMP_NUM_THREADS says (a guess that took 209
    iterations in its first stage with one BLAS thread took 228 with two)."""
    base = {
        k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")
    }
    outputs = [
        subprocess.run(
            [sys.executable, "-c", _SOLVE_ONE_GUESS],
            env={**base, **extra},
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        for extra in ({"OMP_NUM_THREADS": "1"}, {}, {"OMP_NUM_THREADS": "2"})
    ]
    assert outputs[0] and outputs[1] == outputs[0] and outputs[2] == outputs[0]
