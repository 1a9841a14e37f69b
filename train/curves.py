"""Learning curves of training runs: cost of transport, speed ratio and strides survived
against env steps, one line per run (e.g. per seed), from each run folder's
``evaluations.csv`` (written by :mod:`quadgym.train.ppo`) or, for an RL Zoo run, its
``evaluations.npz`` (the zoo's evaluation episodes: returns and lengths, so strides survived
only)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

__all__ = ["CURVES", "learning_curves", "read_evaluations"]

#: The columns drawn, each with its axis label.
CURVES = (
    ("cost_of_transport", "cost of transport (J_tot, Eq 19)"),
    ("speed_ratio", "speed ratio (mean speed / target)"),
    ("strides", "strides survived"),
)


def read_evaluations(folder: str | Path) -> dict[str, list[float]]:
    """``timesteps`` and the :data:`CURVES` columns of ``folder/evaluations.csv`` as floats;
    for an RL Zoo run folder of any quadgym env, from its ``evaluations.npz``: strides survived
    (the mean evaluation episode length in env steps times the env's ``dt_normalised``, the
    strides one step lasts), the other columns NaN.

    Raises:
        ValueError: if the folder has neither or they hold no evaluation.
    """
    folder = Path(folder)
    path = folder / "evaluations.csv"
    if not path.is_file():
        if (folder / "evaluations.npz").is_file():
            return _read_zoo_evaluations(folder)
        raise ValueError(
            f"{folder} holds no evaluations.csv (a `quadgym train` run folder) and no "
            "evaluations.npz (an RL Zoo run folder)"
        )
    with path.open() as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        raise ValueError(f"{path} holds no evaluation")
    names = ("timesteps", *(name for name, _ in CURVES))
    return {name: [float(row[name]) for row in rows] for name in names}


def _read_zoo_evaluations(folder: Path) -> dict[str, list[float]]:
    import gymnasium as gym

    from quadgym.train.baselines import Agent

    data = np.load(folder / "evaluations.npz")
    if data["timesteps"].size == 0:
        raise ValueError(f"{folder / 'evaluations.npz'} holds no evaluation")
    agent = Agent.read(folder)
    env = gym.make(agent.env_id, **agent.env_kwargs)
    # an env step's duration in strides, in every family (1 for the footfall-pattern envs)
    strides = data["ep_lengths"].mean(axis=1) * env.unwrapped.dt_normalised
    env.close()
    nan = [float("nan")] * len(strides)
    return {
        "timesteps": [float(t) for t in data["timesteps"]],
        "cost_of_transport": nan,
        "speed_ratio": nan,
        "strides": [float(n) for n in strides],
    }


def learning_curves(folders, labels=None, optimum: float | None = None):
    """A figure of the :data:`CURVES` against env steps, one line per run folder; a curve that
    no run records (e.g. cost of transport of RL Zoo runs) gets no axis.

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
    data = [read_evaluations(folder) for folder in folders]
    # the axes some run has a value for (an RL Zoo run's evaluations give strides only)
    curves = [(n, t) for n, t in CURVES if any(np.isfinite(d[n]).any() for d in data)]
    fig, axes = plt.subplots(1, len(curves), figsize=(4 * len(curves), 3.4), squeeze=False)
    axes = dict(zip((n for n, _ in curves), axes[0], strict=True))
    for run, label in zip(data, labels, strict=True):
        for name, ax in axes.items():
            ax.plot(run["timesteps"], run[name], marker=".", label=label)
    for name, title in curves:
        axes[name].set(xlabel="env steps", ylabel=title)
        axes[name].ticklabel_format(axis="x", style="sci", scilimits=(0, 3))
    if optimum is not None and "cost_of_transport" in axes:
        axes["cost_of_transport"].axhline(
            optimum, color="grey", ls=":", label=f"optimum {optimum:.4g}"
        )
    if "speed_ratio" in axes:
        axes["speed_ratio"].axhline(1.0, color="grey", ls=":")
    next(iter(axes.values())).legend(fontsize="small")
    fig.tight_layout()
    return fig
