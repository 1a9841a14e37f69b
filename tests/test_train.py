"""PPO training runs, resumes and reloads (tiny runs: a few thousand steps)."""

import csv

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import gymnasium as gym  # noqa: E402
import yaml  # noqa: E402

from quadgym.app.cli import main  # noqa: E402
from quadgym.train.config import TrainConfig, load_config  # noqa: E402
from quadgym.train.evaluate import rollout  # noqa: E402
from quadgym.train.policies import shipped_policy  # noqa: E402
from quadgym.train.ppo import load_policy, train  # noqa: E402

TINY = {
    "n_envs": 2,
    "total_timesteps": 1024,
    "eval_freq": 512,
    "checkpoint_freq": 512,
    "n_eval_episodes": 1,
    "ppo": {"n_steps": 256, "batch_size": 128, "n_epochs": 2},
    "env_kwargs": {"max_episode_steps": 100},
}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("train") / "run"
    config = TrainConfig(env_id="quadgym/Quadruped-Labrador-v0", seed=3, **TINY)
    train(config, folder, progress=False)
    return config, folder


def test_run_folder_holds_config_revision_checkpoints_and_evaluations(run):
    config, folder = run
    stored = yaml.safe_load((folder / "config.yml").read_text())
    assert stored["seed"] == 3 and stored["git_revision"] and "torch" in stored["versions"]
    assert TrainConfig.read(folder / "config.yml") == config
    assert sorted(p.name for p in (folder / "checkpoints").iterdir()) == [
        "ppo_1024_steps.zip",
        "ppo_512_steps.zip",
        "ppo_vecnormalize_1024_steps.pkl",
        "ppo_vecnormalize_512_steps.pkl",
    ]
    rows = list(csv.DictReader((folder / "evaluations.csv").open()))
    assert [int(r["timesteps"]) for r in rows] == [512, 1024]
    assert {"cost_of_transport", "speed_ratio", "gait", "pair_lag", "duty_factor_LH"} <= set(
        rows[0]
    )
    assert (folder / "policy.zip").exists() and any((folder / "tb").iterdir())


def test_reloaded_policy_reproduces_its_rollout_under_a_seed(run):
    _, folder = run
    model, normalize, config = load_policy(folder)
    env = gym.make(config.env_id, max_episode_steps=60)
    first, traj_a = rollout(model, env, seed=7, normalize=normalize)
    again, traj_b = rollout(model, env, seed=7, normalize=normalize)
    assert first == again and first.steps > 0
    np.testing.assert_array_equal(traj_a.trunk, traj_b.trunk)


def test_sampled_rollouts_are_reproducible_under_a_seed_and_differ_from_the_mean(run):
    _, folder = run
    model, normalize, config = load_policy(folder)
    env = gym.make(config.env_id, max_episode_steps=60)
    kwargs = {"normalize": normalize, "deterministic": False}
    _, sampled_a = rollout(model, env, seed=7, **kwargs)
    _, sampled_b = rollout(model, env, seed=7, **kwargs)
    _, mean = rollout(model, env, seed=7, normalize=normalize)
    np.testing.assert_array_equal(sampled_a.force, sampled_b.force)
    n = min(len(mean.time), len(sampled_a.time))
    assert not np.array_equal(sampled_a.force[:n], mean.force[:n])


def test_resume_continues_from_the_latest_checkpoint(run, tmp_path):
    config, folder = run
    longer = TrainConfig(**{**config.as_dict(), "total_timesteps": 1536})
    with pytest.raises(ValueError, match="configuration stored"):
        train(longer, folder, resume=True, progress=False)
    with pytest.raises(ValueError, match="already holds a run"):
        train(config, folder, progress=False)
    copy = tmp_path / "copy"
    copy.mkdir()
    longer.write(copy / "config.yml")
    (copy / "checkpoints").mkdir()
    for p in (folder / "checkpoints").glob("*1024*"):
        (copy / "checkpoints" / p.name).write_bytes(p.read_bytes())
    model = train(longer, copy, resume=True, progress=False)
    assert model.num_timesteps == 1536
    rows = list(csv.DictReader((copy / "evaluations.csv").open()))
    assert [int(r["timesteps"]) for r in rows] == [1536]


def test_config_errors_name_the_parameter(tmp_path):
    with pytest.raises(ValueError, match="no hyperparameters for env id 'nope'"):
        load_config("nope")
    with pytest.raises(ValueError, match="total_timesteps must be an integer >= 1"):
        load_config("quadgym/Quadruped-Labrador-v0", total_timesteps=0)
    bad = tmp_path / "bad.yml"
    bad.write_text("x:\n  ppo:\n    policy_kwargs:\n      activation_fn: os.system\n")
    with pytest.raises(ValueError, match="activation_fn must be one of"):
        load_config("x", bad)


def test_train_command_runs_a_tiny_training(tmp_path, capsys):
    params = tmp_path / "tiny.yml"
    params.write_text(yaml.safe_dump({"quadgym/Quadruped-Dalmatian-v0": TINY}))
    argv = ["train", "--env", "quadgym/Quadruped-Dalmatian-v0", "--hyperparams", str(params)]
    assert main([*argv, "--out", str(tmp_path / "run"), "--no-progress"]) == 0
    assert "policy:" in capsys.readouterr().out


#: Hildebrand's walking classes (four-beat symmetrical gaits), either sequence.
WALKS = {
    f"{sequence}{name}"
    for sequence in ("", "diagonal-sequence ")
    for name in ("lateral couplets", "singlefoot", "diagonal couplets")
}


def _assert_steady(result, gaits):
    """A 20-stride episode without a fall, within 5 % of the target speed, in one of ``gaits``."""
    assert result.strides == 20 and not result.terminated
    assert result.speed_ratio == pytest.approx(1.0, abs=0.05)
    assert result.gait in gaits


@pytest.mark.parametrize(("preset", "gaits"), [("dalmatian", WALKS), ("labrador", {"trot"})])
def test_shipped_policies_walk_at_the_dalmatian_and_trot_at_the_labrador(preset, gaits):
    model, normalize, config = load_policy(shipped_policy(preset))
    assert config.env_id == f"quadgym/Footfall-{preset.capitalize()}-v0"
    env = gym.make(config.env_id, **config.env_kwargs)
    result, _ = rollout(model, env, seed=0, normalize=normalize)
    _assert_steady(result, gaits)
    if gaits is WALKS:
        assert min(result.duty_factors) > 0.5


@pytest.mark.parametrize(("speed", "gaits"), [(0.4, WALKS), (1.0, {"trot"})])
def test_shipped_malinois_policy_walks_slow_and_trots_fast(speed, gaits):
    from quadgym.morphology import preset
    from quadgym.train.evaluate import env_at

    model, normalize, config = load_policy(shipped_policy("malinois"))
    assert config.env_kwargs["speed_range"] == [0.4, 1.2]
    case = preset("malinois")
    env = env_at(config.env_id, config.env_kwargs, case.morphology, case.condition(speed))
    result, _ = rollout(model, env, seed=0, normalize=normalize)
    _assert_steady(result, gaits)
    if gaits is WALKS:  # measured: lateral couplets, duty factors 0.49 hind, 0.67 fore
        assert np.mean(result.duty_factors) > 0.5


def test_evaluate_command_tabulates_the_policy_over_speeds(tmp_path, capsys):
    out = tmp_path / "evaluation"
    assert main(["evaluate", "--speeds", "0.4,1.0", "--seeds", "1", "--out", str(out)]) == 0
    with (out / "evaluation.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r["speed"]) for r in rows] == [0.4, 1.0]
    assert [r["gait"] for r in rows] == ["lateral couplets", "trot"]  # the shipped Malinois
    assert "| 1 | 2.4 | 0 | 20 | no |" in capsys.readouterr().out
    assert (out / "evaluation.md").read_text().startswith("Policy ")
    assert (out / "evaluation.png").stat().st_size > 10_000
    with pytest.raises(SystemExit):
        main(["evaluate", "--seeds", "0"])
    assert "--seeds" in capsys.readouterr().err
