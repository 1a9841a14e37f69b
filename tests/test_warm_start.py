"""Initial guesses from trajectories (warm starts): conventions, physics, and a solve."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from guess_checks import assert_conventions, assert_within_bounds

from quadgym.cost import cost_of_transport
from quadgym.dynamics import integrate_trunk
from quadgym.gait import analyse_gait
from quadgym.optim.equations import N_FORCES, N_TRUNK
from quadgym.optim.guess import guess_from_trajectory
from quadgym.optim.solution_file import load_trajectory
from quadgym.optim.solve import WARM_STAGES, SolverSettings, solve_stride
from quadgym.optim.stride_trajectory import limb_forces, to_trajectory
from quadgym.trajectory import Trajectory

TROT = Path(__file__).parent / "data" / "labrador_trot.npz"


@pytest.fixture(scope="module")
def trot():
    return load_trajectory(TROT)


def _shifted(stride: Trajectory, shift: float) -> Trajectory:
    """The same periodic stride with its time origin moved by ``shift`` (a fraction of T)."""
    t = stride.time[:-1]
    d = stride.distance
    grid = np.linspace(0.0, 1.0, 401)
    q = (grid + shift) % 1.0
    wrap = grid + shift >= 1.0
    trunk = np.stack([np.interp(q, t, c) for c in stride.trunk[:-1].T], axis=1)
    trunk[:, 0] += np.where(wrap, d, 0.0)
    force = np.stack([np.interp(q, t, c) for c in stride.force[:-1].T], axis=1)
    idx = np.clip(np.searchsorted(t, q, side="right") - 1, 0, t.size - 1)
    foot = stride.foot[idx] + np.where(wrap, d, 0.0)[:, None]
    return Trajectory(grid, trunk, force, foot, stride.morphology, stride.condition)


def test_guess_follows_the_optimiser_conventions_and_bounds(trot):
    guess = guess_from_trajectory(_shifted(trot, 0.37))
    assert_conventions(guess, trot.condition.stride_length)
    assert_within_bounds(guess, trot)


class _WalkPolicy:
    """A stand-in for an SB3 policy: a fixed walk pattern, plus noise when sampling."""

    def __init__(self):
        self.rng = np.random.default_rng(0)

    def set_random_seed(self, seed):
        self.rng = np.random.default_rng(seed)

    def predict(self, obs, deterministic=True):
        walk = np.array([0.6, 0.6, 0.0, 0.0, 0.0, 0.25, 0.25])  # duty 0.69, phase 0.25
        noise = 0.0 if deterministic else self.rng.normal(0.0, 0.1, walk.size)
        return walk + noise, None


def test_warm_starts_are_the_mean_stride_then_sampled_strides_within_bounds():
    gym = pytest.importorskip("gymnasium")
    pytest.importorskip("mujoco")
    from quadgym.train.propose import warm_starts

    env = gym.make("quadgym/Footfall-Dalmatian-v0", max_episode_steps=4)
    proposals = warm_starts(_WalkPolicy(), env, 3)
    assert [p.deterministic for p in proposals] == [True, False, False]
    assert [p.seed for p in proposals] == [0, 1, 2]
    first, second = (p.stride.force for p in proposals[:2])
    assert not np.allclose(first, second)
    for p in proposals:
        assert p.stride.time[0] == 0.0 and p.stride.time[-1] == pytest.approx(1.0)
        assert p.guess.states[N_TRUNK, 0] == 0.0  # left hind touches down at t' = 0
        assert_within_bounds(p.guess, p.stride)


def test_guess_does_not_depend_on_the_phase_origin(trot):
    a = guess_from_trajectory(_shifted(trot, 0.0))
    b = guess_from_trajectory(_shifted(trot, 0.61))
    np.testing.assert_allclose(a.states, b.states, atol=0.02)
    np.testing.assert_allclose(a.footfalls, b.footfalls, atol=0.02)


def test_guess_is_a_motion_of_the_model(trot):
    """Its trunk is what Eq 6 makes of its forces and feet (SciPy forward integration)."""
    g = guess_from_trajectory(_shifted(trot, 0.37), points=201)
    d = trot.condition.stride_length
    force, foot = limb_forces(g.states[N_TRUNK : N_TRUNK + N_FORCES], g.footfalls, d)
    stride = Trajectory(g.times, g.states[:N_TRUNK].T, force, foot, trot.morphology, trot.condition)
    error = np.abs(integrate_trunk(stride) - stride.trunk)
    assert error[:, :3].max() < 5e-3


def test_warm_start_solves_back_to_a_trot(trot):
    settings = SolverSettings().with_mesh((8, 8, 12, 16)).warm()
    assert (
        settings.stages
        == replace(SolverSettings(), stages=WARM_STAGES).with_mesh((8, 12, 16)).stages
    )
    solution = solve_stride(
        trot.morphology, trot.condition, guess_from_trajectory(_shifted(trot, 0.37)), settings
    )
    result = to_trajectory(solution.stride, trot.morphology, trot.condition)
    assert solution.reports[-1].success
    # the trot's footfall pattern and cost come back (on this small mesh the Pair Lag may end
    # a little past the trot class's edge, 0.575)
    gait, reference = analyse_gait(result), analyse_gait(trot)
    assert gait.mechanics == "run"
    for lag in ("hind_lag", "pair_lag", "fore_lag"):
        assert getattr(gait, lag) == pytest.approx(getattr(reference, lag), abs=0.05)
    assert cost_of_transport(result).total == pytest.approx(cost_of_transport(trot).total, rel=0.03)


def test_a_stride_without_a_left_hind_stance_is_refused(trot):
    still = Trajectory(
        trot.time, trot.trunk, trot.force * [0, 1, 1, 1], trot.foot, trot.morphology, trot.condition
    )
    with pytest.raises(ValueError, match="left hind is never in stance"):
        guess_from_trajectory(still)
