"""Summaries of a multistart: the pseudo-global optimum and the spread of local optima; of a
search over several methods also each method's line and the methods that agree
(:mod:`quadgym.optim.gait_search`)."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from quadgym.optim.record import Entry, SolveRecord, best
from quadgym.tables import markdown_table
from quadgym.trajectory import LIMBS

__all__ = ["CostSpread", "MethodSummary", "Summary", "gait_table", "summarise"]


@dataclass(frozen=True)
class CostSpread:
    """The lowest, median and highest J_tot (Eq 19) of a store's valid solves."""

    min: float
    median: float
    max: float


@dataclass(frozen=True)
class MethodSummary:
    """One method's line in the summary of a search over several methods (summary.json's
    ``methods``, :func:`quadgym.optim.gait_search.portfolio_summary`).

    Attributes:
        solves, valid: the method's stored solves, and of them valid.
        cost_of_transport: J_tot (Eq 19) of its best valid solve (polished first), None
            without one; gait: that solve's gait class, None without one.
        note: why the method proposed what it did (e.g. a body outside a policy's ranges),
            "" where there is nothing to say.
        agrees: whether its best lies within the agreement of the search's optimum
            (:data:`quadgym.optim.gait_search.AGREEMENT`).
        excess: its best J_tot over the optimum's, minus 1; NaN without either.
    """

    solves: int = 0
    valid: int = 0
    cost_of_transport: float | None = None
    gait: str | None = None
    note: str = ""
    agrees: bool = False
    excess: float = math.nan

    def to_dict(self) -> dict[str, Any]:
        """The method's entry in summary.json (NaN is stored as null)."""
        return {
            "solves": self.solves,
            "valid": self.valid,
            "cost_of_transport": self.cost_of_transport,
            "gait": self.gait,
            "note": self.note,
            "agrees": self.agrees,
            "excess": self.excess,
        }

    @classmethod
    def from_dict(cls, data: Any) -> MethodSummary:
        """A method's line from its summary.json entry (absent values as the defaults)."""
        excess = data.get("excess")
        return cls(
            solves=int(data["solves"]),
            valid=int(data["valid"]),
            cost_of_transport=_optional(data.get("cost_of_transport")),
            gait=None if data.get("gait") is None else str(data["gait"]),
            note=str(data.get("note", "")),
            agrees=bool(data.get("agrees", False)),
            excess=math.nan if excess is None else float(excess),
        )


@dataclass(frozen=True)
class Summary:
    """A store's summary (summary.json).

    Attributes:
        guesses, valid_guesses: records in ``solves/``, and of them valid.
        polished, valid_polished: records of polished re-solves, and of them valid.
        best: the pseudo-global optimum's :class:`~quadgym.optim.record.Entry`
            (:func:`quadgym.optim.record.best`: the valid solve of lowest J_tot, polished
            re-solves first), None when no solve is valid; best_multistart: the best of the
            multistart's own solves.
        valid_cost_of_transport: the spread of the valid guesses' J_tot, None if none is valid.
        valid_gaits: valid guesses per gait class, most first; invalid_reasons: failed checks
            (the first word of each reason) over all guesses, most first.
        median_seconds_per_guess [s], median_iterations: of all guesses, None without any.
        agreement: in the summary of a search over several methods, the methods whose best
            lies within :data:`quadgym.optim.gait_search.AGREEMENT` of ``best`` (then the
            optimum over every method, its ``method`` and ``folder`` saying where it lies);
            the counts above are the random multistart's.
        methods: in such a summary, each method's line, by name; empty otherwise (and
            summary.json then holds neither key).
    """

    guesses: int = 0
    valid_guesses: int = 0
    polished: int = 0
    valid_polished: int = 0
    best: Entry | None = None
    best_multistart: Entry | None = None
    valid_cost_of_transport: CostSpread | None = None
    valid_gaits: dict[str, int] = field(default_factory=dict)
    invalid_reasons: dict[str, int] = field(default_factory=dict)
    median_seconds_per_guess: float | None = None
    median_iterations: float | None = None
    agreement: tuple[str, ...] = ()
    methods: dict[str, MethodSummary] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """summary.json's content."""
        spread = self.valid_cost_of_transport
        search = {
            "agreement": list(self.agreement),
            "methods": {name: line.to_dict() for name, line in self.methods.items()},
        }
        return {
            "guesses": self.guesses,
            "valid_guesses": self.valid_guesses,
            "polished": self.polished,
            "valid_polished": self.valid_polished,
            "best": None if self.best is None else self.best.as_dict(),
            "best_multistart": None
            if self.best_multistart is None
            else self.best_multistart.as_dict(),
            "valid_cost_of_transport": None
            if spread is None
            else {"min": spread.min, "median": spread.median, "max": spread.max},
            "valid_gaits": dict(self.valid_gaits),
            "invalid_reasons": dict(self.invalid_reasons),
            "median_seconds_per_guess": self.median_seconds_per_guess,
            "median_iterations": self.median_iterations,
            **(search if self.methods else {}),
        }

    @classmethod
    def from_dict(cls, data: Any, source: str | Path = "<summary>") -> Summary:
        """A summary from summary.json's content; one written when polished re-solves were
        counted as ``refined`` and ``valid_refined`` reads those.

        Raises:
            ValueError: naming ``source``, for anything that is no summary.
        """
        try:
            spread = data.get("valid_cost_of_transport")

            def entry(name: str) -> Entry | None:
                value = data.get(name)
                return None if value is None else Entry.from_dict(value)

            return cls(
                guesses=int(data["guesses"]),
                valid_guesses=int(data["valid_guesses"]),
                polished=int(data.get("polished", data.get("refined", 0))),
                valid_polished=int(data.get("valid_polished", data.get("valid_refined", 0))),
                best=entry("best"),
                best_multistart=entry("best_multistart"),
                valid_cost_of_transport=None
                if spread is None
                else CostSpread(
                    float(spread["min"]), float(spread["median"]), float(spread["max"])
                ),
                valid_gaits={str(k): int(v) for k, v in data.get("valid_gaits", {}).items()},
                invalid_reasons={
                    str(k): int(v) for k, v in data.get("invalid_reasons", {}).items()
                },
                median_seconds_per_guess=_optional(data.get("median_seconds_per_guess")),
                median_iterations=_optional(data.get("median_iterations")),
                agreement=tuple(str(m) for m in data.get("agreement", ())),
                methods={
                    str(name): MethodSummary.from_dict(line)
                    for name, line in data.get("methods", {}).items()
                },
            )
        except (AttributeError, KeyError, TypeError, ValueError) as err:
            raise ValueError(f"{source}: not a summary ({type(err).__name__}: {err})") from None


def _optional(value) -> float | None:
    return None if value is None else float(value)


def summarise(records: list[SolveRecord], polished: Iterable[SolveRecord] = ()) -> Summary:
    """The summary of stored solve records and their polished re-solves (:class:`Summary`)."""
    polished = list(polished)
    valid = [r for r in records if r.valid]
    costs = np.array([r.cost_of_transport for r in valid])
    chosen, multistart = best(records, polished), best(records)
    return Summary(
        guesses=len(records),
        valid_guesses=len(valid),
        polished=len(polished),
        valid_polished=sum(r.valid for r in polished),
        best=None if chosen is None else chosen.entry(),
        best_multistart=None if multistart is None else multistart.entry(),
        valid_cost_of_transport=CostSpread(
            float(costs.min()), float(np.median(costs)), float(costs.max())
        )
        if valid
        else None,
        valid_gaits=dict(Counter(r.gait.gait for r in valid if r.gait).most_common()),
        invalid_reasons=dict(
            Counter(
                reason.split(" ")[0].rstrip(":") for r in records for reason in r.validity.reasons
            ).most_common()
        ),
        median_seconds_per_guess=float(np.median([r.seconds for r in records]))
        if records
        else None,
        median_iterations=float(np.median([r.iterations for r in records])) if records else None,
    )


def gait_table(summary: Summary) -> str:
    """The best gait of a :class:`Summary` as a Markdown table, rows named by the vocabulary
    (docs/names.md) with the paper's symbols."""
    if summary.best is None:
        return f"No valid solution among {summary.guesses} guesses."

    def fmt(v):
        return "n/a" if v is None else f"{v:.3f}"

    best = summary.best.row()

    def joined(names):
        return " / ".join(names), " / ".join(fmt(best[n]) for n in names)

    rows = [
        ("guesses / valid_guesses", f"{summary.guesses} / {summary.valid_guesses}"),
        ("cost_of_transport (J_tot, Eq 19)", f"{best['cost_of_transport']:.4f}"),
        ("mesh_intervals", str(best["mesh_intervals"])),
        ("force_rate_share", fmt(best["force_rate_share"])),
        ("gait", best["gait"]),
        joined(("hind_lag", "pair_lag", "fore_lag")),
        joined(tuple(f"duty_factor_{limb}" for limb in LIMBS)),
        ("grf_humps_fore / grf_humps_hind", f"{best['grf_humps_fore']} / {best['grf_humps_hind']}"),
        joined(("stiffness_fore", "stiffness_hind")),
        ("contact_threshold [m g]", f"{best['contact_threshold']}"),
        ("overlength (l'/l'_max - 1 while loaded, Eq 7; reported)", fmt(best["overlength"])),
        ("relaxation_scale (c_3 of Eq 25 / the paper's)", f"{best['relaxation_scale']:g}"),
        ("seed / folder", f"{best['seed']} / {best['folder']}"),
    ]
    return markdown_table([{"quantity": a, "value": b} for a, b in rows])
