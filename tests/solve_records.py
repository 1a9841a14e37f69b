"""The one factory of hand-made solve records (:class:`quadgym.optim.record.SolveRecord`) for
the tests: known costs, verdicts and gait readouts, no optimiser run."""

import math

from quadgym.cost import CostOfTransport
from quadgym.gait import GaitSummary
from quadgym.optim.record import PolishOrigin, SolveRecord
from quadgym.optim.solve import StageReport
from quadgym.optim.validate import Validity
from quadgym.trajectory import LIMBS


def gait_summary(
    gait="walk",
    hind_lag=0.5,
    pair_lag=0.25,
    fore_lag=0.5,
    duty=(0.6, 0.61, 0.62, 0.63),
    humps=(2, 2),
    stiffness=(12.5, math.nan),
    swapped=False,
    mechanics="walk",
):
    """A gait readout with these lags, duty factors (LH, RH, LF, RF), GRF humps and stiffness
    (fore, hind), read at a contact threshold of 0.01 m g."""
    nan = math.nan
    return GaitSummary(
        contact_threshold=0.01,
        gait=gait,
        mechanics=mechanics,
        hind_lag=nan if hind_lag is None else hind_lag,
        pair_lag=nan if pair_lag is None else pair_lag,
        fore_lag=nan if fore_lag is None else fore_lag,
        forelimbs_swapped=swapped,
        touchdown=dict.fromkeys(LIMBS, 0.0),
        liftoff=dict.fromkeys(LIMBS, 0.5),
        duty_factor=dict(zip(LIMBS, duty, strict=True)),
        grf_humps={"fore": humps[0], "hind": humps[1]},
        stiffness={"fore": stiffness[0], "hind": stiffness[1]},
    )


def solve_record(
    seed,
    cost,
    valid=True,
    gait="walk",
    reasons=None,
    share=0.2,
    seconds=10.0,
    iterations=100,
    intervals=24,
    polished_from=None,
):
    """A record of J_tot ``cost`` (a ``share`` of it force-rate cost) and verdict ``valid``.

    ``gait``: a :class:`GaitSummary`, a class name for :func:`gait_summary`, or None (no
    trajectory). ``reasons`` defaults to none for a valid record and a mesh-error failure for
    an invalid one. ``polished_from``: the J_tot of the 24-interval solve it polishes, making it
    a polished re-solve.
    """
    if reasons is None:
        reasons = () if valid else ("mesh_error 2.00e-03 > 1e-03",)
    figures = dict.fromkeys(
        ("mesh_error", "constraint", "reach", "order", "ventral", "pq", "overlap", "cost_gap"),
        1e-6,
    )
    rate = cost * share
    work = cost - rate  # so that work + rate is ``cost``
    validity = Validity(
        solver_success=True,
        **figures,
        overlength=0.0,
        power_slack=0.0,
        cost=CostOfTransport(work, rate, work / 2, work / 2),
        nlp_cost=cost,
        valid=valid,
        reasons=tuple(reasons),
    )
    return SolveRecord(
        seed=seed,
        validity=validity,
        gait=gait_summary(gait) if isinstance(gait, str) else gait,
        mesh_intervals=intervals,
        collocation_degree=3,
        stages=(StageReport(4, intervals, "Solve_Succeeded", True, iterations, seconds / 2, cost),),
        seconds=seconds,
        guess=None if polished_from is not None else "random",
        polished_from=None if polished_from is None else PolishOrigin(24, polished_from),
    )
