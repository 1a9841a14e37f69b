"""Checks of an optimiser guess: its conventions and its bounds (warm-start and template tests)."""

import numpy as np
import pytest

from quadgym.optim.equations import FORCE_IS_LEADING, N_FORCES, N_TRUNK
from quadgym.optim.transcription import Bounds, NLPStructure, build_nlp
from quadgym.trajectory import Trajectory


def assert_conventions(guess, stride_length: float) -> None:
    """The optimiser's conventions: x' runs from 0 to D', the left hind touches down at t' = 0
    (in swing at both stride ends), leading contacts start unloaded and trailing ones end so."""
    forces = guess.states[N_TRUNK : N_TRUNK + N_FORCES]
    assert guess.states[0, 0] == 0.0 and guess.states[0, -1] == pytest.approx(stride_length)
    assert forces[0, 0] == forces[0, -1] == 0.0  # left hind in swing at both ends
    assert np.all(forces[FORCE_IS_LEADING, 0] == 0.0)  # leading contacts start unloaded
    assert np.all(forces[~FORCE_IS_LEADING, -1] <= 0.01)  # trailing contacts end unloaded


def assert_within_bounds(guess, stride: Trajectory) -> None:
    """Every state, control and footfall of ``guess`` lies in the optimiser's bounds."""
    m = stride.morphology
    transcription = build_nlp(NLPStructure(2, 1, relaxed=True))
    lbw, ubw = transcription.variable_bounds(
        stride.condition.stride_length, (m.hind_leg_length, m.fore_leg_length), Bounds()
    )
    lo_x, lo_u, lo_f = transcription.unpack(lbw)
    hi_x, hi_u, hi_f = transcription.unpack(ubw)
    assert np.all(guess.states >= lo_x[:, [1]]) and np.all(guess.states <= hi_x[:, [1]])
    assert np.all(guess.controls >= lo_u[:, [0]]) and np.all(guess.controls <= hi_u[:, [0]])
    assert np.all(guess.footfalls >= lo_f) and np.all(guess.footfalls <= hi_f)
