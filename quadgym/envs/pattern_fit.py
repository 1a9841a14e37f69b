"""The footfall pattern a stride trajectory shows: the inverse of
:func:`~quadgym.envs.gait_generator.feedforward_stride`.

:func:`pattern_from_trajectory` reads an
:class:`~quadgym.envs.gait_generator.AsymmetricFootfallPattern` off one stride (an optimum,
a rollout's stride, or a stride the generator built): per limb its touchdown phase and duty
factor, per pair its touchdown offset, held height and stance force shape. Each limb's stance
is found as :mod:`quadgym.gait` finds it (the force above a contact threshold, its longest
stance if several), and its stance force is fitted with the generator's model

    F'(tau) = a sin(pi tau) + b (3 sin(pi tau) cos^2(pi tau) - sin(pi tau)),

linear least squares in (a, b), whose hump weight is w = b / a
(:func:`~quadgym.envs.gait_generator.stance_shape` with amplitude a). The model's force
crosses the threshold a little after its touchdown and before its lift-off, so the crossings
alone would read each duty factor short (by up to about 0.01 at the default 0.01 m g, most
for the lighter hind pair in slow trots): the touchdown and duty factor are the model's,
placed so that its threshold crossings are the observed ones. So a stride built from a
pattern reads back as that pattern, and on an optimum the touchdowns are
:mod:`quadgym.gait`'s moved earlier by the fitted model's onset, and the duty factors longer,
each by a few thousandths of the stride (``tests/test_pattern_fit.py`` holds the stored trot
and walk optima to :mod:`quadgym.gait`'s reading within 0.01).

Every value is clipped into its :data:`~quadgym.envs.gait_generator.ASYMMETRIC_ACTION`
range (lags wrapped into [0, 1)), as an optimum can lie outside the ranges the env's actions
span: e.g. the stored Labrador trot's stance forces are more peaked than a sin (fitted w
-0.06 hind, -0.04 fore), read as w = 0; a duty factor of 0.2 would read as 0.25.
Units are the paper's normalised ones: lengths [l_B], time [T], forces [m g].
"""

from __future__ import annotations

import math

import numpy as np

from quadgym.envs.gait_generator import ASYMMETRIC_ACTION, AsymmetricFootfallPattern
from quadgym.gait import contact_intervals, longest_stance, stance_samples
from quadgym.trajectory import LIMBS, Trajectory

__all__ = ["pattern_from_trajectory"]

#: Fixed-point iterations that place the model stance so its threshold crossings are the
#: observed ones (the onset changes by less than 1e-6 T after the second).
_ONSET_ITERATIONS = 4

#: Largest onset, as a fraction of the stance between the threshold crossings: a fit whose
#: force rises so slowly that its onset would be longer is not a stance of the model.
_ONSET_MAX = 0.25


def _stance_fit(phase, force, on, length, threshold):
    """(touchdown phase in [0, 1), duty factor, a, b) of one limb's stance model whose
    threshold crossings are ``on`` and ``on + length`` [T] (module docstring)."""
    onset = 0.0
    for _ in range(_ONSET_ITERATIONS):
        touchdown, duty = (on - onset) % 1.0, length + 2.0 * onset
        elapsed = (phase - touchdown) % 1.0
        inside = elapsed < duty
        angle = math.pi * elapsed[inside] / duty
        single = np.sin(angle)
        basis = np.column_stack([single, 3.0 * single * np.cos(angle) ** 2 - single])
        (a, b), *_ = np.linalg.lstsq(basis, force[inside], rcond=None)
        # near touchdown a s(tau) = (a + 2 b) pi tau + O(tau^3): the threshold's delay
        slope = math.pi * (a + 2.0 * b) / duty  # [m g / T]
        onset = min(threshold / slope, _ONSET_MAX * length) if slope > 0 else 0.0
    touchdown, duty = (on - onset) % 1.0, length + 2.0 * onset
    return touchdown, duty, float(a), float(b)


def _clipped(name: str, value: float) -> float:
    """``value`` clipped into the range of the :data:`ASYMMETRIC_ACTION` entry ``name``
    (a periodic one wrapped)."""
    entry = ASYMMETRIC_ACTION.entries[ASYMMETRIC_ACTION.names.index(name)]
    if entry.periodic:
        span = entry.high - entry.low
        value = entry.low + (value - entry.low) % span
        return entry.low if value >= entry.high else float(value)  # -1e-17 % 1 is 1.0
    return float(min(max(value, entry.low), entry.high))


def pattern_from_trajectory(
    trajectory: Trajectory, threshold: float = 0.01
) -> AsymmetricFootfallPattern:
    """The footfall pattern of one stride: inverts
    :func:`~quadgym.envs.gait_generator.feedforward_stride` (module docstring).

    Per limb, its longest stance at ``threshold`` (:func:`quadgym.gait.contact_intervals`)
    is fitted with the stance force model, which gives the touchdown phase, the duty factor
    and the hump weight w. Then:

    - lags, relative to the left hind's touchdown, as labelled (no left/right relabelling,
      unlike :func:`quadgym.gait.phase_lags`): HL = RH - LH, PL = LF - LH, FL = RF - LF,
      mod 1 [T];
    - duty factors: each limb's model stance / T;
    - offsets: foot position minus (hip or shoulder fore-aft position at touchdown
      + D' beta_i / 2), the generator's touchdown rule solved for its offset with the clipped
      duty factor beta_i, D' = ``condition.stride_length``, averaged over the pair [l_B];
    - heights: hip (shoulder) height averaged over each stance's samples, then over the
      pair, / l'_Hmax (l'_Fmax);
    - hump weights: w = b / a of each stance's fit, averaged over the pair.

    Each value is clipped into its :data:`~quadgym.envs.gait_generator.ASYMMETRIC_ACTION`
    range. A stride that :func:`~quadgym.envs.gait_generator.feedforward_stride` built from a
    pattern reads back as that pattern: at 801 samples a stride, within 1e-4 in lags, 2e-4 in
    duty factors, 5e-4 in offsets and hump weights and 1e-6 in heights
    (``tests/test_pattern_fit.py``).

    Args:
        trajectory: one stride; its time span is the stride, every signal periodic over it
            (the trunk's x' advanced by the stride's distance).
        threshold: contact threshold on the axial force, > 0 [m g].

    Raises:
        ValueError: naming the limb, if a limb is never in stance or never lifts off; or for
            a threshold <= 0.
    """
    time, force = trajectory.time, trajectory.force
    intervals = contact_intervals(time, force, threshold)
    phase = (time - time[0]) / (time[-1] - time[0])
    attachment = trajectory.attachment  # (n, 4, 2)
    distance = trajectory.distance
    stride_length = trajectory.condition.stride_length
    morphology = trajectory.morphology

    touchdowns, duties, humps, foot_ahead, heights = [], [], [], [], []
    for j, name in enumerate(LIMBS):
        stance = longest_stance(intervals[j])
        if stance is None:
            raise ValueError(f"limb {name} is never in stance (force <= {threshold} m g)")
        on, off = stance
        length = off - on if off - on >= 1.0 else (off - on) % 1.0
        if length >= 1.0:
            raise ValueError(f"limb {name} never lifts off (force > {threshold} m g)")
        touchdown, duty, a, b = _stance_fit(phase[:-1], force[:-1, j], on, length, threshold)
        samples = stance_samples(time, (touchdown, (touchdown + duty) % 1.0))
        # a sample before the touchdown within this stride shows the stance begun a stride
        # earlier, whose foot and hip are one stride's distance behind
        wrapped = phase[samples] < touchdown
        foot = float(np.median(trajectory.foot[samples, j] + distance * wrapped))
        hip = float(np.interp(touchdown, phase, attachment[:, j, 0]))
        touchdowns.append(touchdown)
        duties.append(_clipped(f"duty_{name}", duty))
        humps.append(b / a if a > 0 else (1.0 if b > 0 else 0.0))
        foot_ahead.append(foot - hip - stride_length * duties[-1] / 2.0)
        heights.append(float(attachment[samples, j, 1].mean()))

    lh, rh, lf, rf = touchdowns
    values = {
        "hind_lag": rh - lh,
        "pair_lag": lf - lh,
        "fore_lag": rf - lf,
        **{f"duty_{name}": d for name, d in zip(LIMBS, duties, strict=True)},
    }
    for pair, limbs, leg in (
        ("hind", slice(0, 2), morphology.hind_leg_length),
        ("fore", slice(2, 4), morphology.fore_leg_length),
    ):
        values[f"offset_{pair}"] = float(np.mean(foot_ahead[limbs]))
        values[f"height_{pair}"] = float(np.mean(heights[limbs])) / leg
        values[f"hump_{pair}"] = float(np.mean(humps[limbs]))
    return AsymmetricFootfallPattern(**{k: _clipped(k, v) for k, v in values.items()})
