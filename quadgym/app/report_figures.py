"""The report's figures (paper Fig 3-5, 8-10), drawn from a store's table of optima.

Each ``fig*`` function takes a :class:`~quadgym.app.store_table.StoreTable`, writes its PNG(s) into
``out_dir`` and returns their paths, or raises :class:`MissingData` saying what the store lacks.
Figures are built without ``pyplot`` (as in :mod:`quadgym.plots`), so they render through Agg
and need no closing. The paper's stated values (:mod:`quadgym.paper_values`) are drawn in red:
lines and bands for ranges, open markers for points; empirical dog data dotted, the paper's model
results dashed. Stride figures of single solutions reuse :mod:`quadgym.plots`.

Phase lags are fractions of the stride, U'_H = U / sqrt(g l_Hmax) (Eq 28), forces in m g,
J_tot per body weight and distance (Eq 19).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.image import imsave

from quadgym import paper_values as paper
from quadgym.app.store_table import (
    ConditionRun,
    Optimum,
    StoreTable,
    paper_dalmatian,
    paper_malinois,
)
from quadgym.gait import contact_intervals, longest_stance, stance_samples
from quadgym.plots import gait_diagram, grf_figure
from quadgym.trajectory import LIMBS, Trajectory

__all__ = [
    "MissingData",
    "fig3_grf",
    "fig4_force_rate",
    "fig5_cases",
    "fig8_speed",
    "fig9_conditions",
    "fig9_lag_space",
    "fig10_cost",
    "cost_spread",
    "load_optimum",
]

PAPER = "tab:red"
DPI = 120
#: Most conditions Fig 9 shows (one row each).
FIG9_ROWS = 6
_GAIT_COLOURS = {
    "lateral couplets": "tab:cyan",
    "singlefoot": "tab:blue",
    "diagonal couplets": "tab:purple",
    "trot": "tab:orange",
    "pace": "tab:brown",
    "asymmetric": "tab:green",
}


class MissingData(Exception):
    """The store lacks what a figure needs; the message says what."""


def _g(value: float | None) -> str:
    """A number for a title, ``?`` if the store lacks it."""
    return "?" if value is None else f"{value:g}"


def _save(fig: Figure, path: Path) -> Path:
    fig.savefig(path, dpi=DPI)
    return path


def load_optimum(optimum: Optimum) -> Trajectory | None:
    """The stored trajectory of ``optimum``, limbs relabelled by the paper's transformation.

    The planar model's two forelimbs act at the same shoulder, so swapping the LF and RF columns
    gives the same motion with the labels of :class:`~quadgym.gait.GaitSummary` (lateral
    sequence walks, trots). None if the solution file is missing or unreadable.
    """
    if optimum.solution is None or not Path(optimum.solution).is_file():
        return None
    from quadgym.optim.solution_file import load_trajectory  # optim depends on quadgym, not back

    try:
        trajectory = load_trajectory(Path(optimum.solution))
    except (OSError, KeyError, ValueError, TypeError):
        return None
    if not optimum.forelimbs_swapped:
        return trajectory
    order = [0, 1, 3, 2]
    rate = trajectory.force_rate
    return replace(
        trajectory,
        force=trajectory.force[:, order],
        foot=trajectory.foot[:, order],
        force_rate=None if rate is None else rate[:, order],
    )


def _bests(table: StoreTable, runs: list[ConditionRun]) -> list[Optimum]:
    return [table.best(c.key) for c in runs]


def _no_c1d_sweep(table: StoreTable) -> MissingData:
    values = sorted(
        {
            c.force_rate_coefficient_dalmatian
            for c in table.conditions
            if c.force_rate_coefficient_dalmatian is not None
        }
    )
    return MissingData(
        "needs valid optima at two c'_1D values or more for one morphology, U'_H and D'; "
        f"the store has c'_1D = {', '.join(f'{v:g}' for v in values) or 'none'}"
    )


def _no_speed_sweep(table: StoreTable) -> MissingData:
    values = sorted({c.speed for c in table.conditions if c.speed is not None})
    return MissingData(
        "needs valid optima at two speeds or more for one morphology and c'_1D; the store has "
        f"U'_H = {', '.join(f'{v:g}' for v in values) or 'none'}"
    )


# -- Fig 3-4: force-rate sweep -----------------------------------------------------------------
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
    loaded = [(o, load_optimum(o)) for o in _bests(table, runs)]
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
        f"U'_H = {_g(case.speed)}); paper: double hump at every c'_1D"
    )
    return [_save(fig, Path(out_dir) / "fig3_grf_vs_force_rate.png")]


def fig4_force_rate(table: StoreTable, out_dir: Path) -> list[Path]:
    """Fig 4: duty factors, Pair Lag and force-rate share of the best optimum against c'_1D.

    For the paper's case (Dalmatian, U'_H = 0.39) Table 2's empirical DFh, DFf, PL ([37]) are
    dotted lines, the paper's model PL ~ 0.25 dashed and its force-rate shares 12/24/33 % red
    open markers.
    """
    runs = table.force_rate_sweep()
    if not runs:
        raise _no_c1d_sweep(table)
    best = _bests(table, runs)
    c1d = np.array([o.force_rate_coefficient_dalmatian for o in best])
    fig = Figure(figsize=(12, 3.6), layout="constrained")
    ax_df, ax_pl, ax_share = fig.subplots(1, 3, sharex=True)
    ax_df.plot(
        c1d, _values(best, "duty_factor_hind"), "o-", color="tab:blue", label="hind (measured)"
    )
    ax_df.plot(
        c1d, _values(best, "duty_factor_fore"), "s-", color="tab:orange", label="fore (measured)"
    )
    ax_pl.plot(c1d, _values(best, "pair_lag"), "o-", color="k", label="PL (measured)")
    share = _values(best, "force_rate_share") * 100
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
        f"Fig 4: best optimum per c'_1D ({runs[0].preset or 'custom'}, U'_H = {_g(runs[0].speed)})"
    )
    return [_save(fig, Path(out_dir) / "fig4_force_rate_sweep.png")]


def _values(optima: list[Optimum], name: str) -> np.ndarray:
    """``optima``'s attribute ``name`` as a float array, NaN where missing."""
    return np.array([np.nan if getattr(o, name) is None else getattr(o, name) for o in optima])


# -- Fig 5: the Table 2 cases ------------------------------------------------------------------
def _rgba(fig: Figure) -> np.ndarray:
    canvas = FigureCanvasAgg(fig)
    fig.set_dpi(DPI)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())


def _stack(images: list[np.ndarray]) -> np.ndarray:
    """Images stacked top to bottom, each padded with white to the widest on the right."""
    width = max(im.shape[1] for im in images)
    padded = [
        np.pad(im, ((0, 0), (0, width - im.shape[1]), (0, 0)), constant_values=255) for im in images
    ]
    return np.concatenate(padded, axis=0)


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
            f"{_num(optimum.pair_lag)}, DFh {_num(optimum.duty_factor_hind)}, DFf "
            f"{_num(optimum.duty_factor_fore)}, J_tot {optimum.cost_of_transport:.4f}\n"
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
        imsave(path, _stack([_rgba(diagram), _rgba(grf)]), dpi=DPI)
        paths.append(path)
    if not paths:
        raise MissingData("no solution file (.npz) for the best optimum of any Table 2 case")
    return paths


def _num(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.2f}"


# -- Fig 8: gait against speed -----------------------------------------------------------------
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
    best = _bests(table, runs)
    speed = np.array([o.speed for o in best])
    gaits = [o.gait or "unknown" for o in best]
    fig = Figure(figsize=(13, 4.8), layout="constrained")
    ax_df, ax_phase, ax_sym = fig.subplots(1, 3, sharex=True)
    margin = 0.05 * (speed.max() - speed.min())
    for ax in (ax_df, ax_phase, ax_sym):
        ax.set_xlim(speed.min() - margin, speed.max() + margin)
    ax_df.plot(speed, _values(best, "duty_factor_hind"), "-", color="0.6", lw=1, label="hind")
    ax_df.plot(speed, _values(best, "duty_factor_fore"), "--", color="0.6", lw=1, label="fore")
    for gait in dict.fromkeys(gaits):
        pick = [g == gait for g in gaits]
        colour = _GAIT_COLOURS.get(gait, "0.4")
        ax_df.plot(
            speed[pick], _values(best, "duty_factor_mean")[pick], "o", color=colour, label=gait
        )
    hl, pl, fl = (_values(best, k) for k in ("hind_lag", "pair_lag", "fore_lag"))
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
    c1d = _g(runs[0].force_rate_coefficient_dalmatian)
    title = f"Fig 8: best optimum per speed ({runs[0].preset or 'custom'}, c'_1D = {c1d})"
    return _finish_speed_figure(fig, title, ours, Path(out_dir) / "fig8_speed_sweep.png")


def _finish_speed_figure(fig, title: str, ours: bool, path: Path) -> list[Path]:
    """Title a speed-sweep figure (saying whether paper values are drawn) and save it."""
    fig.suptitle(title + ("; red: paper" if ours else "; not the paper's case, no paper values"))
    return [_save(fig, path)]


# -- Fig 9: local optima in phase-lag space ----------------------------------------------------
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
            f"{run.key}: U'_H = {_g(run.speed)}, {len(optima)} of {len(table.of(run.key))} "
            "valid optima (the rest lack lags)" + (" (red: paper's clusters)" if clusters else ""),
            loc="left",
            fontsize=9,
        )
    fig.colorbar(points, ax=axes, label="relative cost J_tot / best J_tot", shrink=0.8)
    fig.suptitle(
        "Fig 9: valid local optima in [HL, PL, FL] "
        + ("(untransformed, as in the paper)" if raw else "(transformed: records lack the swap)")
        + "; star: best"
    )
    return [_save(fig, Path(out_dir) / "fig9_lag_space.png")]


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
