"""Eq 7 on the leg's length itself: the overlength of loaded legs, reported with every solve."""

from pathlib import Path

import numpy as np
import pytest

from quadgym import Condition, Morphology
from quadgym.optim.equations import FORCE_IS_LEADING, FORCE_LIMB, N_TRUNK
from quadgym.optim.solution_file import load_stride, read_metadata
from quadgym.optim.stride_trajectory import (
    OVERLENGTH_FORCE,
    PER_INTERVAL,
    contact_trajectories,
    loaded_overlength,
)

DATA = Path(__file__).parent / "data"


def _problem(name: str):
    path = DATA / name
    meta = read_metadata(path)
    return load_stride(path), Morphology(**meta["morphology"]), Condition(**meta["condition"])


def _by_hand(stride, morphology: Morphology, condition: Condition, force: float) -> float:
    """The same figure from the densely sampled trunk states and the footholds, with the hip
    and shoulder placed on the trunk axis by hand (Fig 1: the COM divides the trunk in the
    ratio of the masses, l_B = 1)."""
    states = stride.sample_states(stride.dense_times(PER_INTERVAL))
    x, y, pitch = states[:3]
    hip_offset = morphology.fore_mass  # the hip lies m'_F l_B behind the COM
    shoulder_offset = 1.0 - morphology.fore_mass
    worst = 0.0
    for k in range(FORCE_LIMB.size):
        limb = FORCE_LIMB[k]
        hind = limb < 2
        offset = -hip_offset if hind else shoulder_offset
        foot = stride.footfalls[limb] + FORCE_IS_LEADING[k] * condition.stride_length
        length = np.hypot(x + offset * np.cos(pitch) - foot, y + offset * np.sin(pitch))
        max_length = morphology.hind_leg_length if hind else morphology.fore_leg_length
        loaded = states[N_TRUNK + k] >= force
        worst = max(worst, float(np.max(length[loaded] / max_length - 1.0, initial=0.0)))
    return worst


@pytest.mark.parametrize("name", ["dalmatian_singlefoot.npz", "labrador_trot.npz"])
def test_overlength_agrees_with_a_hand_computation(name):
    stride, morphology, condition = _problem(name)
    figure = loaded_overlength(contact_trajectories(stride, morphology, condition))
    assert figure == pytest.approx(_by_hand(stride, morphology, condition, OVERLENGTH_FORCE))
    assert figure > 0.0  # both stored optima push a little while over length


def test_the_running_optimum_is_over_length_at_low_force_and_not_under_load():
    """The relaxed Eq 7 lets a leg push a little while too long only where it carries little."""
    stride, morphology, condition = _problem("labrador_trot.npz")
    assert loaded_overlength(contact_trajectories(stride, morphology, condition)) > 1e-3
    assert loaded_overlength(contact_trajectories(stride, morphology, condition), force=0.5) == 0.0


def test_a_stretched_body_raises_the_overlength():
    stride, morphology, condition = _problem("dalmatian_singlefoot.npz")
    base = loaded_overlength(contact_trajectories(stride, morphology, condition))
    shorter = Morphology(
        morphology.fore_mass, 0.9 * morphology.hind_leg_length, 0.9 * morphology.fore_leg_length
    )
    assert loaded_overlength(contact_trajectories(stride, shorter, condition)) > base + 0.05
