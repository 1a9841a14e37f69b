"""The table and figure of a warm-start comparison over speeds (quadgym.train.sweep_comparison).

One row per speed: the reference J_tot (Eq 19: the lowest of every method's valid re-solves on
the polishing mesh), then for each method (:data:`METHODS`), its columns prefixed by the
method's name (:data:`METHOD_COLUMNS`, docs/names.md), and the policy's own cost of transport
in simulation. ``<method>_guesses_to_reference`` counts the solves, in the method's order,
until one that polishing would take among the solves so far (the best polishable one, or a
cheaper one failing only what a re-solve cures: :func:`quadgym.optim.polish.top_polishable`
with ``top`` 1), re-solved on the polishing mesh, is valid and within
:data:`~quadgym.train.compare.WITHIN` (1 %) of the reference: the solves a user of the method
runs before polishing its best gives the reference's optimum; ``_seconds_to_reference`` sums
their solve times [s]. Both are NaN where the method never came that close.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from quadgym.optim.polish import top_polishable
from quadgym.optim.record import SolveRecord
from quadgym.tables import write_table
from quadgym.train.compare import WITHIN

__all__ = [
    "METHODS",
    "METHOD_COLUMNS",
    "MethodAtSpeed",
    "method_at_speed",
    "next_to_polish",
    "reference_cost",
    "settle_reference",
    "solve_totals",
    "sweep_rows",
    "write_sweep_comparison",
]

#: The compared methods, in the table's order: random multistart with all N guesses (the
#: reference side) and with its first K, the policy's proposals, continuation over speeds, the
#: gait templates.
METHODS = ("random", "random_k", "policy", "continuation", "templates")

#: What "not available" methods show as their gait.
NOT_AVAILABLE = "not available"


@dataclass(frozen=True)
class MethodAtSpeed:
    """One method at one speed: its ``<method>_*`` cells of the row.

    Attributes:
        guesses, valid_guesses: solves stored, and of them valid.
        polished_cost_of_transport: J_tot (Eq 19) of its best valid re-solve on the polishing
            mesh; polished_gait, polished_hind_lag, polished_pair_lag, polished_fore_lag: that
            re-solve's gait class and lags [T] (NaN where undefined).
        guesses_to_reference, seconds_to_reference: solves and summed solve seconds [s] until
            it came within 1 % of the reference (module docstring); NaN if never.
    """

    guesses: int = 0
    valid_guesses: int = 0
    polished_cost_of_transport: float = math.nan
    polished_gait: str = NOT_AVAILABLE
    polished_hind_lag: float = math.nan
    polished_pair_lag: float = math.nan
    polished_fore_lag: float = math.nan
    guesses_to_reference: float = math.nan
    seconds_to_reference: float = math.nan


#: The per-method columns, each prefixed with ``<method>_`` in the table.
METHOD_COLUMNS = tuple(MethodAtSpeed.__dataclass_fields__)


def _polished(records: list[SolveRecord], polished: dict[int, SolveRecord]) -> list[SolveRecord]:
    """The valid polished re-solves of ``records``."""
    seeds = {r.seed for r in records}
    return [r for s, r in polished.items() if s in seeds and r.valid]


def reference_cost(methods: list[tuple[list[SolveRecord], dict[int, SolveRecord]]]) -> float:
    """The lowest valid re-solve J_tot of all ``(records, polished)`` methods; inf if none."""
    return min(
        (r.cost_of_transport for records, done in methods for r in _polished(records, done)),
        default=math.inf,
    )


def _reach(records: list[SolveRecord], polished: dict[int, SolveRecord], reference: float):
    """(guesses, seconds, seed): where the method reached the reference (module docstring),
    or (NaN, NaN, the seed whose re-solve is needed to tell; None if none is)."""
    ordered = sorted(records, key=lambda r: r.seed)
    seconds = np.cumsum([r.seconds for r in ordered])
    for i, record in enumerate(ordered):
        if record.seed not in top_polishable(ordered[: i + 1], 1):
            continue  # not a solve that polishing would take after the first i + 1
        if record.seed not in polished:
            return math.nan, math.nan, record.seed
        again = polished[record.seed]
        if again.valid and again.cost_of_transport <= reference * (1 + WITHIN):
            return float(i + 1), float(seconds[i]), None
    return math.nan, math.nan, None


def next_to_polish(
    records: list[SolveRecord], polished: dict[int, SolveRecord], reference: float
) -> int | None:
    """The seed whose re-solve the count to the reference needs next; None when it is known."""
    return _reach(records, polished, reference)[2]


def settle_reference(sides, polish) -> float:
    """Re-solve each running best that a method's count to the reference needs
    (:func:`next_to_polish`), the reference falling with them, until no count needs one.

    Args:
        sides: a callable returning, per method name, its ``(records, polished re-solves by seed)``.
        polish: a callable ``(method name, seed)`` that re-solves that solve.

    Returns:
        the reference J_tot (:func:`reference_cost`) the counts are then taken against.
    """
    while True:
        current = sides()
        reference = reference_cost(list(current.values()))
        pending = {m: next_to_polish(*side, reference) for m, side in current.items()}
        pending = {m: seed for m, seed in pending.items() if seed is not None}
        if not pending:
            return reference
        for method, seed in pending.items():
            polish(method, seed)


def method_at_speed(
    records: list[SolveRecord], polished: dict[int, SolveRecord], reference: float
) -> MethodAtSpeed:
    """A method's cells at one speed from its solves and their polished re-solves (by seed)."""
    guesses, seconds, _ = _reach(records, polished, reference)
    top = min(_polished(records, polished), key=lambda r: r.cost_of_transport, default=None)
    gait = top.gait if top is not None else None
    return MethodAtSpeed(
        guesses=len(records),
        valid_guesses=sum(r.valid for r in records),
        polished_cost_of_transport=top.cost_of_transport if top else math.nan,
        polished_gait=gait.gait if gait else "none",
        polished_hind_lag=gait.hind_lag if gait else math.nan,
        polished_pair_lag=gait.pair_lag if gait else math.nan,
        polished_fore_lag=gait.fore_lag if gait else math.nan,
        guesses_to_reference=guesses,
        seconds_to_reference=seconds,
    )


def sweep_rows(
    speeds: list[float],
    stride_lengths: list[float],
    references: list[float],
    results: list[dict[str, MethodAtSpeed]],
    policy_costs: list[float],
) -> list[dict]:
    """The table's rows: one per speed (module docstring), columns in docs/names.md."""
    rows = []
    for speed, stride, reference, by_method, policy_cost in zip(
        speeds, stride_lengths, references, results, policy_costs, strict=True
    ):
        row = {
            "speed": speed,
            "stride_length": stride,
            "reference_cost_of_transport": reference if math.isfinite(reference) else math.nan,
        }
        for method in METHODS:
            cells = asdict(by_method.get(method, MethodAtSpeed()))
            row |= {f"{method}_{name}": value for name, value in cells.items()}
        row["policy_cost_of_transport"] = policy_cost
        rows.append(row)
    return rows


def solve_totals(rows: list[dict]) -> list[str]:
    """Each method's solves to within 1 % summed over the speeds, as notes of the table.

    Per method with solves: the speeds it reached and its summed ``_guesses_to_reference``
    there; where it missed a speed, a lower bound on the solves it needs to reach every speed,
    counting each speed missed as the solves it was given plus one. Then, for each warm-start
    method that reached every speed, the ratio of random multistart's sum (or its lower bound)
    to that method's.
    """
    notes, totals = [], {}
    for method in METHODS:
        given = [row[f"{method}_guesses"] for row in rows]
        if not any(given):
            continue
        counts = [row[f"{method}_guesses_to_reference"] for row in rows]
        reached = [int(c) for c in counts if math.isfinite(c)]
        missed = [g for c, g in zip(counts, given, strict=True) if not math.isfinite(c)]
        exact, bound = sum(reached), sum(reached) + sum(g + 1 for g in missed)
        totals[method] = (not missed, bound)
        note = (
            f"{method}: within 1 % at {len(reached)} of {len(rows)} speeds in {exact} "
            f"solve{'' if exact == 1 else 's'}"
        )
        if missed:
            note += (
                f"; at least {bound} to reach every speed (each speed missed counted as its "
                "solves + 1)"
            )
        notes.append(note)
    if "random" in totals:
        complete, bound = totals["random"]
        for method in ("policy", "continuation", "templates"):
            if method in totals and totals[method][0] and totals[method][1] > 0:
                ratio = bound / totals[method][1]
                notes.append(
                    f"random multistart needed {'' if complete else 'at least '}{ratio:.1f}x "
                    f"the solves of {method} to come within 1 % at every speed"
                )
    return notes


def _figure(rows: list[dict], path: Path) -> None:
    """J_tot and solves to within 1 % of the reference against U'_H, one line per method."""
    import matplotlib.pyplot as plt

    speeds = np.array([row["speed"] for row in rows])
    fig, (costs, solves) = plt.subplots(1, 2, figsize=(11, 4.2), sharex=True)
    reference = [row["reference_cost_of_transport"] for row in rows]
    costs.plot(speeds, reference, "k-", lw=2.5, alpha=0.3, label="reference (best of all)")
    any_count = False
    for method in METHODS:
        cost = np.array([row[f"{method}_polished_cost_of_transport"] for row in rows], float)
        count = np.array([row[f"{method}_guesses_to_reference"] for row in rows], float)
        costs.plot(speeds, cost, "o-", ms=4, label=method)
        solves.plot(speeds, count, "o-", ms=4, label=method)
        any_count |= bool(np.isfinite(count).any())
    costs.set(xlabel="speed U'_H", ylabel="polished cost_of_transport (J_tot)")
    solves.set(xlabel="speed U'_H", ylabel="solves to within 1 % of the reference")
    if any_count:  # a log axis needs a positive value
        solves.set_yscale("log")
    costs.legend(fontsize=8)
    fig.suptitle("Warm starts over speeds: best polished J_tot and solves to reach it")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_sweep_comparison(out: Path, rows: list[dict], notes: list[str]) -> None:
    """``out/sweep_comparison.csv``, ``.md`` (the table, then ``notes``) and ``.png``."""
    out.mkdir(parents=True, exist_ok=True)
    write_table(out, "sweep_comparison", rows, "\n".join(f"- {note}" for note in notes))
    _figure(rows, out / "sweep_comparison.png")
