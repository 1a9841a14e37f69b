"""The env's own periodic orbit of an open-loop stride, found by shooting, and its stability.

An open-loop replay (:class:`~quadgym.envs.open_loop.OpenLoop`: forces and touchdown offsets
as fixed functions of time) started at its trajectory's first state drifts, because the env's
leg rules and the optimiser's collocation differ by their discretisation and because the
periodic gait is unstable. :func:`periodic_orbit` finds the start state whose stride, replayed
open loop in the env, returns to itself: the unknowns are the trunk state (y', theta, x'dot,
y'dot, theta dot) and the fore-aft positions, relative to the trunk, of the feet planted at
t' = 0; the residual is their change over one stride (single shooting, solved by
:func:`scipy.optimize.least_squares`). Speed is free: the orbit travels its own distance per
stride, close to D' when the trajectory is an optimum at the env's condition.

The Floquet multipliers (eigenvalues of the stride map's Jacobian at the orbit, by central
differences) tell how a perturbation grows per stride: a multiplier of modulus > 1 makes the
open-loop gait unstable, so a replay from the orbit holds only until round-off has grown to
the size of the motion. The Labrador trot of ``tests/data/labrador_trot.npz`` has the moduli
3.3, 3.3, 1.9, 0.5, 0.3, 0, 0 (the two zeros: the planted feet, which the replay re-places at
each touchdown).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from quadgym.envs.open_loop import OpenLoop

__all__ = ["NoPeriodicOrbit", "PeriodicOrbit", "periodic_orbit"]


@dataclass(frozen=True)
class PeriodicOrbit:
    """A start state of an open-loop replay that one stride maps back onto itself.

    Attributes:
        options: ``env.reset`` options of the start state (see QuadrupedEnv's Starting state).
        residual: max |change over one stride| of the shooting unknowns (normalised units).
        distance: fore-aft distance of one stride from the orbit [l_B].
        multipliers: Floquet multipliers, by decreasing modulus (complex).
    """

    options: dict
    residual: float
    distance: float
    multipliers: np.ndarray

    @property
    def moduli(self) -> np.ndarray:
        """The multipliers' moduli: growth factors of a perturbation per stride."""
        return np.abs(self.multipliers)

    @property
    def stable(self) -> bool:
        """Whether every multiplier has modulus < 1 (perturbations decay stride by stride)."""
        return bool(self.moduli.max() < 1.0)


def periodic_orbit(replay: OpenLoop, tolerance: float = 1e-10, step: float = 1e-6):
    """Shoot for the start state of ``replay``'s stride that one stride maps onto itself.

    Args:
        replay: the open-loop replay; its trajectory's first state is the initial guess, and
            the limbs loaded above the contact threshold there stay planted at the start.
        tolerance: required max |residual| (normalised units).
        step: central-difference step for the multipliers (and relative step of the solver's
            finite-difference Jacobian).

    Returns:
        The :class:`PeriodicOrbit`.

    Raises:
        NoPeriodicOrbit: (a ``RuntimeError``) if the solver ends with a residual above
            ``tolerance`` (e.g. the stride falls from every start state it tries).
    """
    env, initial = replay.env, replay.reset_options()
    planted = initial["contact"]
    x0 = float(initial["trunk"][0])

    def options(z: np.ndarray) -> dict:
        trunk, foot = initial["trunk"].copy(), initial["foot"].copy()
        trunk[1:], foot[planted] = z[:5], x0 + z[5:]
        return {**initial, "trunk": trunk, "foot": foot}

    def stride_map(z: np.ndarray) -> tuple[np.ndarray, float]:
        if not replay.run(1, options(z)):  # fell before completing the stride
            raise _Fell
        s = env.trunk_state()
        return np.concatenate([s[1:], env.foot_positions()[planted] - s[0]]), float(s[0]) - x0

    def residual(z: np.ndarray) -> np.ndarray:
        try:
            return stride_map(z)[0] - z
        except _Fell:
            return np.full(z.size, 10.0)  # far from periodic: pushes the solver back

    z0 = np.concatenate([initial["trunk"][1:], initial["foot"][planted] - x0])
    found = least_squares(residual, z0, diff_step=step, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    worst = float(np.abs(found.fun).max())
    if not worst <= tolerance:
        raise NoPeriodicOrbit(
            f"no periodic orbit found: max |residual| {worst:.2e} > tolerance {tolerance:.0e}"
        )
    z = found.x
    jacobian = np.column_stack(
        [
            (stride_map(z + step * e)[0] - stride_map(z - step * e)[0]) / (2 * step)
            for e in np.eye(z.size)
        ]
    )
    multipliers = np.linalg.eigvals(jacobian)
    multipliers = multipliers[np.argsort(-np.abs(multipliers))]
    return PeriodicOrbit(options(z), worst, stride_map(z)[1], multipliers)


class NoPeriodicOrbit(RuntimeError):
    """:func:`periodic_orbit` found no start state that one stride maps onto itself."""


class _Fell(Exception):
    """The stride terminated (the trunk fell) before completing."""
