"""Fig 8 and Fig 10 of the paper: the optima of one morphology and c'_1D against speed, beside
the paper's Belgian Malinois (D' = 1.04 + 1.36 U'_H, c'_1D = 3e-3), and where the best optimum
turns from a walk into a two-beat run (the walk-trot transition, Results).

Fig 8 is the best optimum's duty factor and phase offsets (fractions of the stride) per speed
U'_H = U / sqrt(g l_Hmax) (Eq 28); Fig 10 the spread of J_tot (Eq 19, per body weight and
distance) over the valid optima per speed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from quadgym import paper_values as paper
from quadgym.app.report.drawing import (
    GAIT_COLOURS,
    PAPER,
    MissingData,
    bests,
    save,
    title_number,
    values,
)
from quadgym.app.report.section import NOT_OURS, Section, cite
from quadgym.app.store_table import RUNS, Optimum, StoreTable, paper_malinois
from quadgym.tables import format_cell

__all__ = [
    "cost_section",
    "cost_spread",
    "fig8_speed",
    "fig10_cost",
    "speed_section",
    "walk_trot_transition",
]

_MALINOIS = "the Belgian Malinois, D' = 1.04 + 1.36 U'_H, c'_1D = 3e-3"


def _no_speed_sweep(table: StoreTable) -> MissingData:
    found = sorted({c.speed for c in table.conditions if c.speed is not None})
    return MissingData(
        "needs valid optima at two speeds or more for one morphology and c'_1D; the store has "
        f"U'_H = {', '.join(f'{v:g}' for v in found) or 'none'}"
    )


def _mark_transitions(ax, labels: bool) -> None:
    """The paper's walk-trot band (model) and the empirical transitions of [40] (S1 Fig)."""
    low, high = paper.SPEED_SWEEP["walk_trot_transition"].value
    ax.axvspan(low, high, color=PAPER, alpha=0.15, label="paper: walk-trot" if labels else None)
    empirical = paper.SPEED_SWEEP["empirical_walk_trot_transition"].value
    ax.axvline(empirical, color=PAPER, ls=":", label="walk-trot [40]" if labels else None)
    gallop = paper.SPEED_SWEEP["empirical_trot_gallop_transition"].value
    left, right = ax.get_xlim()
    if left <= gallop <= right:
        ax.axvline(gallop, color=PAPER, ls="-.", label="trot-gallop [40]" if labels else None)


def _legend_below(ax) -> None:
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3)


def _finish_speed_figure(fig, title: str, ours: bool, path: Path) -> list[Path]:
    """Title a speed-sweep figure (saying whether paper values are drawn) and save it."""
    fig.suptitle(title + ("; red: paper" if ours else "; not the paper's case, no paper values"))
    return [save(fig, path)]


# -- Fig 8: gait against speed -----------------------------------------------------------------
def fig8_speed(table: StoreTable, out_dir: Path) -> list[Path]:
    """Fig 8: duty factor, phase offsets, Hind and Fore Lag of the best optimum per speed.

    (A) mean duty factor, coloured by gait class, fore and hind as grey lines; (B) phase offsets
    after LH touchdown of RH (= HL), LF (= PL) and RF (= PL + FL, mod 1); (C) HL and FL, 0.5
    being symmetry. For the paper's case (:func:`paper_malinois`) its statements are drawn in
    red: duty factor ~0.6 below U'_H = 0.5, PL 0.23-0.27 at low speeds, the empirical walking PL
    0.16 +- 0.05 of [40], the walk-trot band 0.65-0.7 and the transitions of [40].
    """
    runs = table.speed_sweep()
    if not runs:
        raise _no_speed_sweep(table)
    ours = paper_malinois(runs)
    best = bests(table, runs)
    speed = np.array([o.speed for o in best])
    gaits = [o.gait or "unknown" for o in best]
    fig = Figure(figsize=(13, 4.8), layout="constrained")
    ax_df, ax_phase, ax_sym = fig.subplots(1, 3, sharex=True)
    margin = 0.05 * (speed.max() - speed.min())
    for ax in (ax_df, ax_phase, ax_sym):
        ax.set_xlim(speed.min() - margin, speed.max() + margin)
    ax_df.plot(speed, values(best, "duty_factor_hind"), "-", color="0.6", lw=1, label="hind")
    ax_df.plot(speed, values(best, "duty_factor_fore"), "--", color="0.6", lw=1, label="fore")
    for gait in dict.fromkeys(gaits):
        pick = [g == gait for g in gaits]
        colour = GAIT_COLOURS.get(gait, "0.4")
        ax_df.plot(
            speed[pick], values(best, "duty_factor_mean")[pick], "o", color=colour, label=gait
        )
    hl, pl, fl = (values(best, k) for k in ("hind_lag", "pair_lag", "fore_lag"))
    for offset, marker, limb in ((hl, "^", "RH"), (pl, "o", "LF"), ((pl + fl) % 1.0, "s", "RF")):
        ax_phase.plot(speed, offset, marker, color="k", mfc="none", ms=8, label=limb)
    ax_sym.plot(speed, hl, "^-", color="tab:blue", label="Hind Lag")
    ax_sym.plot(speed, fl, "v-", color="tab:orange", label="Fore Lag")
    ax_sym.axhline(0.5, color="0.5", lw=0.8, ls="--", label="symmetry (0.5)")
    if ours:
        s = paper.SPEED_SWEEP
        if speed.min() < 0.5:
            ax_df.hlines(
                s["slow_duty_factor"].value,
                speed.min(),
                0.5,
                colors=PAPER,
                ls="--",
                label="paper ~0.6",
            )
        walk_end = s["clear_singlefoot_below"].value
        if speed.min() < walk_end:
            low, high = s["slow_pair_lag"].value
            ax_phase.fill_between(
                [speed.min(), walk_end],
                low,
                high,
                color=PAPER,
                alpha=0.3,
                label="paper PL 0.23-0.27",
            )
            mean, sd = s["empirical_walk_pair_lag"].value, s["empirical_walk_pair_lag_sd"].value
            ax_phase.errorbar(
                [speed.min()],
                [mean],
                [sd],
                fmt="D",
                color=PAPER,
                mfc="none",
                capsize=4,
                label="walk PL 0.16 [40]",
            )
        for i, ax in enumerate((ax_df, ax_phase, ax_sym)):
            _mark_transitions(ax, labels=i == 0)
    ax_df.set(ylabel="duty factor", title="A: mean duty factor (colour: gait)")
    ax_phase.set(ylabel="phase offset after LH touchdown [stride]", title="B: phase offsets")
    ax_sym.set(ylabel="phase lag [stride]", title="C: Hind and Fore Lag")
    for ax in (ax_phase, ax_sym):
        ax.set_ylim(0, 1)
    for ax in (ax_df, ax_phase, ax_sym):
        ax.set_xlabel("U'_H")
        ax.grid(alpha=0.3)
        _legend_below(ax)
    c1d = title_number(runs[0].force_rate_coefficient_dalmatian)
    title = f"Fig 8: best optimum per speed ({runs[0].preset or 'custom'}, c'_1D = {c1d})"
    return _finish_speed_figure(fig, title, ours, Path(out_dir) / "fig8_speed_sweep.png")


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
                "paper_gait": cite(stated.get("gait"), s),
                "duty_factor_mean": o.duty_factor_mean,
                "paper_duty_factor_mean": cite(stated.get("duty_factor"), s),
                "duty_factor_hind": o.duty_factor_hind,
                "duty_factor_fore": o.duty_factor_fore,
                "hind_lag": o.hind_lag,
                "pair_lag": o.pair_lag,
                "paper_pair_lag": cite(stated.get("pair_lag"), s),
                "fore_lag": o.fore_lag,
            }
        )
    s.table(out, "fig8_speed_sweep.csv", rows)
    if best and not ours:
        s.lines.append(NOT_OURS.format(case=_MALINOIS))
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


# -- Fig 10: cost of transport against speed ---------------------------------------------------
def cost_spread(optima: list[Optimum]) -> dict[str, float]:
    """Minimum, quartiles, median, maximum and standard deviation of the optima's J_tot."""
    j = np.array([o.cost_of_transport for o in optima])
    q1, median, q3 = np.percentile(j, [25, 50, 75])
    return {
        "min": float(j.min()),
        "q1": float(q1),
        "median": float(median),
        "q3": float(q3),
        "max": float(j.max()),
        "sd": float(j.std()),
    }


def fig10_cost(table: StoreTable, out_dir: Path) -> list[Path]:
    """Fig 10: J_tot of the valid optima against speed: minimum, median, IQR and range.

    (A) minimum and median, interquartile band, min-max whiskers; (B) standard deviation of
    J_tot / minimum. For the paper's case (:func:`paper_malinois`) its CoT 0.56 (the optimal
    trot) and 0.58 (a gallop) at U'_H = 2.8 and the transitions of Fig 8 are drawn in red.
    """
    runs = table.speed_sweep()
    if not runs:
        raise _no_speed_sweep(table)
    speed = np.array([c.speed for c in runs])
    spread = [cost_spread(table.of(c.key)) for c in runs]
    get = {k: np.array([s[k] for s in spread]) for k in spread[0]}
    fig = Figure(figsize=(11, 4.8), layout="constrained")
    ax, ax_sd = fig.subplots(1, 2, sharex=True)
    ax.fill_between(speed, get["q1"], get["q3"], color="tab:blue", alpha=0.25, label="IQR")
    ax.errorbar(
        speed,
        get["median"],
        [get["median"] - get["min"], get["max"] - get["median"]],
        fmt="none",
        ecolor="0.4",
        capsize=3,
        label="min-max",
    )
    ax.plot(speed, get["median"], "o--", color="tab:blue", label="median")
    ax.plot(speed, get["min"], "s-", color="k", label="minimum")
    ax_sd.plot(speed, get["sd"] / get["min"], "o-", color="k", label="measured")
    ours = paper_malinois(runs)
    if ours:
        trot = paper.COST_OF_TRANSPORT["trot_at_2.8"].value
        gallop = paper.COST_OF_TRANSPORT["gallop_at_2.8"].value
        at = paper.COST_SPEED
        ax.plot(at, trot, "*", color=PAPER, ms=15, label=f"paper: optimal trot {trot}")
        ax.plot(at, gallop, "^", color=PAPER, mfc="none", ms=10, label=f"paper: a gallop {gallop}")
        for i, a in enumerate((ax, ax_sd)):
            _mark_transitions(a, labels=i == 0)
    ax.set(xlabel="U'_H", ylabel="J_tot (cost of transport)", title="A: J_tot of valid optima")
    ax_sd.set(xlabel="U'_H", ylabel="SD of J_tot / minimum J_tot", title="B: relative spread")
    for a in (ax, ax_sd):
        a.grid(alpha=0.3)
        _legend_below(a)
    title = f"Fig 10: cost of transport against speed ({runs[0].preset or 'custom'})"
    return _finish_speed_figure(fig, title, ours, Path(out_dir) / "fig10_cost_vs_speed.png")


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
                "paper_cost_of_transport_min": cite(stated, s),
            }
        )
    s.table(out, "fig10_cost_vs_speed.csv", rows)
    if rows and not ours:
        s.lines.append(NOT_OURS.format(case=_MALINOIS))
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
            f"Minimum J_tot rises with every speed step: {format_cell(rising['min'])}; median: "
            f"{format_cell(rising['median'])} (paper: \u201c{trend.quote}\u201d).",
            "Median position between minimum (0) and maximum (1), mean over speeds: "
            f"{format_cell(float(np.mean(position)) if position else None)} "
            f"(paper: {skew.value}).",
            f"Paper: CoT 0.56 of the optimal trot and 0.58 of a gallop at U'_H = "
            f"{paper.COST_SPEED:g} (red in the figure).",
        ]
    return s
