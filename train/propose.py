"""Warm starts from a policy: rollout -> steady stride -> footfall pattern -> optimiser guess.

A policy's deterministic rollout at a condition is cut into strides (the env's stride clock);
the proposer takes the completed strides after the first (the first starts from the standing
reset state), starting each at a left-hind touchdown so that the window is one stride in the
optimiser's convention, and turns each into a :class:`quadgym.optim.guess.Guess` with
:func:`quadgym.optim.guess.guess_from_trajectory` (trailing/leading split, footfalls, force
profiles). Several proposals per condition come from rollout seeds, from the different strides of
each rollout and, as perturbations, from rollouts that sample the policy's action distribution
(its exploration noise) instead of taking its mean action.

A policy of 13-entry patterns of any gait (``quadgym/FootfallAsymmetric-v0``) proposes its
patterns themselves instead (:func:`pattern_warm_starts`): its action at the condition's reset
observation, as a stride built from the pattern
(:func:`quadgym.envs.gait_generator.feedforward_stride`), the path the gait templates take
(:mod:`quadgym.train.templates`), because the env's generator does not hold the gallops and the
bound that such a policy may propose: their rollouts fall within the first stride. A
speed-conditioned policy also proposes the patterns it gives at neighbouring speeds
(:func:`neighbour_speeds`), each built at the condition's own speed and stride: a policy fitted
to optima of different gaits on either side of a gait transition interpolates between them
there, and its patterns a little below and above the speed are those gaits themselves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadgym.gait import contact_intervals
from quadgym.optim.guess import Guess, guess_from_trajectory
from quadgym.train.evaluate import PolicyRollout, rollout
from quadgym.trajectory import Trajectory

#: Spacing [U'_H] of the neighbouring speeds whose patterns a speed-conditioned pattern policy
#: also proposes (:func:`neighbour_speeds`).
NEIGHBOUR_STEP = 0.1

__all__ = [
    "NEIGHBOUR_STEP",
    "Proposal",
    "neighbour_speeds",
    "pattern_warm_starts",
    "proposes_patterns",
    "propose",
    "stride_windows",
    "warm_starts",
]


@dataclass(frozen=True)
class Proposal:
    """One warm start: the guess, the stride it came from and the rollout it is part of.

    ``query_speed``: for a pattern policy's proposal, the U'_H of the observation whose mean
    action it is (the condition's own, or a neighbouring speed's); None for a sample or a
    rollout's stride.
    """

    guess: Guess
    stride: Trajectory
    rollout: PolicyRollout
    seed: int
    start: float
    deterministic: bool = True
    query_speed: float | None = None


def stride_windows(trajectory: Trajectory, threshold: float = 0.01, skip: float = 1.0):
    """Start times of one-stride windows that begin at a left-hind touchdown.

    Touchdowns are the threshold crossings of the left hind's force after ``skip`` strides; a
    window [t, t + 1] is returned when it lies inside the trajectory.
    """
    t, f = trajectory.time, trajectory.force[:, 0]
    rising = np.flatnonzero((f[1:] > threshold) & (f[:-1] <= threshold))
    # linear interpolation of the crossing between the two straddling samples
    starts = t[rising] + (threshold - f[rising]) / (f[rising + 1] - f[rising]) * (
        t[rising + 1] - t[rising]
    )
    return [float(s) for s in starts if s >= skip and s + 1.0 <= t[-1] + 1e-9]


def _is_stride(window: Trajectory, threshold: float) -> bool:
    """Every limb has a stance in the window (a proposal needs a full footfall pattern)."""
    return all(contact_intervals(window.time, window.force, threshold))


def propose(
    policy,
    env,
    seeds: list[int],
    normalize=None,
    per_rollout: int = 2,
    threshold: float = 0.01,
    deterministic: bool = True,
) -> list[Proposal]:
    """Proposals from rollouts of ``policy`` in ``env`` under ``seeds``.

    Args:
        policy: an SB3 model (anything with ``predict``).
        env: the (wrapped) quadgym env at the condition.
        seeds: one rollout per seed.
        normalize: the policy's ``VecNormalize`` observation statistics.
        per_rollout: at most this many strides per rollout, the last ones (the steadiest).
        threshold: contact threshold [m g].
        deterministic: mean actions, or samples of the policy's action distribution.

    Returns:
        The proposals, possibly fewer than ``len(seeds) * per_rollout`` (rollouts that fall
        before completing two strides, or strides where a limb never touches down, give none).
    """
    proposals = []
    for seed in seeds:
        summary, trajectory = rollout(
            policy, env, seed, normalize=normalize, deterministic=deterministic
        )
        starts = stride_windows(trajectory, threshold)
        for start in starts[::-1][: max(per_rollout, 0)]:
            window = _resample_window(trajectory, start)
            if not _is_stride(window, threshold):
                continue
            guess = guess_from_trajectory(window, threshold=threshold)
            proposals.append(Proposal(guess, window, summary, seed, start, deterministic))
    return proposals


def warm_starts(policy, env, count: int, normalize=None, threshold: float = 0.01):
    """``count`` proposals: the last stride of the mean-action rollout under seed 0, then the
    last stride of each rollout that samples the policy's actions under seeds 1, 2, ...

    Rollouts that give no proposal are skipped; at most ``3 count`` rollouts are tried, so
    fewer than ``count`` proposals come back from a policy that mostly falls.
    """
    proposals = []
    for seed in range(3 * count):
        if len(proposals) >= count:
            break
        proposals += propose(
            policy,
            env,
            [seed],
            normalize,
            per_rollout=1,
            threshold=threshold,
            deterministic=seed == 0,
        )
    return proposals[:count]


def proposes_patterns(env) -> bool:
    """Whether ``env``'s actions are 13-entry footfall patterns of any gait
    (:class:`~quadgym.envs.gait_generator.AsymmetricFootfallPattern`), which
    :func:`pattern_warm_starts` proposes."""
    from quadgym.envs.gait_generator import AsymmetricFootfallPattern

    return getattr(env.unwrapped, "pattern_type", None) is AsymmetricFootfallPattern


def neighbour_speeds(
    speed: float, low: float, high: float, count: int, step: float = NEIGHBOUR_STEP
) -> list[float]:
    """``count`` speeds around ``speed`` inside [``low``, ``high``]: speed + step,
    speed - step, speed + 2 step, speed - 2 step, ..., skipping those outside the range
    (fewer when the range holds fewer; none when ``step`` is 0)."""
    if step <= 0.0:
        return []
    found, j = [], 1
    while len(found) < count and j * step <= high - low:
        for u in (speed + j * step, speed - j * step):
            if low - 1e-9 <= u <= high + 1e-9 and len(found) < count:
                found.append(round(u, 12))
        j += 1
    return found


def pattern_warm_starts(
    policy, env, count: int, normalize=None, threshold: float = 0.01, neighbours=()
) -> list[Proposal]:
    """``count`` proposals of a footfall-pattern policy as the strides its patterns describe.

    Proposal 0 is the policy's mean action at ``env.reset(seed=0)``; then, one per env of
    ``neighbours`` (the same policy's env at other speeds, e.g. :func:`neighbour_speeds`), the
    mean action at that env's ``reset(seed=0)`` observation; the rest are samples of the
    policy's action distribution at ``env.reset(seed=k)`` (seeded by k). Each action's
    pattern becomes a stride by :func:`~quadgym.envs.gait_generator.feedforward_stride` at
    ``env``'s morphology and condition, and the stride a guess. Each proposal's ``rollout`` is
    the mean-action episode under seed 0: the policy's own cost of transport in simulation.
    """
    from quadgym.envs.gait_generator import feedforward_stride

    summary, _ = rollout(policy, env, 0, normalize=normalize)
    unwrapped = env.unwrapped
    queries = [(env, True), *((other, True) for other in neighbours)][:count]
    queries += [(env, False)] * (count - len(queries))
    proposals = []
    for seed, (query, deterministic) in enumerate(queries):
        obs, _ = query.reset(seed=0 if deterministic else seed)
        if not deterministic:
            policy.set_random_seed(seed)
        x = normalize.normalize_obs(obs[None])[0] if normalize is not None else obs
        action, _ = policy.predict(x, deterministic=deterministic)
        pattern = unwrapped.pattern_type.from_action(np.clip(action, -1.0, 1.0))
        stride = feedforward_stride(pattern, unwrapped.morphology, unwrapped.condition)
        guess = guess_from_trajectory(stride, threshold=threshold)
        speed = query.unwrapped.condition.speed if deterministic else None
        proposals.append(Proposal(guess, stride, summary, seed, 0.0, deterministic, speed))
    return proposals


def _resample_window(trajectory: Trajectory, start: float) -> Trajectory:
    """The stride [start, start + 1] of ``trajectory``, linearly resampled at its step size."""
    t = trajectory.time
    step = float(np.median(np.diff(t)))
    n = int(round(1.0 / step)) + 1
    grid = start + np.linspace(0.0, 1.0, n)

    def at(values, kind="linear"):
        if kind == "previous":
            idx = np.clip(np.searchsorted(t, grid, side="right") - 1, 0, t.size - 1)
            return values[idx]
        return np.stack([np.interp(grid, t, col) for col in values.T], axis=1)

    return Trajectory(
        grid - start,
        at(trajectory.trunk),
        at(trajectory.force),
        at(trajectory.foot, "previous"),
        trajectory.morphology,
        trajectory.condition,
    )
