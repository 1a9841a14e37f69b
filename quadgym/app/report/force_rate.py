"""Fig 3-4 of the paper: the best optimum at each force-rate coefficient c'_1D of one problem,
beside the paper's Dalmatian (U'_H = 0.39, D' = 1.21).

Fig 3A is the vertical GRF over stance [m g], fore and hind; Fig 4 the duty factors, Pair Lag
(fractions of the stride) and the force-rate share of J_tot (Eq 18 over Eq 19) against c'_1D.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from quadgym import paper_values as paper
from quadgym.app.report.drawing import (
    PAPER,
    MissingData,
    bests,
    load_optimum,
    save,
    title_number,
    values,
)
from quadgym.app.report.section import NOT_OURS, TABLE2_CITED, Section, cite
from quadgym.app.store_table import StoreTable, paper_dalmatian
from quadgym.gait import contact_intervals, longest_stance, stance_samples
from quadgym.trajectory import LIMBS, Trajectory

__all__ = ["fig3_grf", "fig4_force_rate", "force_rate_section"]


def _no_c1d_sweep(table: StoreTable) -> MissingData:
    found = sorted(
        {
            c.force_rate_coefficient_dalmatian
            for c in table.conditions
            if c.force_rate_coefficient_dalmatian is not None
        }
    )
    return MissingData(
        "needs valid optima at two c'_1D values or more for one morphology, U'_H and D'; "
        f"the store has c'_1D = {', '.join(f'{v:g}' for v in found) or 'none'}"
    )


def _stance_grf(trajectory: Trajectory, limb: str, threshold: float):
    """Time since touchdown [stride] and vertical GRF [m g] over ``limb``'s longest stance."""
    j = LIMBS.index(limb)
    stance = longest_stance(contact_intervals(trajectory.time, trajectory.force, threshold)[j])
    if stance is None:
        return np.array([]), np.array([])
    samples = stance_samples(trajectory.time, stance)
    t = trajectory.time
    phase = (t[samples] - t[0]) / (t[-1] - t[0])
    return (phase - stance[0]) % 1.0, trajectory.grf[samples, j, 1]


def fig3_grf(table: StoreTable, out_dir: Path) -> list[Path]:
    """Fig 3A: vertical GRF over stance of the best optimum at each c'_1D, fore and hind.

    One curve per c'_1D of :meth:`~quadgym.app.store_table.StoreTable.force_rate_sweep`, from
    the stored trajectory of its best optimum, limbs transformed (LF, LH), coloured by log c'_1D.
    """
    runs = table.force_rate_sweep()
    if not runs:
        raise _no_c1d_sweep(table)
    loaded = [(o, load_optimum(o)) for o in bests(table, runs)]
    loaded = [(o, tr) for o, tr in loaded if tr is not None]
    if not loaded:
        raise MissingData("no solution file (.npz) for the best optimum at any c'_1D")
    fig = Figure(figsize=(9, 3.6), layout="constrained")
    axes = fig.subplots(1, 2, sharey=True)
    logs = np.log10([o.force_rate_coefficient_dalmatian for o, _ in loaded])
    norm = Normalize(logs.min() - 0.5, logs.max() + 0.5)
    for (optimum, trajectory), log_c in zip(loaded, logs, strict=True):
        colour = colormaps["viridis"](norm(log_c))
        for ax, limb in zip(axes, ("LF", "LH"), strict=True):
            x, f = _stance_grf(trajectory, limb, optimum.contact_threshold)
            ax.plot(
                x, f, color=colour, label=f"c'_1D = {optimum.force_rate_coefficient_dalmatian:g}"
            )
    for ax, name in zip(axes, ("forelimb (LF)", "hindlimb (LH)"), strict=True):
        ax.set(title=name, xlabel="time since touchdown [fraction of stride]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("vertical GRF [m g]")
    axes[1].legend(fontsize=8)
    case = runs[0]
    fig.suptitle(
        f"Fig 3A: GRF of the best optimum per c'_1D ({case.preset or 'custom'}, "
        f"U'_H = {title_number(case.speed)}); paper: double hump at every c'_1D"
    )
    return [save(fig, Path(out_dir) / "fig3_grf_vs_force_rate.png")]


def fig4_force_rate(table: StoreTable, out_dir: Path) -> list[Path]:
    """Fig 4: duty factors, Pair Lag and force-rate share of the best optimum against c'_1D.

    For the paper's case (Dalmatian, U'_H = 0.39) Table 2's empirical DFh, DFf, PL ([37]) are
    dotted lines, the paper's model PL ~ 0.25 dashed and its force-rate shares 12/24/33 % red
    open markers.
    """
    runs = table.force_rate_sweep()
    if not runs:
        raise _no_c1d_sweep(table)
    best = bests(table, runs)
    c1d = np.array([o.force_rate_coefficient_dalmatian for o in best])
    fig = Figure(figsize=(12, 3.6), layout="constrained")
    ax_df, ax_pl, ax_share = fig.subplots(1, 3, sharex=True)
    ax_df.plot(
        c1d, values(best, "duty_factor_hind"), "o-", color="tab:blue", label="hind (measured)"
    )
    ax_df.plot(
        c1d, values(best, "duty_factor_fore"), "s-", color="tab:orange", label="fore (measured)"
    )
    ax_pl.plot(c1d, values(best, "pair_lag"), "o-", color="k", label="PL (measured)")
    share = values(best, "force_rate_share") * 100
    ax_share.plot(c1d, share, "o-", color="k", label="measured")
    if paper_dalmatian(runs):
        t2 = paper.TABLE2["dalmatian"]
        ax_df.axhline(
            t2.duty_hind, ls=":", color="tab:blue", label=f"Table 2 DFh {t2.duty_hind} [37]"
        )
        ax_df.axhline(
            t2.duty_fore, ls=":", color="tab:orange", label=f"Table 2 DFf {t2.duty_fore} [37]"
        )
        ax_pl.axhline(t2.pair_lag, ls=":", color=PAPER, label=f"Table 2 PL {t2.pair_lag} [37]")
        model_pl = paper.DALMATIAN_MODEL["pair_lag"].value
        ax_pl.axhline(model_pl, ls="--", color=PAPER, label=f"paper model ~{model_pl}")
        stated = paper.FORCE_RATE_SHARE
        ax_share.plot(
            list(stated),
            [100 * s.value for s in stated.values()],
            "o",
            mfc="none",
            mec=PAPER,
            ms=10,
            mew=2,
            label="paper (12/24/33 %)",
        )
    ax_df.set(ylabel="duty factor", title="A: duty factors")
    ax_pl.set(ylabel="Pair Lag PL [stride]", title="B: Pair Lag")
    ax_share.set(ylabel="force-rate share of J_tot [%]", title="C: force-rate share")
    for ax in (ax_df, ax_pl, ax_share):
        ax.set_xscale("log")
        ax.set_xlabel("c'_1D")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(
        f"Fig 4: best optimum per c'_1D ({runs[0].preset or 'custom'}, "
        f"U'_H = {title_number(runs[0].speed)})"
    )
    return [save(fig, Path(out_dir) / "fig4_force_rate_sweep.png")]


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
                "paper_force_rate_share": cite(share, s),
                "gait": o.gait,
                "paper_gait": cite(model["gait"], s) if ours else None,
                "pair_lag": o.pair_lag,
                "paper_pair_lag": cite(model["pair_lag"], s) if ours else None,
                "table2_pair_lag": t2.pair_lag if ours else None,
                "duty_factor_hind": o.duty_factor_hind,
                "table2_duty_factor_hind": t2.duty_hind if ours else None,
                "duty_factor_fore": o.duty_factor_fore,
                "table2_duty_factor_fore": t2.duty_fore if ours else None,
                "grf_humps_fore": o.grf_humps_fore,
                "grf_humps_hind": o.grf_humps_hind,
                "paper_grf_humps": cite(model["grf_humps"], s) if ours else None,
            }
        )
    s.table(out, "fig4_force_rate_sweep.csv", rows)
    if rows and not ours:
        s.lines.append(NOT_OURS.format(case="the Dalmatian at U'_H = 0.39, D' = 1.21"))
    if ours:
        s.cited.append(TABLE2_CITED)
        s.lines.append(f"Table 2 values are empirical, {paper.TABLE2_WHERE}, column {t2.source}.")
    return s
