"""PPO on the quadgym envs: VecNormalize, checkpoints, gait evaluation, TensorBoard, resume.

A run folder holds::

    DIR/config.yml              the resolved TrainConfig, the git revision, library versions
    DIR/checkpoints/            ppo_<steps>_steps.zip + ppo_vecnormalize_<steps>_steps.pkl
    DIR/evaluations.csv         timesteps, cost_of_transport, speed_ratio, strides, gait,
                                duty_factor_<limb>, hind_lag, pair_lag, fore_lag (docs/names.md)
    DIR/tb/                     TensorBoard logs (eval/cost_of_transport, eval/speed_ratio, ...)
    DIR/policy.zip, DIR/vecnormalize.pkl   the final policy and its observation statistics

``train(config, DIR)`` starts a run; ``train(config, DIR, resume=True)`` continues from the
latest checkpoint (same configuration required) up to ``config.total_timesteps``.
"""

from __future__ import annotations

import re
from pathlib import Path

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, CheckpointCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

import quadgym  # noqa: F401  (registers the env ids)
from quadgym.tables import append_csv_row
from quadgym.train.config import TrainConfig, check_policy_folder, git_revision
from quadgym.train.evaluate import rollout

__all__ = ["GaitEvaluation", "load_policy", "load_statistics", "train"]

_CHECKPOINT = re.compile(r"ppo_(\d+)_steps\.zip$")


class GaitEvaluation(BaseCallback):
    """Every ``eval_freq`` env steps: deterministic episodes on a fresh env, logged and stored.

    Logs ``eval/cost_of_transport``, ``eval/speed_ratio``, ``eval/strides`` to TensorBoard and
    appends a row per evaluation to ``evaluations.csv`` (with the gait readout of the last
    stride of the first episode, :meth:`~quadgym.train.evaluate.PolicyRollout.gait_columns`).
    """

    def __init__(self, config: TrainConfig, folder: Path):
        super().__init__()
        self.config, self.path = config, folder / "evaluations.csv"
        self.env = gym.make(config.env_id, **config.env_kwargs)
        self._next = None

    def _on_training_start(self) -> None:
        every = self.config.eval_freq
        self._next = (self.num_timesteps // every + 1) * every

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next:
            self._next += self.config.eval_freq
            self.evaluate()
        return True

    def evaluate(self) -> dict:
        normalize = self.model.get_vec_normalize_env()
        results = [
            rollout(self.model, self.env, self.config.seed + 1000 + i, normalize=normalize)[0]
            for i in range(self.config.n_eval_episodes)
        ]
        row = {
            "timesteps": self.num_timesteps,
            "cost_of_transport": _mean([r.cost_of_transport for r in results]),
            "speed_ratio": _mean([r.speed_ratio for r in results]),
            "strides": float(np.mean([r.strides for r in results])),
            **results[0].gait_columns(),
        }
        for key in ("cost_of_transport", "speed_ratio", "strides"):
            self.logger.record(f"eval/{key}", row[key])
        append_csv_row(self.path, row)
        return row


def _mean(values: list[float]) -> float:
    """Mean of the finite values; NaN if there are none (no stride completed)."""
    finite = [v for v in values if np.isfinite(v)]
    return float(np.mean(finite)) if finite else float("nan")


def _latest_checkpoint(folder: Path) -> tuple[Path, Path] | None:
    names = ((_CHECKPOINT.search(p.name), p) for p in folder.glob("ppo_*_steps.zip"))
    found = sorted((int(m.group(1)), p) for m, p in names if m)
    if not found:
        return None
    steps, model = found[-1]
    return model, folder / f"ppo_vecnormalize_{steps}_steps.pkl"


def _versions() -> dict:
    import mujoco
    import stable_baselines3
    import torch

    modules = (stable_baselines3, torch, mujoco, gym)
    return {m.__name__: str(m.__version__) for m in modules}


def train(config: TrainConfig, folder: str | Path, resume: bool = False, progress: bool = True):
    """Train (or, with ``resume``, continue) a PPO policy; returns the model.

    Raises:
        ValueError: on ``resume`` with a different configuration or no checkpoint, or when
            starting afresh in a folder that already holds a run.
    """
    folder = Path(folder)
    config_path = folder / "config.yml"
    checkpoints = folder / "checkpoints"
    if resume:
        if not config_path.exists() or TrainConfig.read(config_path) != config:
            raise ValueError(f"--resume needs the configuration stored in {config_path}")
        latest = _latest_checkpoint(checkpoints)
        if latest is None:
            raise ValueError(f"--resume: no checkpoint in {checkpoints}")
    elif config_path.exists():
        raise ValueError(f"{folder} already holds a run: use --resume or another --out")
    else:
        config.write(config_path, git_revision=git_revision(), versions=_versions())

    venv = make_vec_env(
        config.env_id, n_envs=config.n_envs, seed=config.seed, env_kwargs=config.env_kwargs
    )
    if resume:
        model_path, stats_path = latest
        venv = VecNormalize.load(str(stats_path), venv)
        model = PPO.load(model_path, env=venv, tensorboard_log=str(folder / "tb"))
    else:
        venv = VecNormalize(venv, **config.normalize)
        model = PPO(
            "MlpPolicy",
            venv,
            seed=config.seed,
            tensorboard_log=str(folder / "tb"),
            verbose=0,
            **config.ppo_kwargs(),
        )
    callbacks = CallbackList(
        [
            CheckpointCallback(
                max(config.checkpoint_freq // config.n_envs, 1),
                str(checkpoints),
                name_prefix="ppo",
                save_vecnormalize=True,
            ),
            GaitEvaluation(config, folder),
        ]
    )
    remaining = config.total_timesteps - model.num_timesteps
    if remaining > 0:
        model.learn(
            remaining,
            callback=callbacks,
            progress_bar=progress,
            reset_num_timesteps=not resume,
            tb_log_name="ppo",
        )
    model.save(folder / "policy.zip")
    venv.save(str(folder / "vecnormalize.pkl"))
    return model


def load_policy(folder: str | Path):
    """The final policy of a run folder and its observation statistics (``training`` off).

    Returns:
        (model, normalize, config): use ``normalize.normalize_obs`` on observations, or pass it
        to :func:`quadgym.train.evaluate.rollout`.

    Raises:
        ValueError: if ``folder`` lacks one of policy.zip, vecnormalize.pkl and config.yml.
    """
    folder = Path(folder)
    check_policy_folder(folder)
    config = TrainConfig.read(folder / "config.yml")
    normalize = load_statistics(folder / "vecnormalize.pkl", config.env_id, config.env_kwargs)
    model = PPO.load(folder / "policy.zip", device="cpu")
    return model, normalize, config


def load_statistics(path: str | Path, env_id: str, env_kwargs: dict) -> VecNormalize:
    """The observation statistics saved at ``path`` for ``env_id``, frozen (``training`` and
    reward normalisation off), as evaluation uses them."""
    env = make_vec_env(env_id, n_envs=1, env_kwargs=env_kwargs)
    normalize = VecNormalize.load(str(path), env)
    normalize.training = False
    normalize.norm_reward = False
    return normalize
