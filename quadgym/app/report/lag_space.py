"""Fig 9 of the paper: every valid local optimum of a condition in [HL, PL, FL] space (phase
lags, fractions of the stride), coloured by J_tot relative to the condition's best (Eq 19),
beside the clusters the paper's text gives for its Malinois at U'_H ~ 0.4 and ~ 1.2."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from quadgym import paper_values as paper
from quadgym.app.report.drawing import PAPER, MissingData, save, title_number
from quadgym.app.report.section import Section, cite
from quadgym.app.store_table import ConditionRun, Optimum, StoreTable, paper_malinois

__all__ = ["FIG9_ROWS", "fig9_conditions", "fig9_lag_space", "gait_classes", "lag_space_section"]

#: Most conditions Fig 9 shows (one row each).
FIG9_ROWS = 6


def fig9_conditions(table: StoreTable) -> list[ConditionRun]:
    """Up to :data:`FIG9_ROWS` conditions, evenly spread: the speed sweep's, else all."""
    runs = table.speed_sweep() or [c for c in table.conditions if table.of(c.key)]
    if len(runs) > FIG9_ROWS:
        pick = np.unique(np.linspace(0, len(runs) - 1, FIG9_ROWS).round().astype(int))
        runs = [runs[i] for i in pick]
    return runs


def fig9_lag_space(table: StoreTable, out_dir: Path) -> list[Path]:
    """Fig 9: every valid local optimum in [HL, PL, FL] space, coloured by relative cost.

    One row per condition (:func:`fig9_conditions`), three projections: PL against HL, PL against
    FL, FL against HL. As in the paper the lags are untransformed (the optimiser's labels), when
    every record says whether its forelimbs were swapped; else transformed (stated in the title).
    Colour: J_tot / J_tot of the condition's best; the best is a star. For the paper's case
    (:func:`paper_malinois`) the clusters its text gives at U'_H ~ 0.4 and ~ 1.2 are red open
    circles in the row of a speed within 0.05. Optima without lags (a limb that never lifts off)
    are left out and counted in the row's title.
    """
    runs = fig9_conditions(table)
    rows = [[o for o in table.of(c.key) if None not in (o.hind_lag, o.pair_lag)] for c in runs]
    if not any(rows):
        raise MissingData("no valid optimum with phase lags in the store")
    raw = all(o.raw_pair_lag is not None for row in rows for o in row)
    pl_name, fl_name = ("raw_pair_lag", "raw_fore_lag") if raw else ("pair_lag", "fore_lag")
    top = max(o.relative_cost_of_transport for row in rows for o in row)
    norm = Normalize(1.0, max(top, 1.0 + 1e-3))
    fig = Figure(figsize=(11, 3.2 * len(runs) + 0.6), layout="constrained")
    axes = np.atleast_2d(fig.subplots(len(runs), 3))
    pairs = ((0, 1), (2, 1), (0, 2))
    names = ("Hind Lag HL", "Pair Lag PL", "Fore Lag FL")
    for run, optima, row in zip(runs, rows, axes, strict=True):
        lags = np.array([[o.hind_lag, getattr(o, pl_name), getattr(o, fl_name)] for o in optima])
        cost = np.array([o.relative_cost_of_transport for o in optima])
        clusters = paper.fig9_clusters_near(run.speed) if paper_malinois([run]) else []
        for ax, (i, j) in zip(row, pairs, strict=True):
            if len(lags):
                points = ax.scatter(
                    lags[:, i], lags[:, j], c=cost, cmap="viridis", norm=norm, s=22, alpha=0.85
                )
                best = [o.best for o in optima]
                ax.plot(lags[best, i], lags[best, j], "*", color="k", ms=13, mfc="none")
            for stated in clusters:
                for point in stated.value:
                    ax.plot(point[i], point[j], "o", ms=16, mfc="none", mec=PAPER, mew=2)
            ax.set(xlim=(0, 1), ylim=(0, 1), xlabel=names[i], ylabel=names[j], aspect="equal")
            ax.grid(alpha=0.3)
        row[0].set_title(
            f"{run.key}: U'_H = {title_number(run.speed)}, {len(optima)} of "
            f"{len(table.of(run.key))} valid optima (the rest lack lags)"
            + (" (red: paper's clusters)" if clusters else ""),
            loc="left",
            fontsize=9,
        )
    fig.colorbar(points, ax=axes, label="relative cost J_tot / best J_tot", shrink=0.8)
    fig.suptitle(
        "Fig 9: valid local optima in [HL, PL, FL] "
        + ("(untransformed, as in the paper)" if raw else "(transformed: records lack the swap)")
        + "; star: best"
    )
    return [save(fig, Path(out_dir) / "fig9_lag_space.png")]


def gait_classes(optima: list[Optimum]) -> str:
    """Counts of the gait classes among ``optima``, most common first ("singlefoot 5, trot 1")."""
    counts = Counter(o.gait or "unknown" for o in optima)
    return ", ".join(f"{gait} {n}" for gait, n in counts.most_common())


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
                "paper_clusters": "; ".join(cite(v, s) for v in clusters) or None,
            }
        )
    s.table(out, "fig9_lag_space.csv", rows)
    return s
