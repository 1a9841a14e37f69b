"""The seeded random guess of a body at a condition, as the multistart draws it (solve tests)."""

import numpy as np

from quadgym.morphology import Condition, Morphology
from quadgym.optim.guess import Guess, random_guess
from quadgym.optim.transcription import Bounds


def seeded_guess(morphology: Morphology, condition: Condition, seed: int) -> Guess:
    """The random guess of ``seed`` within the default bounds, for ``morphology``'s legs and
    trunk at ``condition``'s stride length."""
    return random_guess(
        np.random.default_rng(seed),
        condition.stride_length,
        (morphology.hind_leg_length, morphology.fore_leg_length),
        Bounds(),
        trunk=morphology.trunk,
    )
