"""The per-step env as the task of tracking an optimum (quadgym/QuadrupedTracking-<Preset>-v0):
Gymnasium's checks, physics and reward equal to QuadrupedEnv's, the residual action, the
observation's added entries, the reset distribution, determinism, and the shipped reference
strides."""

from pathlib import Path

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("mujoco")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from quadgym.envs.quadruped_tracking_v0 import PHASE_CLOCK, QuadrupedTrackingEnv  # noqa: E402
from quadgym.envs.quadruped_v0 import QuadrupedEnv  # noqa: E402
from quadgym.envs.reference_stride import (  # noqa: E402
    REFERENCE_SOURCES,
    STEPS,
    build_reference,
    reference_stride,
)

ROOT = Path(__file__).resolve().parents[1]
PRESETS = sorted(REFERENCE_SOURCES)
IDS = [f"quadgym/QuadrupedTracking-{p.capitalize()}-v0" for p in PRESETS]


def _state(env) -> np.ndarray:
    return np.concatenate(
        [env.trunk_state(), env.leg_forces(), env.foot_positions(), env.contacts(), [env.time]]
    )


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_and_spaces(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.spec.max_episode_steps == 20 * STEPS
    assert env.observation_space.shape == (33,)
    assert env.unwrapped.observation_structure["speed_error"] == 1


@pytest.mark.parametrize("preset", PRESETS)
def test_physics_and_reward_equal_quadruped_env_for_the_same_state_and_its_action(preset):
    """From the same state, the tracking env's action steps exactly as QuadrupedEnv does with
    the QuadrupedEnv action it asks for (bit for bit), and without feedforward its action is
    QuadrupedEnv's."""
    rng = np.random.default_rng(1)
    for feedforward in (True, False):
        tracking = QuadrupedTrackingEnv(preset=preset, feedforward=feedforward)
        quadruped = QuadrupedEnv(preset=preset)
        noise = np.concatenate([[0.0], rng.uniform(-0.01, 0.01, 5)])
        options = {**tracking.reference.options(7, noise), "phase_step": 7}
        tracking.reset(options=options)
        quadruped.reset(options=options)
        for _ in range(60):
            a = rng.uniform(-1, 1, 8).astype(np.float32)
            expected = tracking.quadruped_action(a)
            if not feedforward:
                np.testing.assert_array_equal(expected, a)
            o1, r1, t1, _, i1 = tracking.step(a)
            o0, r0, t0, _, i0 = quadruped.step(expected)
            np.testing.assert_array_equal(_state(tracking), _state(quadruped))
            assert (r1, t1) == (r0, t0)
            # the observation is QuadrupedEnv's but for the phase clock, plus the speed error
            keep = np.ones(32, bool)
            keep[PHASE_CLOCK] = False
            np.testing.assert_array_equal(o1[:32][keep], o0[keep])
            if t1:
                break


@pytest.mark.parametrize("preset", PRESETS)
def test_zero_residual_is_the_optimums_open_loop_action(preset):
    env = QuadrupedTrackingEnv(preset=preset)
    env.reset(seed=0)
    k0 = env._k0
    for n in range(3):
        a = env.quadruped_action(np.zeros(8))
        np.testing.assert_array_equal(a, env.reference.actions[(k0 + n) % STEPS])
        env.step(np.zeros(8, np.float32))
    # NaN counts as no residual; out-of-range values as +-1
    a = env.quadruped_action(np.array([np.nan] * 4 + [5.0] * 4))
    ff = env.feedforward_action()
    np.testing.assert_array_equal(a[:4], ff[:4])
    np.testing.assert_array_equal(a[4:], np.clip(ff[4:] + env.offset_residual, -1, 1))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((1, 8), np.float32))


def test_reward_cost_sums_to_the_shared_cost_of_transport():
    """As QuadrupedEnv's: the episode's cost terms are the shared cost function of the
    recorded rollout."""
    from quadgym.cost import cost_of_transport

    env = QuadrupedTrackingEnv(preset="labrador", reset_phase="zero", reset_noise_scale=0.0)
    env.reset(seed=0)
    rewards = []
    for _ in range(STEPS):
        _, _, terminated, _, info = env.step(np.zeros(8, np.float32))
        rewards.append(info["reward_cost"])
        assert not terminated
    rollout = env.trajectory()
    shared = cost_of_transport(rollout)
    assert info["stride_cost_of_transport"] == pytest.approx(shared.total, rel=1e-9)
    per_d = cost_of_transport(rollout, distance=env.condition.stride_length).total
    assert -sum(rewards) == pytest.approx(per_d, rel=1e-9)
    # the Labrador's reference is the env's periodic orbit: its open-loop stride costs the
    # optimum's J_tot (0.4405) within 2 %
    assert info["stride_cost_of_transport"] == pytest.approx(
        env.reference.cost_of_transport, rel=0.02
    )


@pytest.mark.parametrize("preset", PRESETS)
def test_reset_draws_reference_states_within_the_noise(preset):
    env = QuadrupedTrackingEnv(preset=preset, reset_noise_scale=0.02)
    ref = env.reference
    phases = set()
    for seed in range(40):
        obs, _ = env.reset(seed=seed)
        k0 = env._k0
        phases.add(k0)
        trunk = env.trunk_state()
        assert trunk[0] == 0.0
        assert np.abs(trunk[1:] - ref.trunk[k0][1:]).max() <= 0.02 + 1e-12
        np.testing.assert_array_equal(env.leg_forces(), ref.force[k0])
        np.testing.assert_array_equal(env.contacts(), ref.contact[k0])
        planted = ref.contact[k0]
        np.testing.assert_allclose(env.foot_positions()[planted], ref.foot[k0][planted])
        phase = 2 * np.pi * k0 / STEPS
        np.testing.assert_allclose(obs[PHASE_CLOCK], [np.sin(phase), np.cos(phase)])
        assert obs in env.observation_space
    assert len(phases) > 20  # uniform over the stride's 50 steps
    env = QuadrupedTrackingEnv(preset=preset, reset_phase="zero", reset_noise_scale=0.0)
    env.reset(seed=5)
    np.testing.assert_allclose(env.trunk_state(), ref.trunk[0], rtol=0, atol=1e-12)


def test_speed_error_is_the_last_strides_mean_speed():
    env = QuadrupedTrackingEnv(preset="labrador", reset_phase="zero", reset_noise_scale=0.0)
    obs, _ = env.reset(seed=0)
    d = env.condition.stride_length
    assert obs[-1] == pytest.approx(env.trunk_state()[3] / d - 1)
    x = [env.trunk_state()[0]]
    for _ in range(STEPS + 10):
        obs, *_ = env.step(np.zeros(8, np.float32))
        x.append(env.trunk_state()[0])
    assert obs[-1] == pytest.approx((x[-1] - x[-1 - STEPS]) / d - 1, abs=1e-12)


@pytest.mark.parametrize("env_id", IDS)
def test_deterministic_under_a_seed(env_id):
    def run(seed):
        env = gym.make(env_id)
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [obs]
        for _ in range(30):
            obs, reward, terminated, *_ = env.step(env.action_space.sample())
            out.append(np.append(obs, reward))
            if terminated:
                break
        return np.concatenate(out)

    np.testing.assert_array_equal(run(3), run(3))
    assert not np.array_equal(run(3), run(4))


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="fixed"):
        QuadrupedTrackingEnv(preset="labrador", speed=1.0)
    with pytest.raises(ValueError, match="frame_skip"):
        QuadrupedTrackingEnv(preset="labrador", frame_skip=2)
    with pytest.raises(ValueError, match="reset_phase"):
        QuadrupedTrackingEnv(reset_phase="random")
    with pytest.raises(ValueError, match="no reference stride"):
        QuadrupedTrackingEnv(preset="malinois")


@pytest.mark.parametrize("preset", PRESETS)
def test_the_shipped_reference_is_rebuilt_from_its_optimum(preset):
    from quadgym.optim.solution_file import load_trajectory

    source, start = REFERENCE_SOURCES[preset]
    rebuilt = build_reference(
        QuadrupedEnv(preset=preset), load_trajectory(ROOT / source), preset, source, start
    )
    shipped = reference_stride(preset)
    assert (shipped.source, shipped.start) == (source, start)
    assert shipped.cost_of_transport == pytest.approx(rebuilt.cost_of_transport, rel=1e-12)
    for name in ("actions", "force", "contact"):
        np.testing.assert_array_equal(getattr(shipped, name), getattr(rebuilt, name))
    for name in ("trunk", "foot"):  # the orbit's shooting solve, to round-off
        np.testing.assert_allclose(getattr(shipped, name), getattr(rebuilt, name), atol=1e-9)


#: The optimiser's pseudo-global J_tot at each preset's condition (the shipped optima).
OPTIMUM = {"dalmatian": 0.1904, "labrador": 0.4405}


@pytest.mark.parametrize("preset", PRESETS)
def test_the_shipped_agent_holds_the_speed_and_reproduces_its_rollout(preset):
    """train/policies/<preset>-tracking (PPO): reloaded, its mean-action episode under a seed is
    the same twice, runs all 20 strides within 5 % of the target speed, at a policy cost of
    transport within 1.5 times the optimum's J_tot (the optimality gap)."""
    pytest.importorskip("stable_baselines3")
    from quadgym.train.evaluate import rollout
    from quadgym.train.policies import POLICIES
    from quadgym.train.ppo import load_policy

    model, normalize, config = load_policy(POLICIES / f"{preset}-tracking")
    env = gym.make(config.env_id, **config.env_kwargs)
    first, trajectory = rollout(model, env, seed=3, normalize=normalize)
    again, repeated = rollout(model, env, seed=3, normalize=normalize)
    assert first == again
    np.testing.assert_array_equal(trajectory.trunk, repeated.trunk)
    assert (first.strides, first.terminated) == (20, False)
    assert abs(first.speed_ratio - 1) < 0.05
    assert first.cost_of_transport / OPTIMUM[preset] < 1.5


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_the_zoo_trains_each_algorithm_from_its_hyperparameter_file(algo, tmp_path):
    """A tiny ``python -m rl_zoo3.train`` run per algorithm from train/hyperparams/<algo>.yml
    on the tracking env (skipped without rl_zoo3), read back and run as `quadgym baselines` does."""
    import os
    import subprocess
    import sys

    pytest.importorskip("rl_zoo3")
    env_id = "quadgym/QuadrupedTracking-Labrador-v0"
    tiny = {
        "ppo": ["n_envs:1", "n_steps:64", "batch_size:32", "n_epochs:1"],
        "sac": ["learning_starts:32", "batch_size:32", "gradient_steps:1"],
    }[algo]
    command = [sys.executable, "-m", "rl_zoo3.train", "--algo", algo, "--env", env_id]
    command += ["--gym-packages", "quadgym", "--num-threads", "1", "--seed", "0"]
    command += ["-conf", str(ROOT / "train" / "hyperparams" / f"{algo}.yml")]
    command += ["-n", "128", "-f", str(tmp_path), "--eval-freq", "64", "--eval-episodes", "1"]
    command += ["--hyperparams", *tiny]
    run = subprocess.run(
        command,
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "'healthy_reward': 20.0" in run.stdout  # the entry's env kwargs
    name = env_id.replace("/", "-")
    assert (tmp_path / algo / f"{name}_1" / f"{name}.zip").is_file()
    from quadgym.train.baselines import evaluate_agent, find_agents

    (agent,) = find_agents([tmp_path])  # the zoo's run, as `quadgym baselines` reads it
    assert (agent.algo, agent.env_id, agent.seed, agent.timesteps) == (algo, env_id, 0, 128)
    assert agent.env_kwargs["healthy_reward"] == 20.0 and agent.wall_seconds > 0
    (row,) = evaluate_agent(agent, episodes=1)
    assert row["algo"] == algo and row["strides"] >= 0
    from quadgym.train.curves import read_evaluations

    curves = read_evaluations(agent.folder)  # the zoo's evaluation episodes, in strides
    assert curves["timesteps"] == [64.0, 128.0]
    assert 0 < curves["strides"][-1] <= 20
    from quadgym.train.curves import learning_curves

    assert len(learning_curves([agent.folder]).axes) == 1  # strides only: no empty axes


def test_a_policy_folder_of_a_renamed_id_loads_as_its_task_with_a_one_line_notice(tmp_path, capsys):
    """A policy trained when the task was registered as quadgym/Quadruped-Labrador-v1 still
    loads: its config's id is read as the task's, with a notice, not a DeprecationWarning."""
    import shutil
    import warnings

    pytest.importorskip("stable_baselines3")
    from quadgym.envs import RENAMED_IDS
    from quadgym.train.baselines import Agent
    from quadgym.train.policies import POLICIES

    assert RENAMED_IDS == {
        f"quadgym/Quadruped-{p.capitalize()}-v1": f"quadgym/QuadrupedTracking-{p.capitalize()}-v0"
        for p in PRESETS
    }
    folder = tmp_path / "labrador"
    shutil.copytree(POLICIES / "labrador-tracking", folder)
    config = folder / "config.yml"
    config.write_text(config.read_text().replace(IDS[-1], "quadgym/Quadruped-Labrador-v1"))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        agent = Agent.read(folder)
        model, normalize = agent.load()
        assert Agent.read(folder) == agent
    assert agent.env_id == IDS[-1] == "quadgym/QuadrupedTracking-Labrador-v0"
    assert normalize is not None and model.observation_space.shape == (33,)
    assert not [w for w in caught if "quadgym" in str(w.message)]
    (notice,) = capsys.readouterr().err.splitlines()  # once, though read twice
    assert notice == (
        f"quadgym: {config} names quadgym/Quadruped-Labrador-v1, registered as {IDS[-1]}: "
        f"read as {IDS[-1]} (write {IDS[-1]} there to keep this quiet)"
    )
