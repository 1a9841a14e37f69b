"""The shipped hyperparameter file in the RL Zoo's own hands: the zoo reads each entry as
``quadgym train`` does, ``python -m rl_zoo3.train`` trains from it (a tiny run) and
``python -m rl_zoo3.enjoy`` replays the result. Skipped where rl_zoo3 is not installed
(``pip install rl_zoo3``; it is not in the test extra, for the weight of its dependencies:
optuna, SQLAlchemy, huggingface_hub, moviepy, sb3-contrib ...)."""

import argparse
import contextlib
import io
import os
import subprocess
import sys

import pytest
import yaml

pytest.importorskip("rl_zoo3")

from rl_zoo3.exp_manager import ExperimentManager  # noqa: E402

import quadgym  # noqa: E402, F401  (registers the env ids)
from quadgym.train.config import DEFAULT_HYPERPARAMS, QUADGYM_SECTION, load_config  # noqa: E402

#: The env ids of the shipped hyperparameter file.
IDS = sorted(k for k in yaml.safe_load(DEFAULT_HYPERPARAMS.read_text()) if k != QUADGYM_SECTION)

ENV_ID = "quadgym/Footfall-Labrador-v0"
#: Flags both zoo scripts take: the env, quadgym's registration, one torch thread.
COMMON = ["--algo", "ppo", "--env", ENV_ID, "--gym-packages", "quadgym", "--num-threads", "1"]


def _zoo(script: str, *args: str) -> str:
    """Run ``python -m rl_zoo3.<script>`` with ``args``; its output (it must succeed)."""
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    run = subprocess.run(
        [sys.executable, "-m", f"rl_zoo3.{script}", *COMMON, *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    return run.stdout


@pytest.mark.parametrize("env_id", IDS)
def test_the_zoo_reads_each_entry_as_quadgym_train_does(env_id, tmp_path):
    """The zoo's own reading (what its train script does before it builds the model): the
    same steps, envs, env and VecNormalize arguments, and PPO arguments, no other key."""
    zoo = ExperimentManager(
        argparse.Namespace(), "ppo", env_id, str(tmp_path), config=str(DEFAULT_HYPERPARAMS)
    )
    with contextlib.redirect_stdout(io.StringIO()):
        hyperparams, _ = zoo.read_hyperparameters()
        ppo, *_ = zoo._preprocess_hyperparams(hyperparams)
    assert ppo.pop("policy") == "MlpPolicy"
    # the zoo makes its numbers for learning_rate and clip_range constant schedules
    ppo = {k: v(1.0) if k in ("learning_rate", "clip_range") else v for k, v in ppo.items()}
    config = load_config(env_id)
    assert (zoo.n_timesteps, zoo.n_envs) == (config.total_timesteps, config.n_envs)
    assert zoo.env_kwargs == config.env_kwargs and zoo.normalize_kwargs == config.normalize
    assert ppo == config.ppo_kwargs()


def test_rl_zoo_trains_from_the_file_and_enjoys_the_result(tmp_path):
    logs = tmp_path / "logs"
    tiny = ["n_envs:1", "n_steps:64", "batch_size:32", "n_epochs:1"]
    out = _zoo(
        "train",
        *("-conf", str(DEFAULT_HYPERPARAMS), "-n", "64", "-f", str(logs), "--seed", "0"),
        *("--eval-freq", "-1", "--hyperparams", *tiny),
    )
    # the zoo read the entry: normalisation with the entry's gamma, the env's kwargs
    assert "Normalization activated: {'norm_obs': True, 'norm_reward': True, 'gamma': 0.5}" in out
    assert "env_kwargs={'healthy_reward': 3.0, 'speed_weight': 30.0}" in out
    run = logs / "ppo" / f"{ENV_ID.replace('/', '-')}_1"
    assert (run / f"{ENV_ID.replace('/', '-')}.zip").is_file()
    out = _zoo("enjoy", "-f", str(logs), "-n", "40", "--no-render", "--deterministic")
    assert "Episode Length" in out and "Mean reward" in out


def test_the_zoo_replays_a_shipped_agent_after_zoo_export(tmp_path):
    """train/policies/labrador-tracking, exported, replayed by rl_zoo3.enjoy with its own env
    arguments and observation statistics: 20 strides (1000 steps) at the return it was
    evaluated at (350.1 +- 0.1 over 10 episodes)."""
    import re

    from quadgym.train.policies import POLICIES
    from quadgym.train.zoo_export import export_for_zoo

    export_for_zoo(POLICIES / "labrador-tracking", tmp_path / "logs")
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    env_id = "quadgym/QuadrupedTracking-Labrador-v0"
    args = ["--algo", "ppo", "--env", env_id, "--gym-packages", "quadgym"]
    args += ["--num-threads", "1", "-f", str(tmp_path / "logs"), "--exp-id", "1", "-n", "1000"]
    run = subprocess.run(
        [sys.executable, "-m", "rl_zoo3.enjoy", *args, "--no-render", "--deterministic"],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "Episode Length 1000" in run.stdout, run.stdout[-2000:]
    reward = float(re.search(r"Episode Reward: ([-0-9.]+)", run.stdout).group(1))
    assert 349.0 < reward < 352.0
