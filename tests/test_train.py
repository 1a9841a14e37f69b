"""PPO training runs, resumes and reloads (tiny runs: a few thousand steps)."""

import csv
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import gymnasium as gym  # noqa: E402
import yaml  # noqa: E402

from quadgym.app.cli import main  # noqa: E402
from quadgym.train.config import (  # noqa: E402
    DEFAULT_HYPERPARAMS,
    QUADGYM_SECTION,
    TrainConfig,
    load_config,
    parse_zoo_dict,
)
from quadgym.train.evaluate import rollout  # noqa: E402
from quadgym.train.policies import shipped_policy  # noqa: E402
from quadgym.train.ppo import load_policy, train  # noqa: E402

DATA = Path(__file__).parent / "data"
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


#: TINY as an entry of a hyperparameter file (the RL Zoo's format) and its quadgym_train part.
TINY_ZOO = {
    "n_timesteps": 1024,
    "policy": "MlpPolicy",
    "n_envs": 2,
    "normalize": True,
    "env_kwargs": TINY["env_kwargs"],
    **TINY["ppo"],
}
TINY_ONLY_QUADGYM = {k: TINY[k] for k in ("eval_freq", "checkpoint_freq", "n_eval_episodes")}


def test_the_zoo_file_resolves_to_the_configurations_of_the_file_it_replaced():
    """Each env id of the nested file that train/hyperparams/ppo.yml replaced
    (tests/data/ppo_nested.yml: the same settings, keyed default / footfall / ppo) is in the
    zoo file and resolves to what the nested file gave; ids added since need not be there."""
    nested = yaml.safe_load((DATA / "ppo_nested.yml").read_text())
    zoo = yaml.safe_load(DEFAULT_HYPERPARAMS.read_text())
    ids = sorted(k for k in nested if k.startswith("quadgym/"))
    assert set(ids) <= {k for k in zoo if k != QUADGYM_SECTION}
    for env_id in ids:
        assert load_config(env_id) == TrainConfig(env_id=env_id, **nested[env_id]), env_id


@pytest.mark.parametrize("preset", ["dalmatian", "labrador", "malinois"])
def test_the_shipped_policies_configurations_resolve_from_the_zoo_file(preset):
    shipped = TrainConfig.read(shipped_policy(preset) / "config.yml")
    assert load_config(shipped.env_id, seed=shipped.seed) == shipped


def test_zoo_strings_are_parsed_never_evaluated():
    assert parse_zoo_dict(
        "dict(net_arch=dict(pi=[64], vf=[64]), activation_fn=nn.ReLU, ortho_init=False)"
    ) == {"net_arch": {"pi": [64], "vf": [64]}, "activation_fn": "ReLU", "ortho_init": False}
    assert parse_zoo_dict("{'norm_obs': True, 'clip_obs': -1e1}") == {
        "norm_obs": True,
        "clip_obs": -10.0,
    }
    for text in (
        "dict(activation_fn=os.system)",
        "dict(activation_fn=nn.Sigmoid)",
        "dict(x=__import__('os').system('true'))",
        "dict(**{'a': 1})",
        "[1, 2]",
        "dict(",
    ):
        with pytest.raises(ValueError):
            parse_zoo_dict(text)


def test_config_errors_name_the_parameter(tmp_path):
    with pytest.raises(ValueError, match="no hyperparameters for env id 'nope'"):
        load_config("nope")
    with pytest.raises(ValueError, match="no hyperparameters for env id 'quadgym_train'"):
        load_config(QUADGYM_SECTION)
    with pytest.raises(ValueError, match="total_timesteps must be an integer >= 1"):
        load_config("quadgym/Quadruped-Labrador-v0", total_timesteps=0)
    with pytest.raises(ValueError, match="hyperparameter file .*none.yml does not exist"):
        load_config("quadgym/Quadruped-Labrador-v0", tmp_path / "none.yml")
    (tmp_path / "list.yml").write_text("- a\n")
    with pytest.raises(ValueError, match="list.yml is no YAML mapping of env ids"):
        load_config("quadgym/Quadruped-Labrador-v0", tmp_path / "list.yml")
    bad = tmp_path / "bad.yml"
    for entry, message in [
        ({**TINY_ZOO, "policy_kwargs": "dict(activation_fn=os.system)"}, "os.system"),
        ({**TINY_ZOO, "policy": "CnnPolicy"}, "policy must be 'MlpPolicy'"),
        ({**TINY_ZOO, "normalize": False}, "always normalises"),
        ({**TINY_ZOO, "learning_rate": "lin_0.0003"}, r"not schedules, for \['learning_rate'\]"),
        ({**TINY_ZOO, "frame_stack": 4}, r"does not implement \['frame_stack'\]"),
        ({k: v for k, v in TINY_ZOO.items() if k != "n_timesteps"}, r"needs \['n_timesteps'\]"),
    ]:
        bad.write_text(yaml.safe_dump({"x": entry}))
        with pytest.raises(ValueError, match=message):
            load_config("x", bad)
    bad.write_text(yaml.safe_dump({"x": TINY_ZOO, QUADGYM_SECTION: {"x": {"eval_every": 1}}}))
    with pytest.raises(ValueError, match=r"unknown keys \['eval_every'\]"):
        load_config("x", bad)


def test_train_command_runs_a_tiny_training(tmp_path, capsys):
    env_id = "quadgym/Quadruped-Dalmatian-v0"
    params = tmp_path / "tiny.yml"
    params.write_text(
        yaml.safe_dump({env_id: TINY_ZOO, QUADGYM_SECTION: {env_id: TINY_ONLY_QUADGYM}})
    )
    assert load_config(env_id, params) == TrainConfig(env_id=env_id, **TINY)
    argv = ["train", "--env", env_id, "--hyperparams", str(params)]
    assert main([*argv, "--out", str(tmp_path / "run"), "--no-progress"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == f"policy: {tmp_path / 'run' / 'policy.zip'}"
    assert f"evaluations: {tmp_path / 'run' / 'evaluations.csv'}" in lines
    for line in lines:  # every path printed was written
        assert Path(line.split(" ")[-1]).exists(), line
    # a run shorter than eval_freq has no evaluations.csv, and says so
    short = ["--timesteps", "256", "--n-envs", "1", "--out", str(tmp_path / "short")]
    assert main([*argv, *short, "--no-progress"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert not (tmp_path / "short" / "evaluations.csv").exists()
    assert lines[-1] == (
        "no evaluations.csv: the run's 256 env steps ended before the first evaluation at "
        "eval_freq = 512 steps"
    )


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
