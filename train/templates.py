"""Warm starts from the gait templates: template -> pattern -> stride trajectory -> guess.

A template (:data:`quadgym.envs.gait_templates.GAIT_TEMPLATES`) becomes the footfall pattern
of the condition (:meth:`GaitTemplate.pattern`: its lags and force shape, the duty factor and
held heights of the condition), that pattern the stride it describes, built directly
(:func:`quadgym.envs.gait_generator.feedforward_stride`: its footfalls and feedforward stance
forces, the trunk level at the held heights moving at D'), and the stride an optimiser guess
by :func:`quadgym.optim.guess.guess_from_trajectory`, the function a policy's rollout stride
goes through (:mod:`quadgym.train.propose`): rotation to the left-hind touchdown at t' = 0,
the trailing/leading contact split, footfalls, force profiles, clipping into the bounds.

The stride is built rather than rolled out in ``quadgym/FootfallAsymmetric-v0``, for every
template alike, because the env's force-profile generator does not hold the gallops and the
bound: started from their own stride's start state (``generator.start_state``), their rollouts
fall within the first stride at the Dalmatian, the Labrador and the Malinois at U'_H 1.2, 2.0
and 2.8 (measured), and the Malinois' trots and walks run 25-65 % above the target speed and
fall within five strides; only at the Dalmatian and the Labrador do the walk, trot and pace run
on (10 strides, speed ratio 0.97-1.24). A fallback to the built stride where a rollout falls
would make the source of a template's guess depend on the generator's tuning; the built stride
has the template's lags and duty factors exactly (to the contact threshold's crossing, under
0.01 T) at any condition, and reaches the optimiser through the same
:func:`~quadgym.optim.guess.guess_from_trajectory` as a policy's stride.

:func:`suited_templates` orders the library for a condition, for a method given fewer solves
than there are templates: the distinct planar gaits first (the pace is the trot and the rotary
gallop the transverse gallop with the forelimbs relabelled, the same optimiser problem), the
singlefoot walk leading them where the condition's duty factor (the templates' own rule,
:func:`~quadgym.envs.gait_templates.duty_factor`) is that of a walk (above 0.5: some limb is
always in stance beside another), last among them otherwise.
"""

from __future__ import annotations

from quadgym.envs.gait_templates import duty_factor, gait_template
from quadgym.morphology import Condition, Morphology
from quadgym.optim.guess import Guess, guess_from_trajectory
from quadgym.optim.job import Job
from quadgym.optim.store import ResultStore, RunDescription

__all__ = ["solve_templates", "suited_templates", "template_guess"]

#: The running templates in order of preference, then the relabelled twins (module docstring).
_RUNS = ("trot", "transverse_gallop", "bound")
_TWINS = ("pace", "rotary_gallop")
#: Duty factors above this are walks (Hildebrand).
WALKING_DUTY_FACTOR = 0.5


def template_guess(
    name: str, morphology: Morphology, condition: Condition, threshold: float = 0.01
) -> Guess:
    """The optimiser guess of the gait template ``name`` at a condition (module docstring).

    Args:
        name: a key of :data:`~quadgym.envs.gait_templates.GAIT_TEMPLATES`.
        morphology, condition: the model and the task.
        threshold: contact force threshold of the trailing/leading split [m g].

    Raises:
        ValueError: for an unknown template name (the message lists the names).
    """
    stride = gait_template(name).stride(morphology, condition)
    return guess_from_trajectory(stride, threshold=threshold)


def suited_templates(morphology: Morphology, condition: Condition) -> list[str]:
    """Every template name, those best suited to the condition first (module docstring)."""
    walk = ["singlefoot_walk"]
    if duty_factor(morphology, condition) > WALKING_DUTY_FACTOR:
        return [*walk, *_RUNS, *_TWINS]
    return [*_RUNS, *walk, *_TWINS]


def solve_templates(job: Job, count: int, jobs: int = 1) -> range:
    """Solve the first ``count`` of :func:`suited_templates` at ``job``'s condition as warm
    starts into ``job.store`` (seed i: the i-th template), resumably; returns their seeds.

    The store's run description lists every suited template in order, so a store of another
    template order is refused.
    """
    from quadgym.optim.multistart import solve_guesses

    names = suited_templates(job.morphology, job.condition)
    description = RunDescription.of(job, method="templates", templates=names)
    ResultStore(job.store).check_run(description)
    names = names[:count]
    done = ResultStore(job.store).completed()
    guesses = {
        i: template_guess(name, job.morphology, job.condition, job.contact_threshold)
        for i, name in enumerate(names)
        if i not in done
    }
    solve_guesses(job, guesses, jobs)
    return range(len(names))
