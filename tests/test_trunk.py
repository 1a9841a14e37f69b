"""The extensible trunk: its equations on hand-made states, its limits, and solves that reduce
to the paper's rigid model or are checked against the independent two-mass integration."""

from dataclasses import asdict, replace
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from seeded_guesses import seeded_guess

from quadgym import cost_of_transport, preset
from quadgym.cost import trunk_spring_energy
from quadgym.dynamics import integrate_trunk, trunk_derivative, two_mass_derivative
from quadgym.morphology import RIGID, Morphology, Trunk
from quadgym.optim.equations import (
    FORCE_IS_LEADING,
    FORCE_LIMB,
    N_STATES,
    TRUNK_FORCE,
    TRUNK_LENGTH,
    ModelParameters,
    dynamics,
)
from quadgym.optim.guess import Guess
from quadgym.optim.solution_file import load_trajectory, save_solution
from quadgym.optim.solve import FINE_STAGES, SolverSettings, solve_stride
from quadgym.optim.stride_trajectory import to_trajectory
from quadgym.optim.validate import validate
from quadgym.trajectory import Trajectory

DATA = Path(__file__).parent / "data"
M_F, L_H, L_F, T_HAT, D = 0.61, 0.89, 0.79, 3.3, 1.21


def evaluate_dynamics(state, rates, feet, stiffness):
    par = ModelParameters(M_F, L_H, L_F, T_HAT, D, stiffness)
    x = ca.SX.sym("x", state.size)
    u = ca.SX.sym("u", rates.size)
    f = ca.SX.sym("f", 4)
    fun = ca.Function("dyn", [x, u, f], [dynamics(x, u, f, par)])
    return np.array(fun(state, rates, feet)).ravel()


def hand_made_state(rng, length, length_rate, actuator):
    trunk = [0.3, 0.75, 0.2, 1.1, -0.2, 0.6]
    forces = rng.uniform(0.0, 1.0, 7)
    integrals = rng.uniform(0.0, 0.2, 3)
    return np.concatenate([trunk, forces, integrals, [length, length_rate, actuator]])


def per_limb(state, feet):
    """The seven contacts' forces and feet summed into the four limbs' (as a trajectory holds
    them; two contacts of one limb on different feet are kept apart as extra 'limbs')."""
    forces = state[6:13]
    foot = feet[FORCE_LIMB] + FORCE_IS_LEADING * D
    return forces, foot


@pytest.mark.parametrize(
    "length, rate, actuator, stiffness", [(1.1, 0.3, 0.4, 0.0), (0.85, -0.5, -0.2, 7.0)]
)
def test_trunk_equations_match_newton_for_two_point_masses(length, rate, actuator, stiffness):
    rng = np.random.default_rng(3)
    state = hand_made_state(rng, length, rate, actuator)
    feet = np.array([-0.3, 0.1, 0.4, 0.9])
    deriv = evaluate_dynamics(state, np.zeros(8), feet, stiffness)
    # The same motion in Cartesian coordinates of the two masses, contact by contact.
    forces, foot = per_limb(state, feet)
    x, y, th, vx, vy, w = state[:6]
    axis, normal = np.array([np.cos(th), np.sin(th)]), np.array([-np.sin(th), np.cos(th)])
    hip = np.array([x, y]) - M_F * length * axis
    shoulder = np.array([x, y]) + (1 - M_F) * length * axis
    axis_rate = rate * axis + length * w * normal
    hip_v = np.array([vx, vy]) - M_F * axis_rate
    shoulder_v = np.array([vx, vy]) + (1 - M_F) * axis_rate
    masses = np.concatenate([hip, shoulder, hip_v, shoulder_v])
    acc = np.zeros(8)
    for k in range(7):  # each contact as a limb of its own: the equations are linear in force
        f4, foot4 = np.zeros(4), np.zeros(4)
        f4[FORCE_LIMB[k]], foot4[FORCE_LIMB[k]] = forces[k], foot[k]
        acc += two_mass_derivative(masses, f4, foot4, 0.0, M_F, T_HAT)
    acc -= 6 * two_mass_derivative(masses, np.zeros(4), np.zeros(4), 0.0, M_F, T_HAT)
    trunk_force = actuator - stiffness * (length - 1)
    acc += two_mass_derivative(masses, np.zeros(4), np.zeros(4), trunk_force, M_F, T_HAT)
    acc -= two_mass_derivative(masses, np.zeros(4), np.zeros(4), 0.0, M_F, T_HAT)
    hip_a, shoulder_a = acc[4:6], acc[6:8]
    com_a = (1 - M_F) * hip_a + M_F * shoulder_a
    rel, rel_v, rel_a = shoulder - hip, shoulder_v - hip_v, shoulder_a - hip_a
    # Polar coordinates of the relative position: r = l e(theta).
    length_acc = rel_a @ axis + length * w**2
    pitch_acc = (rel_a @ normal - 2 * rate * w) / length
    np.testing.assert_allclose(rel, length * axis)
    np.testing.assert_allclose(rel_v, axis_rate)
    np.testing.assert_allclose(deriv[3:5], com_a, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(deriv[5], pitch_acc, rtol=1e-10)
    assert deriv[TRUNK_LENGTH] == pytest.approx(rate)
    np.testing.assert_allclose(deriv[TRUNK_LENGTH + 1], length_acc, rtol=1e-10)


def test_a_trunk_at_rest_length_moves_as_the_rigid_trunk_when_its_force_holds_it():
    rng = np.random.default_rng(5)
    state = hand_made_state(rng, 1.0, 0.0, 0.0)
    feet = np.array([-0.3, 0.1, 0.4, 0.9])
    free = evaluate_dynamics(state, np.zeros(8), feet, 0.0)
    # The actuator force that holds l'_T at 1 (l'_T dd = 0), from the free length acceleration.
    inertia = M_F * (1 - M_F)
    holding = -free[TRUNK_LENGTH + 1] * inertia / T_HAT**2
    state[TRUNK_FORCE] = holding
    held = evaluate_dynamics(state, np.zeros(8), feet, 0.0)
    assert held[TRUNK_LENGTH + 1] == pytest.approx(0.0, abs=1e-10)
    rigid = evaluate_dynamics(state[:N_STATES], np.zeros(7), feet, 0.0)
    np.testing.assert_allclose(held[:N_STATES], rigid, rtol=1e-12, atol=1e-12)
    forces, foot = per_limb(state, feet)
    eq6 = sum(
        trunk_derivative(
            state[:6], np.eye(4)[FORCE_LIMB[k]] * forces[k], np.full(4, foot[k]), M_F, T_HAT
        )
        - trunk_derivative(state[:6], np.zeros(4), np.zeros(4), M_F, T_HAT) * (k > 0)
        for k in range(7)
    )
    np.testing.assert_allclose(rigid[:6], eq6, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"kind": "bendy"}, "trunk kind"),
        ({"kind": "active", "min_length": 0.3}, "min_length"),
        ({"kind": "active", "max_length": 2.0}, "max_length"),
        ({"kind": "elastic", "stiffness": 0.0}, "stiffness"),
        ({"kind": "active", "stiffness": 3.0}, "stiffness"),
        ({"kind": "active", "actuated": True}, "actuated"),
    ],
)
def test_bad_trunks_are_refused_with_the_parameter_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Trunk(**kwargs)


def test_trunk_labels_and_the_rigid_body_reads_as_before():
    assert Trunk().label() == "rigid"
    assert Trunk("elastic", stiffness=5).label() == "elastic-k5"
    assert Trunk("elastic", stiffness=2.5, actuated=True).label() == "elastic-k2.5-active"
    assert Trunk("active", 0.9, 1.1).label() == "active-l0.9-1.1"
    body = preset("malinois").morphology
    assert "trunk" not in body.as_dict()
    sprung = replace(body, trunk=Trunk("elastic", stiffness=5))
    assert Morphology(**sprung.as_dict()) == sprung


def test_trajectory_kinematics_and_cost_of_an_extending_trunk():
    """A hand-made trajectory: the trunk extends at a constant rate against a constant actuator
    force, legs unloaded: its work is F'_A times the extension, its force rate zero."""
    t = np.linspace(0.0, 1.0, 101)
    body = replace(
        preset("dalmatian").morphology, trunk=Trunk("elastic", stiffness=4.0, actuated=True)
    )
    cond = preset("dalmatian").condition()
    trunk = np.zeros((t.size, 6))
    trunk[:, 0], trunk[:, 1], trunk[:, 3] = cond.stride_length * t, 0.8, cond.stride_length
    length = np.column_stack([0.9 + 0.2 * t, np.full(t.size, 0.2)])
    traj = Trajectory(
        t,
        trunk,
        np.zeros((t.size, 4)),
        np.zeros((t.size, 4)),
        body,
        cond,
        trunk_length=length,
        trunk_force=np.full(t.size, 0.5),
    )
    gap = traj.attachment[:, 2] - traj.attachment[:, 0]  # shoulder - hip
    np.testing.assert_allclose(np.linalg.norm(gap, axis=1), length[:, 0])
    velocity_gap = traj.attachment_velocity[:, 2] - traj.attachment_velocity[:, 0]
    np.testing.assert_allclose(velocity_gap[:, 0], 0.2)
    cost = cost_of_transport(traj, distance=cond.stride_length)
    assert cost.trunk_work == pytest.approx(0.5 * 0.2 / cond.stride_length)
    assert cost.work == pytest.approx(cost.trunk_work)
    assert cost.trunk_force_rate == pytest.approx(0.0, abs=1e-12)
    energy = trunk_spring_energy(traj)
    # From 0.9 to 1.1 l_B: the spring returns k 0.1^2 / 2, then stores as much again.
    assert energy.returned == pytest.approx(0.5 * 4.0 * 0.01, rel=1e-3)
    assert energy.stored == pytest.approx(0.5 * 4.0 * 0.01, rel=1e-3)
    assert energy.peak == pytest.approx(0.5 * 4.0 * 0.01)


# -- solves ---------------------------------------------------------------------------------
DALMATIAN = preset("dalmatian")
SMALL = SolverSettings().with_mesh((6, 6, 8, 16))
#: The settings tests/data/dalmatian_rigid_reference.npz was solved with.
REFERENCE = SolverSettings(stages=FINE_STAGES).with_mesh((6, 6, 8, 16))


def dalmatian_guess(seed, trunk=RIGID):
    return seeded_guess(replace(DALMATIAN.morphology, trunk=trunk), DALMATIAN.condition(), seed)


@pytest.fixture(scope="module")
def rigid_solution():
    m, c = DALMATIAN.morphology, DALMATIAN.condition()
    return solve_stride(m, c, dalmatian_guess(2), REFERENCE)


def test_the_rigid_trunk_reproduces_the_reference_solve_bit_for_bit(rigid_solution):
    """tests/data/dalmatian_rigid_reference.npz was written by the solver before the trunk had
    a model: the same seed, mesh and settings."""
    reference = np.load(DATA / "dalmatian_rigid_reference.npz")
    np.testing.assert_array_equal(rigid_solution.stride.states, reference["states"])
    np.testing.assert_array_equal(rigid_solution.stride.controls, reference["controls"])
    np.testing.assert_array_equal(rigid_solution.stride.footfalls, reference["footfalls"])
    assert [r.iterations for r in rigid_solution.reports] == list(reference["iterations"])


def test_a_locked_active_trunk_reproduces_the_rigid_optimum(rigid_solution):
    m, c = DALMATIAN.morphology, DALMATIAN.condition()
    rigid = validate(rigid_solution, m, c)
    locked = replace(m, trunk=Trunk("active", min_length=1.0, max_length=1.0))
    stride = rigid_solution.stride
    times = stride.dense_times(4)
    guess = Guess(
        times, stride.sample_states(times), stride.sample_controls(times), stride.footfalls
    )
    solution = solve_stride(locked, c, guess, replace(SMALL, stages=SMALL.stages[1:]))
    held = validate(solution, locked, c)
    assert held.valid, held.reasons
    np.testing.assert_allclose(solution.stride.states[TRUNK_LENGTH], 1.0)
    # The legs' cost is the rigid optimum's; the actuator that holds the trunk at l_B does no
    # work but its force varies, and the rate of that holding force costs (here 0.25 %).
    trunk = held.cost.trunk_work + held.cost.trunk_force_rate
    assert held.cost.total - trunk == pytest.approx(rigid.cost.total, rel=1e-3)
    assert held.cost.trunk_work == pytest.approx(0.0, abs=1e-9)
    assert 0 < held.cost.trunk_force_rate < 5e-3 * held.cost.total
    assert held.cost.total == pytest.approx(rigid.cost.total, rel=5e-3)


@pytest.mark.parametrize(
    ("trunk", "seed"), [(Trunk("active"), 0), (Trunk("elastic", stiffness=5.0), 4)]
)
def test_an_extensible_trunk_solve_matches_the_two_mass_integration(trunk, seed):
    """Seeds whose solve is valid on this coarse mesh (active: 0-3 and the integration within
    2.1e-4 to 5.9e-3 l_B; elastic: 1, 4, 5 and within 1.6e-3 to 2.7e-3 l_B)."""
    m, c = replace(DALMATIAN.morphology, trunk=trunk), DALMATIAN.condition()
    solution = solve_stride(m, c, dalmatian_guess(seed, trunk), SMALL)
    assert solution.success
    traj = to_trajectory(solution.stride, m, c)
    lengths = traj.trunk_length[:, 0]
    assert np.all((lengths >= trunk.min_length - 1e-6) & (lengths <= trunk.max_length + 1e-6))
    assert lengths[-1] == pytest.approx(lengths[0], abs=1e-6)  # periodic
    simulated = integrate_trunk(traj)
    assert np.abs(simulated[:, :2] - traj.trunk[:, :2]).max() < 5e-3  # l_B, coarse mesh
    assert np.abs(simulated[:, 6] - lengths).max() < 5e-3
    cost = validate(solution, m, c).cost
    if trunk.has_actuator:
        assert cost.trunk_work >= 0
    else:
        assert cost.trunk_work == cost.trunk_force_rate == 0.0
        energy = trunk_spring_energy(traj)
        # Periodic: what the spring stores over a stride it returns.
        assert energy.stored == pytest.approx(energy.returned, rel=1e-2, abs=1e-6)


def test_a_solution_file_keeps_the_trunk(tmp_path):
    trunk = Trunk("elastic", stiffness=5.0, actuated=True)
    m, c = replace(DALMATIAN.morphology, trunk=trunk), DALMATIAN.condition()
    solution = solve_stride(m, c, dalmatian_guess(2, trunk), SMALL)
    traj = to_trajectory(solution.stride, m, c)
    meta = {"morphology": m.as_dict(), "condition": asdict(c)}
    save_solution(tmp_path / "with.npz", solution.stride, traj, meta)
    loaded = load_trajectory(tmp_path / "with.npz")
    assert loaded.morphology == m
    np.testing.assert_array_equal(loaded.trunk_length, traj.trunk_length)
    np.testing.assert_array_equal(loaded.trunk_force, traj.trunk_force)
    # A file without the trunk's dense samples: they come from the collocated stride.
    bare = replace(traj, trunk_length=None, trunk_force=None, trunk_force_rate=None)
    save_solution(tmp_path / "without.npz", solution.stride, bare, meta)
    sampled = load_trajectory(tmp_path / "without.npz")
    np.testing.assert_allclose(sampled.trunk_length, traj.trunk_length)
    np.testing.assert_allclose(sampled.trunk_force, traj.trunk_force)
