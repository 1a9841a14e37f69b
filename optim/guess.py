"""Initial guesses: the paper's random guesses, and resampling any guess onto a mesh.

A :class:`Guess` is a coarse sampled stride (states and the full 38 controls at a few times,
plus footfalls); ``on_mesh`` interpolates it linearly onto any collocation mesh. Random guesses
follow the paper (Methods, "Implementation"): values at 16 grid points drawn uniformly within
each variable's bounds, except x', which runs linearly from 0 to D'.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optim.mesh import CollocatedStride
from optim.model import N_STATES
from optim.transcription import Bounds, NLPStructure, build_nlp, control_rows

__all__ = ["Guess", "N_CONTROLS_FULL", "random_guess"]

#: Controls of the relaxed problem: F'dot, p, q, s_a, s_b, s_c.
N_CONTROLS_FULL = NLPStructure(2, relaxed=True).n_controls


@dataclass
class Guess:
    """A sampled stride to start the optimiser from.

    Attributes:
        times: (n,) sample times t' in [0, 1], increasing, including 0 and 1.
        states: (16, n) states at those times.
        controls: (38, n) controls of the relaxed problem at those times.
        footfalls: (4,) trailing footfall positions [l_B].
    """

    times: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    footfalls: np.ndarray

    def on_mesh(self, widths: np.ndarray, degree: int, relaxed: bool) -> CollocatedStride:
        """Linear interpolation of the guess onto a mesh (controls cut to the structure's)."""
        n_u = N_CONTROLS_FULL if relaxed else control_rows(False)["q"].stop

        def interp(values):
            return lambda t: np.stack([np.interp(t, self.times, row) for row in values])

        return CollocatedStride.from_samples(
            widths, degree, self.footfalls, interp(self.states), interp(self.controls[:n_u])
        )


def random_guess(
    rng: np.random.Generator,
    stride_length: float,
    leg_lengths: tuple[float, float],
    bounds: Bounds,
    points: int = 16,
) -> Guess:
    """The paper's random guess: uniform within the bounds at ``points`` grid points.

    Bounds are those of :meth:`Transcription.variable_bounds` away from the stride ends; x'
    runs linearly from 0 to D'.
    """
    transcription = build_nlp(NLPStructure(2, 1, relaxed=True))
    lbw, ubw = transcription.variable_bounds(stride_length, leg_lengths, bounds)
    lo_x, lo_u, lo_f = transcription.unpack(lbw)
    hi_x, hi_u, hi_f = transcription.unpack(ubw)
    # Column 1 of the 2-interval, degree-1 mesh is an interior point: no endpoint bounds.
    lo_x, hi_x, lo_u, hi_u = lo_x[:, 1], hi_x[:, 1], lo_u[:, 0], hi_u[:, 0]
    times = np.linspace(0.0, 1.0, points)
    states = rng.uniform(lo_x[:, None], hi_x[:, None], size=(N_STATES, points))
    states[0] = stride_length * times
    controls = rng.uniform(lo_u[:, None], hi_u[:, None], size=(lo_u.size, points))
    footfalls = rng.uniform(lo_f, hi_f)
    return Guess(times, states, controls, footfalls)
