"""Learning curves of training runs: cost of transport, speed ratio and strides survived
against env steps, from each run folder's ``evaluations.csv`` (written by
:mod:`quadgym.train.ppo`), one line per run (e.g. per seed)."""

from __future__ import annotations

import csv
from pathlib import Path

__all__ = ["CURVES", "learning_curves", "read_evaluations"]

#: The columns drawn, each with its axis label.
CURVES = (
    ("cost_of_transport", "cost of transport (J_tot, Eq 19)"),
    ("speed_ratio", "speed ratio (mean speed / target)"),
    ("strides", "strides survived"),
)


def read_evaluations(folder: str | Path) -> dict[str, list[float]]:
    """``timesteps`` and the :data:`CURVES` columns of ``folder/evaluations.csv`` as floats.

    Raises:
        ValueError: if the folder has no evaluations.csv or it holds no row.
    """
    path = Path(folder) / "evaluations.csv"
    if not path.is_file():
        raise ValueError(f"{folder} holds no evaluations.csv (a `quadgym train` run folder)")
    with path.open() as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        raise ValueError(f"{path} holds no evaluation")
    names = ("timesteps", *(name for name, _ in CURVES))
    return {name: [float(row[name]) for row in rows] for name in names}


def learning_curves(folders, labels=None, optimum: float | None = None):
    """A figure of the :data:`CURVES` against env steps, one line per run folder.

    Args:
        folders: run folders with evaluations.csv.
        labels: one legend entry per folder (default: the folder names).
        optimum: the optimiser's J_tot at the condition, drawn as a line on the cost axis.
    """
    import matplotlib.pyplot as plt

    folders = [Path(f) for f in folders]
    labels = labels or [f.name for f in folders]
    if len(labels) != len(folders):
        raise ValueError(f"labels must give one entry per folder ({len(folders)})")
    fig, axes = plt.subplots(1, len(CURVES), figsize=(4 * len(CURVES), 3.4))
    for folder, label in zip(folders, labels, strict=True):
        data = read_evaluations(folder)
        for ax, (name, _) in zip(axes, CURVES, strict=True):
            ax.plot(data["timesteps"], data[name], marker=".", label=label)
    for ax, (_, title) in zip(axes, CURVES, strict=True):
        ax.set(xlabel="env steps", ylabel=title)
    if optimum is not None:
        axes[0].axhline(optimum, color="grey", ls=":", label=f"optimum {optimum:.4g}")
    axes[1].axhline(1.0, color="grey", ls=":")
    axes[0].legend(fontsize="small")
    fig.tight_layout()
    return fig
