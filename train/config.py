"""Training configuration: PPO hyperparameters from YAML, keyed by env id (zoo style).

``train/hyperparams/ppo.yml`` holds one entry per env id. Nothing in it is evaluated: the only
non-literal value, ``ppo.policy_kwargs.activation_fn``, is looked up by name in
:data:`ACTIVATIONS`. A run writes its resolved configuration (this dataclass as YAML, with the
seed and the git revision) into its folder, and ``--resume`` refuses a different one.
"""

from __future__ import annotations

import copy
import subprocess
from dataclasses import asdict, dataclass, field
from pathlib import Path

import yaml

__all__ = ["ACTIVATIONS", "DEFAULT_HYPERPARAMS", "TrainConfig", "git_revision", "load_config"]

#: The YAML file shipped with the package.
DEFAULT_HYPERPARAMS = Path(__file__).parent / "hyperparams" / "ppo.yml"
#: Activation names the YAML may use, mapped to torch.nn class names.
ACTIVATIONS = ("Tanh", "ReLU", "ELU", "LeakyReLU")


@dataclass(frozen=True)
class TrainConfig:
    """One PPO run.

    Attributes:
        env_id: a registered quadgym id, e.g. ``quadgym/Quadruped-Labrador-v0``.
        seed: seeds PPO, the training envs (seed, seed + 1, ...) and evaluation (seed + 1000).
        total_timesteps: env steps to train for, summed over the ``n_envs`` envs.
        n_envs: training envs stepped in one process (DummyVecEnv).
        env_kwargs: keyword arguments for ``gymnasium.make``.
        ppo: keyword arguments for ``stable_baselines3.PPO``.
        normalize: keyword arguments for ``VecNormalize``.
        eval_freq: evaluate every this many env steps (summed over envs).
        n_eval_episodes: episodes per evaluation.
        checkpoint_freq: save model and normalisation every this many env steps.
    """

    env_id: str
    seed: int = 0
    total_timesteps: int = 1_000_000
    n_envs: int = 4
    env_kwargs: dict = field(default_factory=dict)
    ppo: dict = field(default_factory=dict)
    normalize: dict = field(default_factory=dict)
    eval_freq: int = 20_000
    n_eval_episodes: int = 2
    checkpoint_freq: int = 50_000

    def __post_init__(self):
        for name in ("total_timesteps", "n_envs", "eval_freq", "n_eval_episodes"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        if not (isinstance(self.seed, int) and self.seed >= 0):
            raise ValueError(f"seed must be an integer >= 0, got {self.seed!r}")
        activation = self.ppo.get("policy_kwargs", {}).get("activation_fn", "Tanh")
        if activation not in ACTIVATIONS:
            raise ValueError(
                f"ppo.policy_kwargs.activation_fn must be one of {ACTIVATIONS}, got {activation!r}"
            )

    def ppo_kwargs(self) -> dict:
        """``ppo`` with the activation name resolved to its torch class."""
        import torch

        kwargs = copy.deepcopy(self.ppo)
        policy = kwargs.setdefault("policy_kwargs", {})
        policy["activation_fn"] = getattr(torch.nn, policy.get("activation_fn", "Tanh"))
        return kwargs

    def as_dict(self) -> dict:
        return asdict(self)

    def write(self, path: Path, **extra) -> None:
        """Write the resolved configuration (plus ``extra``, e.g. the revision) as YAML."""
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(yaml.safe_dump({**self.as_dict(), **extra}, sort_keys=False))

    @classmethod
    def read(cls, path: Path) -> TrainConfig:
        """Read a configuration written by :meth:`write` (extra keys are ignored)."""
        data = yaml.safe_load(Path(path).read_text())
        names = cls.__dataclass_fields__
        return cls(**{k: v for k, v in data.items() if k in names})


def load_config(
    env_id: str,
    hyperparams: Path = DEFAULT_HYPERPARAMS,
    **overrides,
) -> TrainConfig:
    """The configuration of ``env_id`` from ``hyperparams``, with ``overrides`` applied.

    Raises:
        ValueError: if the file has no entry for ``env_id`` (the message lists those it has).
    """
    table = yaml.safe_load(Path(hyperparams).read_text())
    if env_id not in table:
        known = sorted(k for k in table if k != "default")
        raise ValueError(f"no hyperparameters for env id {env_id!r} in {hyperparams}: {known}")
    entry = {k: v for k, v in table[env_id].items()}
    entry.update({k: v for k, v in overrides.items() if v is not None})
    return TrainConfig(env_id=env_id, **entry)


def git_revision(path: Path = Path(__file__).parent) -> str:
    """The git revision of the checkout holding ``path`` (``+dirty`` if modified), or unknown."""
    try:
        rev = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=path, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=path,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return rev + ("+dirty" if dirty else "")
