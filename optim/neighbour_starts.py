"""Continuation over speeds: warm starts from the optima of a neighbouring speed.

A sweep over speeds can start each speed from the optimum of the speed beside it. Its stride
is carried over by :func:`stretched`: every fore-aft length (COM position and velocity, feet)
scaled by the ratio of the stride lengths D', so that the stride covers the new D' in one
period with the same footfall timing, forces and pitch; :func:`~quadgym.optim.guess.
guess_from_trajectory` then makes it an optimiser guess, as it does a policy's stride.

:func:`continuation_sources` ranks a neighbour's solves as sources: its valid re-solves on the
polishing mesh by J_tot (Eq 19), then its other valid solves on the multistart mesh by J_tot.
:func:`continuation_seeds` splits a speed's K guesses between the two sweeps: the even guess
indices 0, 2, 4, ... continue the upward sweep (from the speed below), the odd ones the
downward sweep (from the speed above), so that a larger K keeps the guesses of a smaller one.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from quadgym.morphology import Condition
from quadgym.optim.guess import Guess, guess_from_trajectory
from quadgym.optim.record import SolveRecord
from quadgym.optim.solution_file import load_trajectory
from quadgym.optim.store import ResultStore
from quadgym.optim.transcription import Bounds
from quadgym.trajectory import Trajectory

__all__ = ["continuation_guess", "continuation_seeds", "continuation_sources", "stretched"]


def stretched(trajectory: Trajectory, condition: Condition) -> Trajectory:
    """``trajectory`` at ``condition``: fore-aft COM position x' and velocity x'dot and the foot
    positions [l_B] scaled by D'_new / D'_old; time [T], heights, pitch and forces kept."""
    ratio = condition.stride_length / trajectory.condition.stride_length
    trunk = trajectory.trunk.copy()
    trunk[:, [0, 3]] *= ratio
    return Trajectory(
        trajectory.time,
        trunk,
        trajectory.force,
        trajectory.foot * ratio,
        trajectory.morphology,
        condition,
    )


def continuation_seeds(warm: int, upward: bool) -> list[int]:
    """The guess indices of one sweep among a speed's ``warm`` guesses (module docstring)."""
    return list(range(0 if upward else 1, warm, 2))


def continuation_sources(
    store: str | Path, seeds: Iterable[int], polished: dict[int, SolveRecord]
) -> list[Path]:
    """Solution files of the valid solves of ``seeds`` in ``store``, best first.

    Args:
        store: the neighbour's results store.
        seeds: the solves that may serve (one sweep's, or all of them).
        polished: their polished re-solves, by seed (those polished).

    Returns:
        The valid polished re-solves by J_tot, then the other valid multistart solves by
        J_tot.
    """
    seeds = set(seeds)
    again = sorted(
        (r for s, r in polished.items() if s in seeds and r.valid),
        key=lambda r: r.cost_of_transport,
    )
    used = {r.seed for r in again}
    coarse = sorted(
        (r for r in ResultStore(store).records() if r.seed in seeds - used and r.valid),
        key=lambda r: r.cost_of_transport,
    )
    return [ResultStore(store).store_of(r).solution_path(r.seed) for r in again + coarse]


def continuation_guess(
    solution: Path, condition: Condition, bounds: Bounds, threshold: float = 0.01
) -> Guess:
    """The optimiser guess at ``condition`` from a stored solution of a neighbouring speed.

    Args:
        solution: a solution file (``solves/`` or ``polished/guess_*.npz``) of the neighbour.
        condition: the speed to solve (its D').
        bounds: the optimiser's variable bounds.
        threshold: contact force threshold of the trailing/leading split [m g].
    """
    trajectory = stretched(load_trajectory(solution), condition)
    return guess_from_trajectory(trajectory, bounds=bounds, threshold=threshold)
