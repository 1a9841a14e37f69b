"""``quadgym report``: a store's optima as tables and figures, next to the paper's values.

:func:`write_report` writes ``report.md`` (one Markdown page), the figures of
:mod:`quadgym.app.report_figures` (PNG) and every table as CSV: the conditions, every valid local
optimum (:mod:`quadgym.app.store_table`), and one table per paper figure with each measured value
beside the value the paper states (:mod:`quadgym.paper_values`), paper values only where the
store holds the paper's case. A figure the store has no data for is skipped, with the reason in
the report.

Every column is named by the project's vocabulary (docs/names.md); a value the paper or Table 2
states sits beside the measured one, prefixed ``paper_`` or ``table2_``. Units: phase lags and
duty factors are fractions of the stride, speed U'_H = U / sqrt(g l_Hmax) (Eq 28),
cost_of_transport J_tot per body weight and distance (Eq 19), force_rate_share a fraction of
J_tot.
"""

from __future__ import annotations

import csv
import math
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from quadgym import paper_values as paper
from quadgym.app.report_figures import (
    MissingData,
    cost_spread,
    fig3_grf,
    fig4_force_rate,
    fig5_cases,
    fig8_speed,
    fig9_conditions,
    fig9_lag_space,
    fig10_cost,
)
from quadgym.app.store_reader import load_store
from quadgym.app.store_table import (
    OPTIMUM_COLUMNS,
    RUNS,
    Optimum,
    StoreTable,
    paper_dalmatian,
    paper_malinois,
)
from quadgym.paper_values import Stated

__all__ = [
    "Section",
    "load_store",
    "markdown_table",
    "write_csv",
    "write_report",
]


# -- tables as CSV and Markdown ----------------------------------------------------------------
def _fmt(value) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "\u2013"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def write_csv(path: Path, rows: list[dict], columns: list[str] | None = None) -> Path:
    """Write ``rows`` (dicts with the same keys) as CSV, None as an empty cell; ``columns``
    names the header when there may be no rows."""
    path = Path(path)
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else columns or [])
        writer.writeheader()
        for row in rows:
            writer.writerow({k: "" if v is None else v for k, v in row.items()})
    return path


def markdown_table(rows: list[dict]) -> str:
    """``rows`` as a Markdown table, numbers to 4 significant digits, missing values as a dash."""
    if not rows:
        return ""
    header = list(rows[0])
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    lines += [
        "| " + " | ".join(_fmt(row[k]).replace("|", "\\|") for k in header) + " |" for row in rows
    ]
    return "\n".join(lines)


def conditions_rows(table: StoreTable) -> list[dict]:
    """One row per condition: its problem, solve counts and best optimum."""
    rows = []
    for c in table.conditions:
        best = table.best(c.key)
        rows.append(
            {
                "condition": c.key,
                "preset": c.preset,
                "speed": c.speed,
                "stride_length": c.stride_length,
                "force_rate_coefficient_dalmatian": c.force_rate_coefficient_dalmatian,
                "guesses": c.guesses,
                "valid_guesses": c.valid_guesses,
                "refined": c.refined,
                "valid_optima": len(table.of(c.key)),
                "best_cost_of_transport": best and best.cost_of_transport,
                "best_gait": best and best.gait,
                "best_folder": best and best.folder,
                "best_seed": best and best.seed,
            }
        )
    return rows


def gait_classes(optima: list[Optimum]) -> str:
    """Counts of the gait classes among ``optima``, most common first ("singlefoot 5, trot 1")."""
    counts = Counter(o.gait or "unknown" for o in optima)
    return ", ".join(f"{gait} {n}" for gait, n in counts.most_common())


# -- the report's sections ---------------------------------------------------------------------
@dataclass
class Section:
    """One part of report.md: a paper figure's PNGs, its table (also as CSV) and findings.

    Attributes:
        title, about: heading and a sentence on what it shows.
        figures: PNGs written; skipped: "Fig N: why" for each figure not drawn.
        rows: the table, measured values beside the paper's; csv: its file name.
        lines: measured-against-paper sentences; cited: the paper values used.
    """

    title: str
    about: str
    figures: list[Path] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    rows: list[dict] = field(default_factory=list)
    csv: str | None = None
    lines: list[str] = field(default_factory=list)
    cited: list[Stated] = field(default_factory=list)

    def draw(self, label: str, figure, table: StoreTable, out: Path) -> None:
        """Run ``figure(table, out)``; on :class:`MissingData` record why ``label`` is skipped."""
        try:
            self.figures += figure(table, out)
        except MissingData as why:
            self.skipped.append(f"{label}: {why}")

    def table(self, out: Path, name: str, rows: list[dict]) -> None:
        """Keep ``rows`` as the section's table and write them to ``out/name``."""
        if rows:
            self.rows, self.csv = rows, write_csv(out / name, rows).name

    def markdown(self) -> list[str]:
        lines = [f"## {self.title}", "", self.about, ""]
        for path in self.figures:
            lines += [f"![{path.stem}]({path.name})", ""]
        if self.rows:
            lines += [markdown_table(self.rows), "", f"Table: [{self.csv}]({self.csv})", ""]
        lines += [f"- {line}" for line in self.lines]
        lines += [f"- Skipped {why}" for why in self.skipped]
        return lines


def _value(stated: Stated | None, section: Section):
    """The stated value (a range as text), noted as cited; None when there is none."""
    if stated is None:
        return None
    section.cited.append(stated)
    return stated.text() if isinstance(stated.value, tuple) else stated.value


_NOT_OURS = "Not the paper's case ({case}): its values are not shown."
_MALINOIS = "the Belgian Malinois, D' = 1.04 + 1.36 U'_H, c'_1D = 3e-3"
#: Table 2's measured gaits, for the list of where each paper value is stated.
_TABLE2 = Stated(
    "Table 2 gait classification, PL, DFh, DFf",
    paper.TABLE2_WHERE,
    "Empirical data used for validation and as input (bold) for the model.",
    "empirical",
)


def force_rate_section(table: StoreTable, out: Path) -> Section:
    """Fig 3-4: the best optimum at each c'_1D of one problem, beside the paper's Dalmatian."""
    s = Section(
        "Fig 3-4: force-rate coefficient c'_1D",
        "The best optimum at each c'_1D of one morphology, U'_H and D' (the paper's: the "
        "Dalmatian at U'_H = 0.39, D' = 1.21). Paper values are given for that case only: the "
        "force-rate shares and the model's gait, PL and GRF humps (Results), Table 2's empirical "
        "PL, DFh and DFf of [37] (the dotted lines of Fig 4).",
    )
    s.draw("Fig 3", fig3_grf, table, out)
    s.draw("Fig 4", fig4_force_rate, table, out)
    runs = table.force_rate_sweep()
    ours = bool(runs) and paper_dalmatian(runs)
    t2, model = paper.TABLE2["dalmatian"], paper.DALMATIAN_MODEL
    rows = []
    for c in runs:
        o = table.best(c.key)
        share = paper.force_rate_share_at(c.force_rate_coefficient_dalmatian) if ours else None
        rows.append(
            {
                "condition": c.key,
                "force_rate_coefficient_dalmatian": c.force_rate_coefficient_dalmatian,
                "cost_of_transport": o.cost_of_transport,
                "force_rate_share": o.force_rate_share,
                "paper_force_rate_share": _value(share, s),
                "gait": o.gait,
                "paper_gait": _value(model["gait"], s) if ours else None,
                "pair_lag": o.pair_lag,
                "paper_pair_lag": _value(model["pair_lag"], s) if ours else None,
                "table2_pair_lag": t2.pair_lag if ours else None,
                "duty_factor_hind": o.duty_factor_hind,
                "table2_duty_factor_hind": t2.duty_hind if ours else None,
                "duty_factor_fore": o.duty_factor_fore,
                "table2_duty_factor_fore": t2.duty_fore if ours else None,
                "grf_humps_fore": o.grf_humps_fore,
                "grf_humps_hind": o.grf_humps_hind,
                "paper_grf_humps": _value(model["grf_humps"], s) if ours else None,
            }
        )
    s.table(out, "fig4_force_rate_sweep.csv", rows)
    if rows and not ours:
        s.lines.append(_NOT_OURS.format(case="the Dalmatian at U'_H = 0.39, D' = 1.21"))
    if ours:
        s.cited.append(_TABLE2)
        s.lines.append(f"Table 2 values are empirical, {paper.TABLE2_WHERE}, column {t2.source}.")
    return s


def table2_section(table: StoreTable, out: Path) -> Section:
    """Fig 5: the best optimum of each Table 2 case beside the paper's model and Table 2."""
    s = Section(
        "Fig 5: the Table 2 cases",
        "Gait diagram and GRFs of the best optimum of each single-speed Table 2 case at its "
        "measured U'_H and D', c'_1D = 3e-3 (the paper's Fig 5 A: ridgeback_mix, B: dalmatian; "
        "C and D: the same labrador optimum against two empirical sources; the Malinois of "
        "Table 2 has no single speed and is Fig 8). Limbs relabelled by the paper's "
        "transformation.",
    )
    s.draw("Fig 5", fig5_cases, table, out)
    letters = {"ridgeback_mix": "A", "dalmatian": "B", "labrador": "C-D"}
    rows = []
    for c in table.table2_cases():
        o, t2, model = table.best(c.key), paper.TABLE2[c.preset], paper.FIG5_MODEL[c.preset]
        rows.append(
            {
                "fig5_panel": letters[c.preset],
                "preset": c.preset,
                "speed": c.speed,
                "cost_of_transport": o.cost_of_transport,
                "gait": o.gait,
                "paper_gait": _value(model["gait"], s),
                "table2_gait": t2.classification,
                "pair_lag": o.pair_lag,
                "table2_pair_lag": t2.pair_lag,
                "duty_factor_hind": o.duty_factor_hind,
                "table2_duty_factor_hind": t2.duty_hind,
                "duty_factor_fore": o.duty_factor_fore,
                "table2_duty_factor_fore": t2.duty_fore,
                "grf_humps_fore": o.grf_humps_fore,
                "grf_humps_hind": o.grf_humps_hind,
                "paper_grf_humps": _value(model["grf_humps"], s),
                "mechanics": o.mechanics,
                "paper_mechanics": _value(model.get("mechanics"), s),
            }
        )
    s.table(out, "fig5_table2_cases.csv", rows)
    if rows:
        s.cited.append(_TABLE2)
        s.lines.append(f"Table 2 columns are empirical ({paper.TABLE2_WHERE}).")
    return s


def walk_trot_transition(best: list[Optimum]) -> str:
    """Where the best optimum per speed (``best``, by speed) first becomes a two-beat run."""
    first = next((i for i, o in enumerate(best) if o.gait in RUNS), None)
    if first is None:
        return f"no two-beat run among the best optima up to U'_H = {best[-1].speed:g}"
    if first == 0:
        return f"already a {best[0].gait} at the slowest speed, U'_H = {best[0].speed:g}"
    before = best[first - 1]
    return (
        f"between U'_H = {before.speed:g} ({before.gait}) and {best[first].speed:g} "
        f"({best[first].gait})"
    )


def speed_section(table: StoreTable, out: Path) -> Section:
    """Fig 8: the best optimum per speed beside the paper's statements at that speed."""
    s = Section(
        "Fig 8: gait against speed",
        "The best optimum at each speed of one morphology and c'_1D (the paper's: the Belgian "
        "Malinois, D' = 1.04 + 1.36 U'_H, c'_1D = 3e-3). The paper's values are the statements "
        "of its text at each speed; its empirical curves of [40] are drawn, not stated, and are "
        "not reproduced.",
    )
    s.draw("Fig 8", fig8_speed, table, out)
    runs = table.speed_sweep()
    ours = bool(runs) and paper_malinois(runs)
    best = [table.best(c.key) for c in runs]
    rows = []
    for c, o in zip(runs, best, strict=True):
        stated = paper.speed_statements(c.speed) if ours else {}
        rows.append(
            {
                "condition": c.key,
                "speed": c.speed,
                "stride_length": c.stride_length,
                "cost_of_transport": o.cost_of_transport,
                "gait": o.gait,
                "paper_gait": _value(stated.get("gait"), s),
                "duty_factor_mean": o.duty_factor_mean,
                "paper_duty_factor_mean": _value(stated.get("duty_factor"), s),
                "duty_factor_hind": o.duty_factor_hind,
                "duty_factor_fore": o.duty_factor_fore,
                "hind_lag": o.hind_lag,
                "pair_lag": o.pair_lag,
                "paper_pair_lag": _value(stated.get("pair_lag"), s),
                "fore_lag": o.fore_lag,
            }
        )
    s.table(out, "fig8_speed_sweep.csv", rows)
    if best and not ours:
        s.lines.append(_NOT_OURS.format(case=_MALINOIS))
    if best and ours:
        band = paper.SPEED_SWEEP["walk_trot_transition"]
        empirical = paper.SPEED_SWEEP["empirical_walk_trot_transition"]
        s.cited += [band, empirical]
        s.lines.append(
            f"Walk-trot transition, measured: {walk_trot_transition(best)}; paper (model): "
            f"between U'_H = {band.text().replace('-', ' and ')}; empirical [40]: "
            f"{empirical.text()}."
        )
    return s


def lag_space_section(table: StoreTable, out: Path) -> Section:
    """Fig 9: the spread of local optima in phase-lag space, per condition."""
    s = Section(
        "Fig 9: local optima in [HL, PL, FL] space",
        "Every valid local optimum of each condition shown, coloured by J_tot relative to the "
        "condition's best (the paper colours CoT - min CoT); lags untransformed as in the paper "
        "(raw_pair_lag, raw_fore_lag: the limbs as the optimiser labelled them). The paper's "
        "clusters are its Malinois' (text on Fig 9).",
    )
    s.draw("Fig 9", fig9_lag_space, table, out)
    rows = []
    for c in fig9_conditions(table):
        optima, best = table.of(c.key), table.best(c.key)
        clusters = paper.fig9_clusters_near(c.speed) if paper_malinois([c]) else []
        rows.append(
            {
                "condition": c.key,
                "speed": c.speed,
                "valid_optima": len(optima),
                "gaits": gait_classes(optima),
                "max_relative_cost_of_transport": max(o.relative_cost_of_transport for o in optima),
                "best_hind_lag": best.hind_lag,
                "best_raw_pair_lag": best.raw_pair_lag,
                "best_raw_fore_lag": best.raw_fore_lag,
                "paper_clusters": "; ".join(_value(v, s) for v in clusters) or None,
            }
        )
    s.table(out, "fig9_lag_space.csv", rows)
    return s


def cost_section(table: StoreTable, out: Path) -> Section:
    """Fig 10: the spread of J_tot of the valid optima per speed."""
    s = Section(
        "Fig 10: cost of transport against speed",
        "Minimum, quartiles, median and maximum of J_tot over the valid optima at each speed of "
        "the speed sweep, and their standard deviation relative to the minimum (Fig 10B).",
    )
    s.draw("Fig 10", fig10_cost, table, out)
    runs = table.speed_sweep()
    ours = bool(runs) and paper_malinois(runs)
    rows = []
    for c in runs:
        spread = cost_spread(table.of(c.key))
        stated = paper.speed_statements(c.speed).get("cost_of_transport") if ours else None
        rows.append(
            {
                "condition": c.key,
                "speed": c.speed,
                "valid_optima": len(table.of(c.key)),
                **{f"cost_of_transport_{k}": v for k, v in spread.items() if k != "sd"},
                "cost_of_transport_sd_over_min": spread["sd"] / spread["min"],
                "paper_cost_of_transport_min": _value(stated, s),
            }
        )
    s.table(out, "fig10_cost_vs_speed.csv", rows)
    if rows and not ours:
        s.lines.append(_NOT_OURS.format(case=_MALINOIS))
    if rows and ours:
        trend = paper.COST_OF_TRANSPORT["increases_with_speed"]
        skew = paper.COST_OF_TRANSPORT["skewed"]
        s.cited += [trend, skew, paper.COST_OF_TRANSPORT["trot_at_2.8"]]
        column = {k: [r[f"cost_of_transport_{k}"] for r in rows] for k in ("min", "median", "max")}
        rising = {k: bool(np.all(np.diff(column[k]) > 0)) for k in ("min", "median")}
        position = [
            (median - low) / (high - low)
            for low, median, high in zip(
                column["min"], column["median"], column["max"], strict=True
            )
            if high > low
        ]
        s.lines += [
            f"Minimum J_tot rises with every speed step: {_fmt(rising['min'])}; median: "
            f"{_fmt(rising['median'])} (paper: \u201c{trend.quote}\u201d).",
            "Median position between minimum (0) and maximum (1), mean over speeds: "
            f"{_fmt(float(np.mean(position)) if position else None)} (paper: {skew.value}).",
            f"Paper: CoT 0.56 of the optimal trot and 0.58 of a gallop at U'_H = "
            f"{paper.COST_SPEED:g} (red in the figure).",
        ]
    return s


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
        "local optima. Each condition's best is its lowest-J_tot valid solve, refined solves "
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
    sections = [
        section(table, out)
        for section in (
            force_rate_section,
            table2_section,
            speed_section,
            lag_space_section,
            cost_section,
        )
    ]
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
