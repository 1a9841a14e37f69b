"""Fig 5 of the paper: the best optimum of each single-speed Table 2 case (ridgeback_mix,
dalmatian, labrador at its measured U'_H and D', c'_1D = 3e-3), its gait diagram and GRFs
[m g] beside the paper's model and Table 2's empirical gait, PL, DFh and DFf (fractions of the
stride)."""

from __future__ import annotations

from pathlib import Path

from matplotlib.image import imsave

from quadgym import paper_values as paper
from quadgym.app.report.drawing import DPI, MissingData, load_optimum, rgba, stack, two_decimals
from quadgym.app.report.section import TABLE2_CITED, Section, cite
from quadgym.app.store_table import StoreTable
from quadgym.plots import gait_diagram, grf_figure

__all__ = ["fig5_cases", "table2_section"]


def fig5_cases(table: StoreTable, out_dir: Path) -> list[Path]:
    """Fig 5: gait diagram and GRFs of the best optimum of each Table 2 case, one PNG each.

    The panels are :func:`quadgym.plots.gait_diagram` and :func:`quadgym.plots.grf_figure` of the
    stored trajectory (limbs transformed), stacked; the title gives the paper's gait and Table 2's
    PL, DFh, DFf. Cases: :meth:`~quadgym.app.store_table.StoreTable.table2_cases`.
    """
    runs = table.table2_cases()
    if not runs:
        raise MissingData(
            "needs a Table 2 case (ridgeback_mix, dalmatian or labrador at its measured U'_H "
            "and D', c'_1D = 3e-3) with a valid optimum; the store has none"
        )
    paths = []
    for run in runs:
        optimum = table.best(run.key)
        trajectory = load_optimum(optimum)
        if trajectory is None:
            continue
        t2, model = paper.TABLE2[run.preset], paper.FIG5_MODEL[run.preset]
        diagram = gait_diagram(trajectory, optimum.contact_threshold)
        diagram.suptitle(
            f"Fig 5, {run.preset} (U'_H = {run.speed:g}): {optimum.gait}, PL "
            f"{two_decimals(optimum.pair_lag)}, DFh {two_decimals(optimum.duty_factor_hind)}, DFf "
            f"{two_decimals(optimum.duty_factor_fore)}, J_tot {optimum.cost_of_transport:.4f}\n"
            f"paper: {model['gait'].value}; Table 2 {t2.source}: {t2.gait}, PL {t2.pair_lag}, "
            f"DFh {t2.duty_hind}, DFf {t2.duty_fore}",
            fontsize=9,
        )
        grf = grf_figure(trajectory)
        grf.suptitle(
            f"GRF humps fore / hind: {optimum.grf_humps_fore} / {optimum.grf_humps_hind} "
            f"(paper: {model['grf_humps'].value})",
            fontsize=10,
        )
        path = Path(out_dir) / f"fig5_{run.preset}.png"
        imsave(path, stack([rgba(diagram), rgba(grf)]), dpi=DPI)
        paths.append(path)
    if not paths:
        raise MissingData("no solution file (.npz) for the best optimum of any Table 2 case")
    return paths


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
                "paper_gait": cite(model["gait"], s),
                "table2_gait": t2.classification,
                "pair_lag": o.pair_lag,
                "table2_pair_lag": t2.pair_lag,
                "duty_factor_hind": o.duty_factor_hind,
                "table2_duty_factor_hind": t2.duty_hind,
                "duty_factor_fore": o.duty_factor_fore,
                "table2_duty_factor_fore": t2.duty_fore,
                "grf_humps_fore": o.grf_humps_fore,
                "grf_humps_hind": o.grf_humps_hind,
                "paper_grf_humps": cite(model["grf_humps"], s),
                "mechanics": o.mechanics,
                "paper_mechanics": cite(model.get("mechanics"), s),
            }
        )
    s.table(out, "fig5_table2_cases.csv", rows)
    if rows:
        s.cited.append(TABLE2_CITED)
        s.lines.append(f"Table 2 columns are empirical ({paper.TABLE2_WHERE}).")
    return s
