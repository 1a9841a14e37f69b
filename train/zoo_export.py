"""A ``quadgym train`` policy folder laid out as an RL Zoo run, so ``rl_zoo3.enjoy`` replays it.

The zoo finds a run of ``--algo ppo --env <id> -f FOLDER --exp-id N`` at
``FOLDER/ppo/<id with / as ->_N/``: the model ``<name>.zip`` and a statistics folder
``<name>/`` with ``vecnormalize.pkl`` and ``config.yml`` (the hyperparameters, of which enjoy
reads ``normalize`` and ``env_kwargs``). :func:`export_for_zoo` writes that layout from a policy
folder (policy.zip, vecnormalize.pkl, config.yml).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import yaml

from quadgym.train.config import TrainConfig, check_policy_folder

__all__ = ["export_for_zoo", "zoo_name"]


def zoo_name(env_id: str) -> str:
    """The zoo's folder and file name of ``env_id`` (``/`` and ``:`` become ``-``)."""
    return env_id.replace("/", "-").replace(":", "-")


def export_for_zoo(policy: str | Path, folder: str | Path, exp_id: int = 1) -> Path:
    """Write ``policy`` as the zoo's run ``exp_id`` of PPO on its env in ``folder``.

    Returns:
        the run's folder, ``folder/ppo/<name>_<exp_id>``.

    Raises:
        ValueError: if ``policy`` is no policy folder, ``exp_id`` < 1, or the run exists.
    """
    policy, folder = Path(policy), Path(folder)
    check_policy_folder(policy)
    if not (isinstance(exp_id, int) and exp_id >= 1):
        raise ValueError(f"exp_id must be an integer >= 1, got {exp_id!r}")
    config = TrainConfig.read(policy / "config.yml")
    name = zoo_name(config.env_id)
    run = folder / "ppo" / f"{name}_{exp_id}"
    if run.exists():
        raise ValueError(f"{run} exists: choose another exp_id or folder")
    stats = run / name
    stats.mkdir(parents=True)
    shutil.copyfile(policy / "policy.zip", run / f"{name}.zip")
    shutil.copyfile(policy / "vecnormalize.pkl", stats / "vecnormalize.pkl")
    hyperparams = {
        "n_envs": config.n_envs,
        "n_timesteps": config.total_timesteps,
        "policy": "MlpPolicy",
        "normalize": dict(config.normalize) or True,
        "env_kwargs": dict(config.env_kwargs),
    }
    (stats / "config.yml").write_text(yaml.safe_dump(hyperparams, sort_keys=True))
    return run
