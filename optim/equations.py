"""The paper's through-contact model as CasADi expressions (Polet & Bertram 2019, Eq 2-10, 20-24).

One stride, normalised time t' in [0, 1], lengths [l_B], forces [m g].

States (16): trunk (x', y', theta, x'dot, y'dot, theta dot), seven axial forces, and the time
integrals of the three leading-contact forces that Eq 8 needs. Controls (38 at most): seven force
rates, seven positive and seven negative power slacks (p, q; Eq 20), and the relaxation
parameters s_a (7, Eq 22), s_b (3, Eq 23, with the hand-over term of deviation 13) and s_c (7,
Eq 24).

The seven forces (Fig 2E): the left hind is the reference limb, acting through one contact
(foot f_LH) that is in swing at both stride ends; the other three limbs act through a trailing
contact f_T (stance at t' = 0) and a leading contact f_L = f_T + D' (stance at t' = 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = [
    "FORCES",
    "FORCE_LIMB",
    "FORCE_IS_LEADING",
    "N_STATES",
    "ModelParameters",
    "dynamics",
    "path_terms",
]

#: The seven axial force states (Fig 2E): limb, then T (trailing) or L (leading) contact.
FORCES = ("LH", "RHT", "RHL", "LFT", "LFL", "RFT", "RFL")
#: Index into quadgym.LIMBS (LH, RH, LF, RF) of each force.
FORCE_LIMB = np.array([0, 1, 1, 2, 2, 3, 3])
#: Whether each force acts through a leading contact (foot at f_T + D').
FORCE_IS_LEADING = np.array([False, False, True, False, True, False, True])
#: Indices of the (trailing, leading) force pairs of the three non-reference limbs (Eq 8, 12).
PAIRS = ((1, 2), (3, 4), (5, 6))
#: Forces on the left side (LH, LF_T, LF_L) and right side, for Eq 16.
LEFT = np.array([True, False, False, True, True, False, False])
HIND_FORCE = FORCE_LIMB < 2

N_TRUNK = 6
N_FORCES = 7
N_INTEGRALS = 3
N_STATES = N_TRUNK + N_FORCES + N_INTEGRALS


@dataclass(frozen=True)
class ModelParameters:
    """Symbolic (or numeric) inputs of the model: m'_F, l'_Hmax, l'_Fmax, T_hat, D'."""

    fore_mass: ca.SX
    hind_leg_length: ca.SX
    fore_leg_length: ca.SX
    t_hat: ca.SX
    stride_length: ca.SX


def _attachments(state, par: ModelParameters):
    """Shoulder/hip position and velocity of each force's limb [l_B, l_B/T] (Eq 2-3)."""
    x, y, th, vx, vy, w = (state[i] for i in range(N_TRUNK))
    m_f = par.fore_mass
    m_h = 1 - m_f
    axis = ca.vertcat(ca.cos(th), ca.sin(th))
    axis_rate = w * ca.vertcat(-ca.sin(th), ca.cos(th))
    com = ca.vertcat(x, y)
    com_rate = ca.vertcat(vx, vy)
    r_fore, r_hind = m_h * axis, -m_f * axis  # Eq 2, Eq 3
    r_fore_rate, r_hind_rate = m_h * axis_rate, -m_f * axis_rate
    return com, com_rate, r_fore, r_hind, r_fore_rate, r_hind_rate


def _legs(state, footfalls, par: ModelParameters):
    """Leg vectors, lengths, rates and unit vectors of the seven contacts (Eq 4-5).

    ``footfalls`` are the four trailing positions (f_LH, f_RHT, f_LFT, f_RFT) [l_B]; each
    leading contact lies one stride further, f_L = f_T + D'.
    """
    com, com_rate, r_f, r_h, r_f_rate, r_h_rate = _attachments(state, par)
    legs, lengths, rates, r_list = [], [], [], []
    for k in range(N_FORCES):
        hind = bool(HIND_FORCE[k])
        foot_x = footfalls[FORCE_LIMB[k]] + (par.stride_length if FORCE_IS_LEADING[k] else 0)
        r = r_h if hind else r_f
        leg = com + r - ca.vertcat(foot_x, 0)  # Eq 4
        length = ca.sqrt(ca.sumsqr(leg))
        rate = ca.dot(leg, com_rate + (r_h_rate if hind else r_f_rate)) / length
        legs.append(leg)
        lengths.append(length)
        rates.append(rate)
        r_list.append(r)
    return legs, lengths, rates, r_list


def _cross(a, b):
    """z-component of the planar cross product a x b."""
    return a[0] * b[1] - a[1] * b[0]


def dynamics(state, force_rate, footfalls, par: ModelParameters):
    """d/dt' of the 16 states: Eq 6, the force rates and the Eq 8 integrands.

    Args:
        state: (16, 1) trunk x', y' [l_B], theta [rad], their rates [l_B / T, rad / T], the
            seven contact forces F' [m g] and the three leading-force integrals [m g T].
        force_rate: (7, 1) F'dot of the seven contacts [m g / T].
        footfalls: (4, 1) trailing footfall positions f_LH, f_RHT, f_LFT, f_RFT [l_B].
        par: the model's inputs (m'_F, l'_Hmax, l'_Fmax, T_hat, D').

    Returns:
        A (16, 1) expression: trunk velocities, accelerations
        x'dd = T_hat^2 (-y_hat + sum F'_k), theta dd = T_hat^2 sum (r'_i x F'_k) / I', the
        force rates, and the leading-contact forces (derivatives of their integrals).
    """
    forces = state[N_TRUNK : N_TRUNK + N_FORCES]
    legs, lengths, _, r_list = _legs(state, footfalls, par)
    total = ca.vertcat(0, -1)
    torque = 0
    for k in range(N_FORCES):
        f_vec = forces[k] * legs[k] / lengths[k]  # Eq 5
        total = total + f_vec
        torque = torque + _cross(r_list[k], f_vec)
    inertia = par.fore_mass * (1 - par.fore_mass)
    acc = par.t_hat**2 * total
    ang_acc = par.t_hat**2 * torque / inertia
    leading = ca.vertcat(*[forces[lead] for _, lead in PAIRS])
    return ca.vertcat(state[3:6], acc, ang_acc, force_rate, leading)


def path_terms(state, footfalls, par: ModelParameters) -> dict[str, ca.SX]:
    """Quantities the path constraints bound, each before relaxation.

    Args:
        state, footfalls, par: as for :func:`dynamics`.

    Returns a dict of expressions with these keys (arrays over the seven forces unless stated):

    Keys:
        power: F' l'dot [m g l_B / T], the operand of Eq 20.
        reach: (l'_max - l') F' >= 0, Eq 7 (relaxed by s_a in Eq 22).
        order: F'_T int_0^t' F'_L <= 0 for the three limb pairs, Eq 8 (relaxed by s_b, Eq 23).
        handover: F'_T F'_L for the three limb pairs, zero unless a limb is loaded through
            both footholds at once (Fig 2F); the NLP adds it to Eq 8's term (deviation 13).
        ventral: r'_F x F'_F (fore), -r'_H x F'_H (hind) >= 0, Eq 10 (relaxed by s_c, Eq 24).
        height: y' of the hip and shoulder >= 0 (2 values), Eq 9.
        grf: sum of left minus right force vectors (2 values), integrand of Eq 16.
    """
    forces = state[N_TRUNK : N_TRUNK + N_FORCES]
    integrals = state[N_TRUNK + N_FORCES :]
    legs, lengths, rates, r_list = _legs(state, footfalls, par)
    power, reach, ventral = [], [], []
    side = ca.vertcat(0, 0)
    for k in range(N_FORCES):
        l_max = par.hind_leg_length if HIND_FORCE[k] else par.fore_leg_length
        f_vec = forces[k] * legs[k] / lengths[k]
        power.append(forces[k] * rates[k])
        reach.append((l_max - lengths[k]) * forces[k])
        sign = -1 if HIND_FORCE[k] else 1
        ventral.append(sign * _cross(r_list[k], f_vec))
        side = side + (f_vec if LEFT[k] else -f_vec)
    order = [forces[trail] * integrals[i] for i, (trail, _) in enumerate(PAIRS)]
    handover = [forces[trail] * forces[lead] for trail, lead in PAIRS]
    _, _, r_f, r_h, _, _ = _attachments(state, par)
    height = ca.vertcat(state[1] + r_h[1], state[1] + r_f[1])
    return {
        "power": ca.vertcat(*power),
        "reach": ca.vertcat(*reach),
        "order": ca.vertcat(*order),
        "handover": ca.vertcat(*handover),
        "ventral": ca.vertcat(*ventral),
        "height": height,
        "grf": side,
    }
