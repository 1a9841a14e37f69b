"""The cost of transport of a trajectory: limb work plus a force-rate penalty (Eq 17-19).

Evaluated numerically on a sampled :class:`~quadgym.trajectory.Trajectory`, so that the
optimiser's validation, the environment's reward and the comparisons score every gait the same
way. In normalised units (lengths l_B, time T, forces m g) Eq 19 reads

    J_tot = (1 / D') integral_0^1 sum_limbs ( |F' l'dot| + c'_1 (dF'/dt')^2 ) dt'

where D' is the distance travelled (the stride length for one stride).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from quadgym.trajectory import Trajectory

__all__ = ["CostOfTransport", "cost_of_transport", "linear_force_rate", "trapezoid_abs"]


@dataclass(frozen=True)
class CostOfTransport:
    """Parts of the cost of transport, each per body weight and distance (dimensionless).

    Attributes:
        work: J_w / (m g D), combined positive and negative limb work (Eq 17).
        force_rate: J_r / (m g D), the force-rate penalty (Eq 18).
        positive_work: positive part of ``work``.
        negative_work: negative part of ``work`` (reported as a positive number).
    """

    work: float
    force_rate: float
    positive_work: float
    negative_work: float

    @property
    def total(self) -> float:
        """J_tot = (J_w + J_r) / (m g D) (Eq 19)."""
        return self.work + self.force_rate

    @property
    def force_rate_share(self) -> float:
        """Fraction of J_tot due to the force-rate penalty (paper: 12/24/33 % for Fig 3-4)."""
        return self.force_rate / self.total if self.total > 0 else 0.0

    def as_dict(self) -> dict[str, float]:
        """The parts, J_tot as ``cost_of_transport`` and the force-rate share (docs/names.md)."""
        return {
            **asdict(self),
            "cost_of_transport": self.total,
            "force_rate_share": self.force_rate_share,
        }

    def __add__(self, other: CostOfTransport) -> CostOfTransport:
        """The cost of two sets of contacts that together make one motion over one distance
        (Eq 17-18 sum over contacts)."""
        return CostOfTransport(
            self.work + other.work,
            self.force_rate + other.force_rate,
            self.positive_work + other.positive_work,
            self.negative_work + other.negative_work,
        )


def trapezoid_abs(dt, power_start, power_end) -> float:
    """The trapezoid rule on sum_limbs |v| over intervals; with v = F' l'dot, the limb work.

    Args:
        dt: interval durations [T], shape (k,) or a scalar for one interval.
        power_start, power_end: (k, 4) or (4,) values at each interval's start and end, e.g.
            limb power F' l'dot [m g l_B / T], giving work [m g l_B] (Eq 17).
    """
    return float(np.sum(0.5 * (np.abs(power_start) + np.abs(power_end)).T * dt))


def linear_force_rate(dt, force_start, force_end) -> float:
    """Integral of sum_limbs (dF'/dt')^2 for forces linear on each interval (Eq 18 without c'_1).

    Exact for the piecewise-linear interpolant of the samples: (F'_end - F'_start)^2 / dt per
    interval and limb [(m g)^2 / T].

    Args:
        dt: interval durations [T], shape (k,) or a scalar for one interval.
        force_start, force_end: (k, 4) or (4,) axial forces at each interval's start and end
            [m g].
    """
    return float(np.sum((np.subtract(force_end, force_start) ** 2).T / dt))


def cost_of_transport(
    trajectory: Trajectory,
    force_rate_coefficient: float | None = None,
    distance: float | None = None,
) -> CostOfTransport:
    """Cost of transport of ``trajectory`` by quadrature of Eq 17-18 over its samples.

    Work is the trapezoid rule on |F' l'dot| (:func:`trapezoid_abs`). The force-rate integral
    is the trapezoid rule on the stored rate squared when the trajectory has one (optimiser
    solutions, whose rate is a control), else that of the piecewise-linear interpolant of the
    sampled forces (:func:`linear_force_rate`; environment rollouts, whose forces are exactly
    piecewise linear), so the environment's per-step reward and this function agree.

    Args:
        trajectory: the sampled motion; sample densely, since |F l'dot| has kinks.
        force_rate_coefficient: c'_1 [l_B T / (m g)]; default: the trajectory's condition.
        distance: D' to divide by [l_B]; default: the distance the COM travelled.
    """
    c1 = (
        trajectory.condition.force_rate_coefficient(trajectory.morphology)
        if force_rate_coefficient is None
        else force_rate_coefficient
    )
    d = trajectory.distance if distance is None else distance
    if not d > 0:
        raise ValueError(f"distance must be positive to define a cost of transport, got {d}")
    p = trajectory.limb_power
    dt = np.diff(trajectory.time)
    positive = trapezoid_abs(dt, np.clip(p[:-1], 0.0, None), np.clip(p[1:], 0.0, None))
    negative = trapezoid_abs(dt, np.clip(p[:-1], None, 0.0), np.clip(p[1:], None, 0.0))
    if trajectory.force_rate is None:
        rate = linear_force_rate(dt, trajectory.force[:-1], trajectory.force[1:])
    else:
        r2 = trajectory.force_rate**2
        rate = trapezoid_abs(dt, r2[:-1], r2[1:])
    return CostOfTransport(
        work=float((positive + negative) / d),
        force_rate=float(c1 * rate / d),
        positive_work=float(positive / d),
        negative_work=float(negative / d),
    )
