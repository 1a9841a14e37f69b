"""The default search at one condition: a portfolio of methods, each answer with its agreement.

Random multistart (the paper's method) maps many guesses into a few basins at some conditions
(docs: benchmarks, "Search at held-out conditions"). :func:`find_optimal_gait` therefore solves,
beside the seeded random guesses, the warm starts of two methods that carry a footfall pattern:

- ``templates``: the gait templates (:mod:`quadgym.train.templates`), those suited to the
  condition first;
- ``proposer``: a shipped policy's warm starts (:func:`quadgym.train.compare.proposer_warm_starts`):
  the preset's own policy where it was trained at the condition, otherwise the general proposer
  (:func:`quadgym.train.policies.default_policy`) wherever the body and speed lie in its ranges.

A method that cannot propose at a condition (a body or speed outside every policy's ranges, the
``env`` or ``train`` extra not installed) proposes nothing and its summary entry says why. The
answer is the best valid optimum over every method
(:func:`quadgym.optim.gait_search.search_gait`), and the summary names the methods that came
within 1 % of it (``agreement``), so that a lone answer is visible as one.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from quadgym.checks import check_count
from quadgym.morphology import Condition, Morphology, preset
from quadgym.optim.gait_search import RANDOM, GaitSearch, check_search, search_gait
from quadgym.optim.guess import Guess
from quadgym.optim.polish import POLISH_INTERVALS
from quadgym.optim.solve import SolverSettings
from quadgym.optim.validate import Tolerances

__all__ = [
    "METHODS",
    "PROPOSALS",
    "TEMPLATES",
    "check_portfolio",
    "find_optimal_gait",
    "portfolio_warm_starts",
    "proposer_guesses",
    "template_guesses",
]

#: The methods of the default search.
METHODS = (RANDOM, "proposer", "templates")
#: Gait templates solved by default: every template of the library.
TEMPLATES = 6
#: Proposer warm starts solved by default.
PROPOSALS = 3


def template_guesses(
    morphology: Morphology, condition: Condition, count: int, threshold: float = 0.01
) -> list[Guess]:
    """The first ``count`` gait templates suited to the condition, as optimiser guesses
    (:func:`quadgym.train.templates.suited_templates`,
    :func:`~quadgym.train.templates.template_guess`).

    Raises:
        ImportError: without the ``env`` extra (the templates' strides are built by the env's
            gait generator).
    """
    from quadgym.train.templates import suited_templates, template_guess

    names = suited_templates(morphology, condition)[:count]
    return [template_guess(name, morphology, condition, threshold) for name in names]


def proposer_guesses(morphology: Morphology, condition: Condition, count: int) -> list[Guess]:
    """``count`` warm starts of the shipped policy that applies at the condition.

    Raises:
        ValueError: where no shipped policy covers the body or speed (the message says which
            range).
        ImportError: without the ``train`` extra.
    """
    from quadgym.train.compare import proposer_warm_starts
    from quadgym.train.policies import default_policy

    folder = default_policy(morphology, condition)
    starts = proposer_warm_starts([folder], morphology, condition, count)
    return [p.guess for p in starts.proposals]


def portfolio_warm_starts(
    morphology: Morphology,
    condition: Condition,
    methods: Sequence[str] = METHODS,
    templates: int = TEMPLATES,
    proposals: int = PROPOSALS,
    threshold: float = 0.01,
) -> tuple[dict[str, list[Guess]], dict[str, str]]:
    """The warm starts of the non-random ``methods`` at a condition, and a note per method.

    Returns:
        (method -> guesses, method -> note); a method that cannot propose here has no guesses
        and a note saying why.

    Raises:
        ValueError: for an unknown method or none (the message lists :data:`METHODS`), or a
            count out of range (:func:`check_portfolio`).
    """
    check_portfolio(methods, templates, proposals)
    makers = {
        "templates": lambda: template_guesses(morphology, condition, templates, threshold),
        "proposer": lambda: proposer_guesses(morphology, condition, proposals),
    }
    guesses: dict[str, list[Guess]] = {}
    notes: dict[str, str] = {}
    for method in methods:
        if method == RANDOM:
            continue
        try:
            guesses[method] = makers[method]()
        except ImportError as error:
            guesses[method], notes[method] = [], f"not installed: {error.name}"
        except ValueError as error:
            guesses[method], notes[method] = [], str(error)
    return guesses, notes


def check_portfolio(
    methods: Sequence[str], templates: int = TEMPLATES, proposals: int = PROPOSALS
) -> None:
    """Refuse ``methods`` that are not a non-empty subset of :data:`METHODS`, ``templates``
    outside 0 to :data:`TEMPLATES` or ``proposals`` < 0.

    Raises:
        ValueError: naming the parameter and its allowed values.
    """
    if not methods or any(m not in METHODS for m in methods):
        raise ValueError(
            f"methods must be among {list(METHODS)} (at least one), got {list(methods)}"
        )
    if not (isinstance(templates, int) and 0 <= templates <= TEMPLATES):
        raise ValueError(
            f"templates must be an integer in [0, {TEMPLATES}] (the gait templates), "
            f"got {templates!r}"
        )
    check_count("proposals", proposals, 0)


def find_optimal_gait(
    morphology: Morphology | str = "dalmatian",
    condition: Condition | None = None,
    *,
    guesses: int = 8,
    methods: Sequence[str] = METHODS,
    templates: int = TEMPLATES,
    proposals: int = PROPOSALS,
    polish: int = 5,
    polish_intervals: int = POLISH_INTERVALS,
    seed: int = 0,
    out: str | Path = "runs/dalmatian",
    jobs: int | None = None,
    settings: SolverSettings | None = None,
    tolerances: Tolerances | None = None,
    contact_threshold: float = 0.01,
    progress: bool = True,
) -> GaitSearch:
    """Find the energetically optimal gait of a quadruped at one condition with every method.

    ``quadgym solve`` runs this. The random multistart of ``guesses`` seeded guesses, the first
    ``templates`` gait templates and ``proposals`` proposer warm starts
    (:func:`portfolio_warm_starts`) are solved, the best of each polished, and the optimum is
    the best valid solve over all of them (:func:`quadgym.optim.gait_search.search_gait`).
    ``methods=("random",)`` is the paper's method alone::

        import quadgym
        search = quadgym.find_optimal_gait("dalmatian", guesses=8, out="runs/dalmatian")
        print(search.table(), search.agreement)

    Args:
        morphology: a :class:`Morphology` or the name of a Table 2 preset.
        condition: the condition; default: the preset's (required with a custom body).
        guesses: seeded random guesses (used where ``methods`` holds ``"random"``), >= 1.
        methods: a non-empty subset of :data:`METHODS`.
        templates: gait templates to solve, 0 to :data:`TEMPLATES` (every template).
        proposals: proposer warm starts to solve, >= 0.
        polish, polish_intervals, seed, out, jobs, settings, tolerances, progress: as for
            :func:`~quadgym.optim.gait_search.search_gait` (``out``'s layout: its module).
        contact_threshold: contact threshold of the gait readout [m g], in (0, 10).

    Raises:
        ValueError: naming the parameter, for an unknown method, a count or threshold out of
            range, or a bad problem; all before anything is solved.
    """
    check_portfolio(methods, templates, proposals)
    if RANDOM in methods:
        check_count("guesses", guesses, 1)
    random = guesses if RANDOM in methods else 0
    check_search(random, polish, polish_intervals, seed, jobs, contact_threshold)
    if isinstance(morphology, str):
        case = preset(morphology)
        morphology, condition = case.morphology, condition or case.condition()
    elif condition is None:
        raise ValueError("condition is required with a custom Morphology (speed, stride length)")
    warm, notes = portfolio_warm_starts(
        morphology, condition, methods, templates, proposals, contact_threshold
    )
    return search_gait(
        morphology,
        condition,
        guesses=random,
        warm_starts=warm,
        notes=notes,
        polish=polish,
        polish_intervals=polish_intervals,
        seed=seed,
        out=out,
        jobs=jobs,
        settings=settings,
        tolerances=tolerances,
        contact_threshold=contact_threshold,
        progress=progress,
    )
