"""From a collocated stride to the shared trajectory type.

The seven contact forces become four limb forces: each non-reference limb acts through its
trailing contact f_T until its leading contact f_L = f_T + D' takes over (Eq 8 allows no
overlap), so the limb force is F_T + F_L and its foot is at f_T or f_L, whichever carries the
larger force.
"""

from __future__ import annotations

import numpy as np

from optim.mesh import CollocatedStride
from optim.model import FORCE_IS_LEADING, FORCE_LIMB, N_FORCES, N_TRUNK
from optim.transcription import control_rows
from quadgym.morphology import Condition, Morphology
from quadgym.trajectory import Trajectory

__all__ = ["limb_forces", "to_trajectory"]


def limb_forces(
    contact_forces: np.ndarray, footfalls: np.ndarray, stride_length: float
) -> tuple[np.ndarray, np.ndarray]:
    """(n, 4) limb forces and foot positions from (7, n) contact forces."""
    n = contact_forces.shape[1]
    force = np.zeros((n, 4))
    foot = np.repeat(np.asarray(footfalls, dtype=float)[None, :], n, axis=0)
    for limb in range(4):
        idx = np.flatnonzero(FORCE_LIMB == limb)
        force[:, limb] = contact_forces[idx].sum(axis=0)
        if idx.size == 2:
            trailing, leading = idx[~FORCE_IS_LEADING[idx]][0], idx[FORCE_IS_LEADING[idx]][0]
            on_leading = contact_forces[leading] > contact_forces[trailing]
            foot[on_leading, limb] += stride_length
    return force, foot


def to_trajectory(
    stride: CollocatedStride, morphology: Morphology, condition: Condition, per_interval: int = 16
) -> Trajectory:
    """Sample ``stride`` densely (``per_interval`` points per mesh interval) as a Trajectory."""
    t = stride.dense_times(per_interval)
    states = stride.sample_states(t)
    rates = stride.sample_controls(t)[control_rows(False)["force_rate"]]
    contact = np.clip(states[N_TRUNK : N_TRUNK + N_FORCES], 0.0, None)
    force, foot = limb_forces(contact, stride.footfalls, condition.stride_length)
    limb_rate = np.zeros_like(force)
    np.add.at(limb_rate.T, FORCE_LIMB, rates)
    return Trajectory(
        time=t,
        trunk=states[:N_TRUNK].T,
        force=force,
        foot=foot,
        morphology=morphology,
        condition=condition,
        force_rate=limb_rate,
    )
