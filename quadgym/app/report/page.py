"""``report.md``: the whole page of ``quadgym report``, its sections in the paper's order.

:func:`write_report` writes ``report.md`` (one Markdown page), the figures of the section
modules (PNG) and every table as CSV: the conditions, every valid local optimum
(:mod:`quadgym.app.store_table`), and one table per paper figure with each measured value beside
the value the paper states (:mod:`quadgym.paper_values`), paper values only where the store holds
the paper's case. A figure the store has no data for is skipped, with the reason in the report.
"""

from __future__ import annotations

from pathlib import Path

from quadgym.app.report.force_rate import force_rate_section
from quadgym.app.report.gallery import gallery_section
from quadgym.app.report.lag_space import lag_space_section
from quadgym.app.report.speed import cost_section, speed_section
from quadgym.app.report.table2_cases import table2_section
from quadgym.app.store_table import OPTIMUM_COLUMNS, StoreTable
from quadgym.optim.store import ResultStore
from quadgym.optim.sweep import kinks
from quadgym.tables import markdown_table, write_csv

__all__ = ["SECTIONS", "conditions_rows", "write_report"]

#: The report's sections, in the paper's figure order; each ``(table, out) -> Section``.
SECTIONS = (
    force_rate_section,
    table2_section,
    gallery_section,
    speed_section,
    lag_space_section,
    cost_section,
)


def conditions_rows(table: StoreTable) -> list[dict]:
    """One row per condition: its problem, solve counts, best optimum (over every method of
    the search, the method named), the methods within 1 % of it (its summary's agreement),
    and whether it is a kink of its speed series (:func:`quadgym.optim.sweep.kinks`: more than
    1 % above the line through its neighbouring speeds' optima, all three of one gait class)."""
    flagged = _kinks(table)
    rows = []
    for c in table.conditions:
        best = table.best(c.key)
        summary = ResultStore(c.folder).summary if c.folder.is_dir() else None
        folder = best.folder if best else None
        rows.append(
            {
                "condition": c.key,
                "preset": c.preset,
                "speed": c.speed,
                "stride_length": c.stride_length,
                "force_rate_coefficient_dalmatian": c.force_rate_coefficient_dalmatian,
                "guesses": c.guesses,
                "valid_guesses": c.valid_guesses,
                "polished": c.polished,
                "valid_optima": len(table.of(c.key)),
                "best_cost_of_transport": best and best.cost_of_transport,
                "best_gait": best and best.gait,
                "best_method": folder and (folder.split("/")[0] if "/" in folder else "random"),
                "best_folder": folder,
                "best_seed": best and best.seed,
                "agreement": "+".join(summary.agreement) if summary else "",
                "kink": c.key in flagged,
            }
        )
    return rows


def _kinks(table: StoreTable) -> set[str]:
    """Keys of the conditions of the store's speed series that are kinks."""
    runs = [c for c in table.speed_sweep() if table.best(c.key)]
    flags = kinks(
        [c.speed for c in runs],
        [table.best(c.key).cost_of_transport for c in runs],
        [table.best(c.key).gait for c in runs],
    )
    return {c.key for c, flag in zip(runs, flags, strict=True) if flag}


def write_report(table: StoreTable, out_dir) -> Path:
    """Write ``report.md``, its figures (PNG) and tables (CSV) to ``out_dir``; return its path."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    optima_csv = write_csv(out / "optima.csv", [o.as_row() for o in table.optima], OPTIMUM_COLUMNS)
    conditions = conditions_rows(table)
    conditions_csv = write_csv(out / "conditions.csv", conditions)
    thresholds = sorted({o.contact_threshold for o in table.optima})
    lines = [
        f"# Report: {table.root}",
        "",
        f"A {table.kind} of {len(table.conditions)} condition(s) with {len(table.optima)} valid "
        "local optima. Each condition's best is its lowest-J_tot valid solve, polished solves "
        "first (as the optimiser's summary); relative_cost_of_transport is J_tot / best J_tot. "
        "Contact "
        f"threshold of the gait readout: {', '.join(f'{t:g}' for t in thresholds) or 'unknown'} "
        "m g. Paper: "
        "Polet & Bertram (2019), PLoS Comput Biol 15(11): e1007444; where it states each value "
        "is listed at the end.",
        "",
        "## Conditions",
        "",
        markdown_table(conditions),
        "",
        f"Tables: [{conditions_csv.name}]({conditions_csv.name}); every valid local optimum: "
        f"[{optima_csv.name}]({optima_csv.name}).",
    ]
    if table.notes:
        lines += ["", "Read with gaps (an older or partial store):", ""]
        lines += [f"- {note}" for note in table.notes]
    sections = [section(table, out) for section in SECTIONS]
    for section in sections:
        lines += ["", *section.markdown()]
    skipped = [f"- {why}" for section in sections for why in section.skipped]
    lines += ["", "## Skipped figures", ""] + (skipped or ["None: every figure was drawn."])
    cited = {(c.where, c.quote, c.text()): c for section in sections for c in section.cited}
    lines += ["", "## Where the paper states each value", ""]
    lines += [f"- {c.text()} ({c.kind}): {c.where}: \u201c{c.quote}\u201d" for c in cited.values()]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
