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
from scipy.integrate import trapezoid

from quadgym.trajectory import Trajectory

__all__ = ["CostOfTransport", "cost_of_transport"]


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
        return {**asdict(self), "total": self.total, "force_rate_share": self.force_rate_share}


def cost_of_transport(
    trajectory: Trajectory,
    force_rate_coefficient: float | None = None,
    distance: float | None = None,
) -> CostOfTransport:
    """Cost of transport of ``trajectory`` by trapezoidal quadrature of Eq 17-18 over its samples.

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
    per_limb = trajectory.limb_power
    t = trajectory.time
    positive = trapezoid(np.clip(per_limb, 0.0, None).sum(axis=1), t)
    negative = trapezoid(np.clip(-per_limb, 0.0, None).sum(axis=1), t)
    rate = trapezoid((trajectory.force_rate_or_gradient() ** 2).sum(axis=1), t)
    return CostOfTransport(
        work=float((positive + negative) / d),
        force_rate=float(c1 * rate / d),
        positive_work=float(positive / d),
        negative_work=float(negative / d),
    )
