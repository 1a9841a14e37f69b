"""Eq 6 in NumPy, and forward integration of a trajectory's trunk under its own leg forces.

This is an implementation independent of the optimiser's CasADi model equations
(``quadgym.optim.equations``): the optimiser's solutions are checked by integrating these
equations with SciPy from the solution's initial state, with its force and footfall history,
and comparing trunk trajectories.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import interp1d

from quadgym.trajectory import HIND, Trajectory

__all__ = ["integrate_trunk", "trunk_derivative"]


def trunk_derivative(
    trunk: np.ndarray, force: np.ndarray, foot: np.ndarray, fore_mass: float, t_hat: float
) -> np.ndarray:
    """d/dt' of the trunk state (x', y', theta, x'dot, y'dot, theta dot) by Eq 6.

    Args:
        trunk: (6,) trunk state [l_B, rad, l_B/T, rad/T].
        force: (4,) axial leg forces of LH, RH, LF, RF [m g].
        foot: (4,) fore-aft foot positions on the ground [l_B].
        fore_mass: m'_F; the hip carries 1 - m'_F and I' = m'_F (1 - m'_F).
        t_hat: T sqrt(g / l_B) (Eq 1).
    """
    x, y, th = trunk[:3]
    axis = np.array([np.cos(th), np.sin(th)])
    r = np.where(HIND[:, None], -fore_mass * axis, (1 - fore_mass) * axis)  # Eq 2-3, (4, 2)
    leg = np.array([x, y]) + r - np.stack([foot, np.zeros(4)], axis=1)  # Eq 4
    f_vec = force[:, None] * leg / np.linalg.norm(leg, axis=1, keepdims=True)  # Eq 5
    acc = t_hat**2 * (f_vec.sum(axis=0) - np.array([0.0, 1.0]))
    torque = np.sum(r[:, 0] * f_vec[:, 1] - r[:, 1] * f_vec[:, 0])
    ang = t_hat**2 * torque / (fore_mass * (1 - fore_mass))
    return np.array([trunk[3], trunk[4], trunk[5], acc[0], acc[1], ang])


def integrate_trunk(trajectory: Trajectory, rtol: float = 1e-9, atol: float = 1e-11) -> np.ndarray:
    """(n, 6) trunk states from integrating Eq 6 from the first sample (RK45/DOP853, SciPy).

    Forces and foot positions are interpolated between samples (forces linearly, feet by the
    previous sample, as a foot moves only in swing, when its force is zero).

    Args:
        trajectory: the motion whose forces and feet drive the trunk; its first trunk state is
            the start.
        rtol, atol: SciPy's relative and absolute tolerances (normalised units).

    Returns:
        (n, 6) x', y', theta, x'dot, y'dot, theta dot at the trajectory's sample times
        [l_B, rad, l_B / T, rad / T].

    Raises:
        RuntimeError: if the integration fails.
    """
    m, c = trajectory.morphology, trajectory.condition
    t = trajectory.time
    force = interp1d(t, trajectory.force, axis=0, assume_sorted=True)
    foot = interp1d(t, trajectory.foot, axis=0, kind="previous", assume_sorted=True)
    t_hat = c.t_hat(m)

    def rhs(time, state):
        return trunk_derivative(state, force(time), foot(time), m.fore_mass, t_hat)

    sol = solve_ivp(
        rhs,
        (t[0], t[-1]),
        trajectory.trunk[0],
        method="DOP853",
        t_eval=t,
        rtol=rtol,
        atol=atol,
        max_step=float(np.min(np.diff(t))) * 4,
    )
    if not sol.success:
        raise RuntimeError(f"forward integration failed: {sol.message}")
    return sol.y.T
