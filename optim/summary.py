"""Summaries of a multistart: the pseudo-global optimum and the spread of local optima."""

from __future__ import annotations

from collections import Counter

import numpy as np

from quadgym.optim.record import SolveRecord, best, flatten
from quadgym.trajectory import LIMBS

__all__ = ["gait_table", "summarise"]


def summarise(records: list[SolveRecord], refined: list[SolveRecord] = ()) -> dict:
    """Run summary (summary.json) from stored solve records and their refined re-solves.

    ``best`` is the pseudo-global optimum (:func:`quadgym.optim.record.best`: the valid solve of
    lowest J_tot, Eq 19, refined re-solves first), ``best_multistart`` the best of the
    multistart's own solves; both as :meth:`~quadgym.optim.record.SolveRecord.entry` gives
    them, None when no solve is valid. Counts: ``guesses`` and ``valid_guesses`` in solves/,
    ``refined`` and ``valid_refined`` in refined/; ``valid_cost_of_transport``: min, median and
    max J_tot of the valid guesses; ``median_seconds_per_guess`` [s].
    """
    valid = [r for r in records if r.valid]
    costs = np.array([r.cost_of_transport for r in valid])
    chosen, multistart = best(records, refined), best(records)
    return {
        "guesses": len(records),
        "valid_guesses": len(valid),
        "refined": len(refined),
        "valid_refined": sum(r.valid for r in refined),
        "best": chosen and chosen.entry(),
        "best_multistart": multistart and multistart.entry(),
        "valid_cost_of_transport": (
            {
                "min": float(costs.min()),
                "median": float(np.median(costs)),
                "max": float(costs.max()),
            }
            if valid
            else None
        ),
        "valid_gaits": dict(Counter(r.gait.gait for r in valid).most_common()),
        "invalid_reasons": dict(
            Counter(
                reason.split(" ")[0].rstrip(":") for r in records for reason in r.validity.reasons
            ).most_common()
        ),
        "median_seconds_per_guess": float(np.median([r.seconds for r in records]))
        if records
        else None,
        "median_iterations": float(np.median([r.iterations for r in records])) if records else None,
    }


def gait_table(summary: dict) -> str:
    """The best gait of a :func:`summarise` summary as a Markdown table, rows named by the
    vocabulary (docs/names.md) with the paper's symbols."""
    best = summary["best"]
    if best is None:
        return f"No valid solution among {summary['guesses']} guesses."

    def fmt(v):
        return "n/a" if v is None else f"{v:.3f}"

    def joined(names):
        return " / ".join(names), " / ".join(fmt(best[n]) for n in names)

    best = flatten(best)
    rows = [
        ("guesses / valid_guesses", f"{summary['guesses']} / {summary['valid_guesses']}"),
        ("cost_of_transport (J_tot, Eq 19)", f"{best['cost_of_transport']:.4f}"),
        ("mesh_intervals", str(best["mesh_intervals"])),
        ("force_rate_share", fmt(best["force_rate_share"])),
        ("gait", best["gait"]),
        joined(("hind_lag", "pair_lag", "fore_lag")),
        joined(tuple(f"duty_factor_{limb}" for limb in LIMBS)),
        ("grf_humps_fore / grf_humps_hind", f"{best['grf_humps_fore']} / {best['grf_humps_hind']}"),
        joined(("stiffness_fore", "stiffness_hind")),
        ("contact_threshold [m g]", f"{best['contact_threshold']}"),
        ("overlength (l'/l'_max - 1 while loaded, Eq 7; reported)", fmt(best.get("overlength"))),
        ("relaxation_scale (c_3 of Eq 25 / the paper's)", f"{best.get('relaxation_scale', 1.0):g}"),
        ("seed / folder", f"{best['seed']} / {best['folder']}"),
    ]
    lines = ["| quantity | value |", "| --- | --- |"] + [f"| {a} | {b} |" for a, b in rows]
    return "\n".join(lines)
