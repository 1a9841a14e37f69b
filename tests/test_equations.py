"""The optimiser's model equations (quadgym.optim.equations, CasADi) on hand-made states.

Each expected value is worked out by hand from the paper's Eq 2-10, or from the independent
NumPy implementation of Eq 6 in quadgym.dynamics.
"""

import math

import numpy as np
import pytest

from quadgym.dynamics import trunk_derivative
from quadgym.optim.equations import FORCES, N_STATES
from quadgym.optim.transcription import StrideParameters, _point_function

M_F, L_H, L_F, T_HAT, D = 0.6, 0.9, 0.8, 3.0, 1.2
POINT = _point_function(relaxed=False)


def evaluate(state, footfalls, rates=None):
    """Outputs of the per-point model function as a dict of numpy arrays."""
    u = np.zeros(21)
    if rates is not None:
        u[:7] = rates
    p = np.array(StrideParameters(M_F, L_H, L_F, T_HAT, D, c1=0, c2=0, c3a=0, c3b=0, c3c=0))
    out = POINT(state, u, footfalls, p)
    return {name: np.array(v).ravel() for name, v in zip(POINT.name_out(), out, strict=True)}


def standing_state(height, forces, pitch=0.0, velocity=(0.0, 0.0, 0.0)):
    s = np.zeros(N_STATES)
    s[1], s[2] = height, pitch
    s[3:6] = velocity
    s[6:13] = forces
    return s


def test_standing_still_with_weight_on_vertical_legs_has_no_acceleration():
    # Trunk horizontal with the COM at x' = 0: hip at -m'_F, shoulder at +m'_H = 0.4. Vertical
    # legs carry m'_H g at the hip and m'_F g at the shoulder (split over two contacts each).
    forces = np.zeros(7)
    forces[FORCES.index("LH")] = 0.2
    forces[FORCES.index("RHT")] = 1 - M_F - 0.2
    forces[FORCES.index("LFT")] = 0.35
    forces[FORCES.index("RFT")] = M_F - 0.35
    feet = np.array([-M_F, -M_F, 1 - M_F, 1 - M_F])
    out = evaluate(standing_state(0.85, forces), feet)
    np.testing.assert_allclose(out["dynamics"][3:6], 0.0, atol=1e-12)
    # Legs are shorter than standing length: Eq 7 holds with margin (l_max - l) F.
    assert out["reach"][FORCES.index("LH")] == pytest.approx((L_H - 0.85) * 0.2)


def test_single_shoulder_force_gives_hand_computed_accelerations():
    f = 0.7
    forces = np.zeros(7)
    forces[FORCES.index("LFT")] = f
    feet = np.array([-5.0, -5.0, 1 - M_F, 0.0])
    out = evaluate(standing_state(0.8, forces), feet)
    y_acc, ang_acc = out["dynamics"][4], out["dynamics"][5]
    assert y_acc == pytest.approx(T_HAT**2 * (f - 1))  # Eq 6, vertical
    assert ang_acc == pytest.approx(T_HAT**2 * (1 - M_F) * f / (M_F * (1 - M_F)))  # r_F x F / I'
    # A fore force below the trunk gives a positive torque: Eq 10 holds.
    assert out["ventral"][FORCES.index("LFT")] == pytest.approx((1 - M_F) * f)


def test_leading_contact_is_one_stride_ahead():
    forces = np.zeros(7)
    forces[FORCES.index("RHL")] = 1.0
    # Hip at x' = -M_F; trailing foot at -M_F - D, so the leading foot is under the hip.
    feet = np.array([0.0, -M_F - D, 0.0, 0.0])
    out = evaluate(standing_state(0.7, forces), feet)
    assert out["dynamics"][3] == pytest.approx(0.0, abs=1e-12)  # vertical leg: no fore-aft force
    assert out["reach"][FORCES.index("RHL")] == pytest.approx(L_H - 0.7)


def test_power_is_force_times_leg_extension_rate():
    # Trunk moving forward at x'dot = 1 over a foot 0.3 behind the hip: leg extension rate is
    # the velocity's component along the leg, 0.3 / sqrt(0.3^2 + 0.8^2).
    forces = np.zeros(7)
    forces[FORCES.index("LH")] = 2.0
    feet = np.array([-M_F - 0.3, 0.0, 0.0, 0.0])
    out = evaluate(standing_state(0.8, forces, velocity=(1.0, 0.0, 0.0)), feet)
    assert out["power"][0] == pytest.approx(2.0 * 0.3 / math.hypot(0.3, 0.8))  # p = q = 0


def test_torso_height_and_leading_force_integrals():
    forces = np.zeros(7)
    forces[FORCES.index("LFL")] = 0.5
    state = standing_state(0.5, forces, pitch=0.2)
    state[13:] = [0.1, 0.2, 0.3]
    state[FORCES.index("LFT") + 6] = 0.4
    out = evaluate(state, np.zeros(4))
    np.testing.assert_allclose(
        out["height"], [0.5 - M_F * math.sin(0.2), 0.5 + (1 - M_F) * math.sin(0.2)]
    )
    assert out["order"][1] == pytest.approx(0.4 * 0.2)  # Eq 8: F_LFT * integral F_LFL
    assert out["dynamics"][13 + 1] == pytest.approx(0.5)  # d/dt' integral F_LFL = F_LFL


@pytest.mark.parametrize("seed", range(5))
def test_casadi_dynamics_agree_with_independent_numpy_eq6(seed):
    rng = np.random.default_rng(seed)
    state = standing_state(
        rng.uniform(0.5, 0.9),
        rng.uniform(0, 2, 7),
        pitch=rng.uniform(-0.3, 0.3),
        velocity=rng.uniform(-1, 1, 3),
    )
    feet = rng.uniform(-1, 1, 4)
    out = evaluate(state, feet)
    # Per-limb view: limb force = trailing + leading with their own feet -> evaluate as 7 legs.
    limb_of = [0, 1, 1, 2, 2, 3, 3]
    lead = [False, False, True, False, True, False, True]
    total = np.zeros(6)
    for k in range(7):
        f4 = np.zeros(4)
        f4[limb_of[k]] = state[6 + k]
        foot = feet.copy()
        foot[limb_of[k]] += D if lead[k] else 0.0
        total += trunk_derivative(state[:6], f4, foot, M_F, T_HAT)
    total[4] += 6 * T_HAT**2  # each of the seven calls subtracted gravity: keep one
    np.testing.assert_allclose(
        out["dynamics"][:6], np.r_[state[3:6], total[3:]], rtol=1e-10, atol=1e-10
    )


@pytest.mark.parametrize("mode", ["equality", "inequality", "penalty"])
def test_eq21_modes_build_with_the_right_constraint_blocks(mode):
    from quadgym.optim.transcription import NLPStructure, build_nlp

    blocks = build_nlp(NLPStructure(2, 2, mode, relaxed=True)).constraint_blocks
    assert ("pq" in blocks) == (mode != "penalty")
    if mode == "inequality":
        assert blocks["pq"][1:] == (-math.inf, 0.0)
    assert {"collocation", "power", "reach", "order", "ventral", "symmetry"} <= set(blocks)
