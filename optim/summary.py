"""Summaries of a multistart: the pseudo-global optimum and the spread of local optima."""

from __future__ import annotations

from collections import Counter

import numpy as np

__all__ = ["gait_table", "summarise"]


def summarise(records: list[dict]) -> dict:
    """Run summary from stored solve records.

    The pseudo-global optimum ("best") is the valid solution of lowest J_tot (Eq 19, without
    penalty terms), as in the paper (Methods).
    """
    valid = [r for r in records if r["valid"]]
    best = min(valid, key=lambda r: r["cost_of_transport"]) if valid else None
    costs = np.array([r["cost_of_transport"] for r in valid])
    seconds = np.array([r["seconds"] for r in records])
    out = {
        "guesses": len(records),
        "valid": len(valid),
        "best": None,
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
    if best:
        gait = best["gait"]
        out["best"] = {
            "seed": best["seed"],
            "cost_of_transport": best["cost_of_transport"],
            "work": best["validity"]["cost"]["work"],
            "force_rate": best["validity"]["cost"]["force_rate"],
            "force_rate_share": best["validity"]["cost"]["force_rate_share"],
            "gait": gait["gait"],
            "hind_lag": gait["hind_lag"],
            "pair_lag": gait["pair_lag"],
            "fore_lag": gait["fore_lag"],
            "duty_factor": gait["duty_factor"],
            "grf_humps": gait["grf_humps"],
            "stiffness": gait["stiffness"],
            "contact_threshold": gait["threshold"],
        }
    return out


def gait_table(summary: dict) -> str:
    """The best gait as a Markdown table."""
    best = summary["best"]
    if best is None:
        return f"No valid solution among {summary['guesses']} guesses."

    def fmt(v):
        return "n/a" if v is None else f"{v:.3f}"

    rows = [
        ("guesses (valid)", f"{summary['guesses']} ({summary['valid']})"),
        ("cost of transport J_tot", f"{best['cost_of_transport']:.4f}"),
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
