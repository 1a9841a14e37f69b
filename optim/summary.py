"""Summaries of a multistart: the pseudo-global optimum and the spread of local optima."""

from __future__ import annotations

from collections import Counter

import numpy as np

__all__ = ["gait_table", "summarise"]


def summarise(records: list[dict], refined: list[dict] | None = None) -> dict:
    """Run summary from stored solve records and, if any, their refined re-solves.

    The pseudo-global optimum ("best") is the valid solution of lowest J_tot (Eq 19, without
    penalty terms), as in the paper (Methods): among the valid refined solves when there are
    any (``quadgym.optim.polish``), otherwise among the multistart's own. ``best_multistart`` is the
    latter in either case.
    """
    valid = [r for r in records if r["valid"]]
    polished = [r for r in refined or [] if r["valid"]]
    coarse = _lowest(valid)
    best = _lowest(polished) or coarse
    costs = np.array([r["cost_of_transport"] for r in valid])
    seconds = np.array([r["seconds"] for r in records])
    out = {
        "guesses": len(records),
        "valid": len(valid),
        "refined": len(refined or []),
        "refined_valid": len(polished),
        "best": _best_entry(best),
        "best_multistart": _best_entry(coarse),
        "valid_cost_of_transport": (
            {
                "min": float(costs.min()),
                "median": float(np.median(costs)),
                "max": float(costs.max()),
            }
            if valid
            else None
        ),
        "valid_gaits": dict(Counter(r["gait"]["gait"] for r in valid).most_common()),
        "invalid_reasons": dict(
            Counter(
                reason.split(" ")[0].rstrip(":")
                for r in records
                for reason in r["validity"]["reasons"]
            ).most_common()
        ),
        "median_seconds_per_guess": float(np.median(seconds)) if records else None,
        "median_iterations": float(np.median([r["iterations"] for r in records]))
        if records
        else None,
    }
    return out


def _lowest(records: list[dict]) -> dict | None:
    return min(records, key=lambda r: r["cost_of_transport"]) if records else None


def _best_entry(record: dict | None) -> dict | None:
    """The summary's view of one record: cost parts, gait, lags, duty factors, mesh."""
    if record is None:
        return None
    gait, cost = record["gait"], record["validity"]["cost"]
    return {
        "seed": record["seed"],
        "folder": "refined" if "refined_from" in record else "solves",
        "mesh_intervals": record["nlp"]["intervals"],
        "cost_of_transport": record["cost_of_transport"],
        "work": cost["work"],
        "force_rate": cost["force_rate"],
        "force_rate_share": cost["force_rate_share"],
        "gait": gait["gait"],
        "mechanics": gait.get("mechanics"),
        "hind_lag": gait["hind_lag"],
        "pair_lag": gait["pair_lag"],
        "fore_lag": gait["fore_lag"],
        "duty_factor": gait["duty_factor"],
        "grf_humps": gait["grf_humps"],
        "stiffness": gait["stiffness"],
        "contact_threshold": gait["threshold"],
    }


def gait_table(summary: dict) -> str:
    """The best gait as a Markdown table."""
    best = summary["best"]
    if best is None:
        return f"No valid solution among {summary['guesses']} guesses."

    def fmt(v):
        return "n/a" if v is None else f"{v:.3f}"

    rows = [
        ("guesses (valid)", f"{summary['guesses']} ({summary['valid']})"),
        (
            "cost of transport J_tot",
            f"{best['cost_of_transport']:.4f} (mesh of {best['mesh_intervals']} intervals)",
        ),
        ("force-rate share", f"{100 * best['force_rate_share']:.1f} %"),
        ("gait", best["gait"]),
        (
            "Hind Lag / Pair Lag / Fore Lag",
            " / ".join(fmt(best[k]) for k in ("hind_lag", "pair_lag", "fore_lag")),
        ),
        (
            "duty factor LH / RH / LF / RF",
            " / ".join(fmt(best["duty_factor"][k]) for k in ("LH", "RH", "LF", "RF")),
        ),
        ("GRF humps fore / hind", f"{best['grf_humps']['fore']} / {best['grf_humps']['hind']}"),
        (
            "apparent stiffness k' fore / hind",
            f"{fmt(best['stiffness']['fore'])} / {fmt(best['stiffness']['hind'])}",
        ),
        ("contact threshold", f"{best['contact_threshold']} m g"),
        ("seed of best", str(best["seed"])),
    ]
    lines = ["| quantity | value |", "| --- | --- |"] + [f"| {a} | {b} |" for a, b in rows]
    return "\n".join(lines)
