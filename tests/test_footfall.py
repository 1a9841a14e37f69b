"""Tests of the footfall-pattern env and its force-profile generator (quadgym.envs)."""

import pickle

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("mujoco")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from quadgym import cost_of_transport  # noqa: E402
from quadgym.envs.footfall_v0 import FootfallEnv  # noqa: E402
from quadgym.envs.gait_generator import FootfallPattern, GeneratorGains  # noqa: E402
from quadgym.envs.observation import QUADRUPED_OBSERVATION  # noqa: E402
from quadgym.gait import analyse_gait, contact_intervals, duty_factors  # noqa: E402

#: Hand-made patterns: a Labrador trot and a Dalmatian lateral-sequence walk.
TROT = FootfallPattern(0.4, 0.4, 0.5, 0.0, 0.0, 0.75, 0.75)
WALK = FootfallPattern(0.7, 0.7, 0.25, 0.0, 0.0, 0.85, 0.85)


def _action(pattern: FootfallPattern) -> np.ndarray:
    """The action whose pattern is ``pattern`` (inverse of FootfallPattern.from_action)."""
    p = FootfallPattern
    duty = (p.DUTY_MAX + p.DUTY_MIN) / 2, (p.DUTY_MAX - p.DUTY_MIN) / 2
    height = (1 + p.HEIGHT_MIN) / 2, (1 - p.HEIGHT_MIN) / 2
    return np.array(
        [
            (pattern.duty_hind - duty[0]) / duty[1],
            (pattern.duty_fore - duty[0]) / duty[1],
            4 * pattern.fore_phase - 1,
            pattern.offset_hind / p.OFFSET_MAX,
            pattern.offset_fore / p.OFFSET_MAX,
            (pattern.height_hind - height[0]) / height[1],
            (pattern.height_fore - height[0]) / height[1],
        ]
    )


def _run(env, pattern, strides):
    env.reset(seed=0)
    infos = []
    for _ in range(strides):
        _, reward, terminated, _, info = env.step(_action(pattern))
        infos.append((reward, info))
        if terminated:
            break
    return infos, terminated


def test_pattern_from_action_maps_onto_the_ranges():
    p = FootfallPattern
    low, high = p.from_action(-np.ones(7)), p.from_action(np.ones(7))
    assert low.duty_hind == pytest.approx(p.DUTY_MIN) and high.duty_fore == pytest.approx(
        p.DUTY_MAX
    )
    assert low.fore_phase == 0.0 and high.fore_phase == 0.5
    assert low.offset_hind == -p.OFFSET_MAX and low.height_fore == pytest.approx(p.HEIGHT_MIN)
    assert p.from_action(_action(TROT)).as_array() == pytest.approx(TROT.as_array())
    assert TROT.touchdown_phases() == pytest.approx([0.0, 0.5, 0.5, 0.0])
    assert WALK.touchdown_phases() == pytest.approx([0.0, 0.5, 0.25, 0.75])


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("duty_hind", 0.9, r"duty_hind must be in \[0.25, 0.8\]"),
        ("fore_phase", 0.6, r"fore_phase must be in \[0.0, 0.5\]"),
        ("offset_fore", 0.3, r"offset_fore must be in \[-0.2, 0.2\]"),
        ("height_hind", 0.5, r"height_hind must be in \[0.6, 1.0\]"),
    ],
)
def test_pattern_rejects_values_out_of_range(field, value, message):
    with pytest.raises(ValueError, match=message):
        FootfallPattern(**{field: value})
    with pytest.raises(ValueError, match="speed gain must be >= 0"):
        GeneratorGains(speed=-1.0)


def test_check_env_and_reward_is_sum_of_terms():
    env = FootfallEnv()
    check_env(env, skip_render_check=True)
    env.reset(seed=1)
    env.action_space.seed(1)
    for _ in range(5):
        _, reward, terminated, _, info = env.step(env.action_space.sample())
        terms = [v for k, v in info.items() if k.startswith("reward_")]
        assert len(terms) == 3 and reward == pytest.approx(sum(terms), abs=1e-12)
        if terminated:
            break


def test_deterministic_under_seed_and_bad_actions_are_clipped():
    def run(seed, action):
        env = FootfallEnv(preset="dalmatian")
        obs, _ = env.reset(seed=seed)
        return np.append(obs, env.step(action)[0])

    a = _action(WALK)
    np.testing.assert_array_equal(run(3, a), run(3, a))
    assert not np.array_equal(run(3, a), run(4, a))
    bad = a.copy()
    bad[[0, 3]] = [np.nan, np.inf]
    fixed = a.copy()
    fixed[[0, 3]] = [0.0, 1.0]
    np.testing.assert_array_equal(run(3, bad), run(3, fixed))
    with pytest.raises(ValueError, match=r"action must have shape \(7,\), got shape \(8,\)"):
        FootfallEnv().step(np.zeros(8))


def test_scripted_trot_runs_ten_strides_as_a_trot_at_the_target_speed():
    env = FootfallEnv(preset="labrador")
    infos, terminated = _run(env, TROT, 12)
    assert not terminated and len(infos) == 12
    steady = [info for _, info in infos[2:]]
    speed = np.mean([i["stride_distance"] for i in steady]) / env.condition.stride_length
    assert speed == pytest.approx(1.0, abs=0.05)
    trajectory = env.trajectory()
    assert analyse_gait(trajectory.window(11, 12)).gait == "trot"
    # the env's per-stride cost is the shared cost function of the recorded stride
    for k in (5, 11):
        stride = trajectory.window(k, k + 1)
        assert infos[k][1]["stride_cost_of_transport"] == pytest.approx(
            cost_of_transport(stride).total, rel=1e-9
        )


def test_scripted_walk_is_a_singlefoot_whose_footfalls_follow_the_pattern():
    env = FootfallEnv(preset="dalmatian")
    infos, terminated = _run(env, WALK, 10)
    assert not terminated and len(infos) == 10
    stride = env.trajectory().window(9, 10)
    assert analyse_gait(stride).gait.endswith("singlefoot")
    intervals = contact_intervals(stride.time, stride.force)
    assert all(len(limb) == 1 for limb in intervals)
    # touchdowns at the scheduled phases (the first force above threshold within one step)
    touchdown = np.array([limb[0][0] for limb in intervals])
    phase_error = (touchdown - WALK.touchdown_phases() + 0.5) % 1.0 - 0.5
    assert np.abs(phase_error).max() < 1.0 / env.steps_per_stride
    # stances never outlast their schedule; Eq 7 ends some early where the leg reaches l'_max
    # (measured: hind 0.65, fore 0.57-0.59 of the scheduled 0.7)
    duty = duty_factors(intervals)
    assert np.all(duty <= WALK.duty_factors() + 1e-9)
    assert np.all(duty >= WALK.duty_factors() - 0.15)


def test_footfall_ids_are_registered_with_twenty_stride_episodes():
    env = gym.make("quadgym/Footfall-Dalmatian-v0")
    assert env.spec.max_episode_steps == 20
    assert env.unwrapped.condition.speed == pytest.approx(0.39)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (41,) and env.observation_space.contains(obs)
    with pytest.raises(ValueError, match="does not take 'frame_skip'"):
        FootfallEnv(frame_skip=2)


def test_speed_conditioned_env_draws_its_speed_per_episode_and_observes_it():
    env = FootfallEnv(preset="malinois", speed_range=(0.5, 1.1))
    check_env(env, skip_render_check=True)
    speeds = {env.reset(seed=seed)[0][-1] for seed in range(5)}
    assert len(speeds) == 5 and all(0.5 <= u <= 1.1 for u in speeds)
    obs, _ = env.reset(seed=0, options={"speed": 0.8})
    assert obs.shape == (42,) and env.observation_space.contains(obs)
    # the condition follows the Malinois stride relation D' = 1.04 + 1.36 U'_H (Table 2)
    assert obs[-1] == 0.8 and env.condition.speed == 0.8
    assert env.condition.stride_length == pytest.approx(1.04 + 1.36 * 0.8)
    assert obs[QUADRUPED_OBSERVATION.slices()["target_x_velocity"]] == pytest.approx(
        env.condition.stride_length
    )
    with pytest.raises(ValueError, match=r"must be in speed_range \[0.5, 1.1\]"):
        env.reset(seed=0, options={"speed": 1.2})
    with pytest.raises(ValueError, match="needs a speed-conditioned env"):
        FootfallEnv(preset="malinois").reset(seed=0, options={"speed": 1.2})


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"speed_range": (1.0, 0.5)}, "0 < low <= high <= 10"),
        ({"speed_range": (0.0, 0.5)}, "0 < low <= high <= 10"),
        ({"speed_range": 0.5}, r"a \(low, high\) pair"),
        ({"speed_range": (0.5, 1.0), "speed": 0.7}, "either speed or speed_range"),
    ],
)
def test_speed_range_errors_name_the_parameter(kwargs, message):
    with pytest.raises(ValueError, match=message):
        FootfallEnv(preset="malinois", **kwargs)


def test_speed_conditioned_env_at_a_speed_is_the_fixed_speed_env():
    # rebuilt at reset, the speed-conditioned env runs the same physics and rewards as the env
    # made at that speed; only the appended U'_H differs
    conditioned = FootfallEnv(preset="malinois", speed_range=(0.5, 1.1))
    fixed = FootfallEnv(preset="malinois", speed=0.9)
    a, b = conditioned.reset(seed=2, options={"speed": 0.9})[0], fixed.reset(seed=2)[0]
    np.testing.assert_array_equal(a[:-1], b)
    for _ in range(3):
        (a, ra, *_), (b, rb, *_) = conditioned.step(_action(TROT)), fixed.step(_action(TROT))
        np.testing.assert_array_equal(a[:-1], b)
        assert ra == rb
    np.testing.assert_array_equal(conditioned.trajectory().trunk, fixed.trajectory().trunk)
    # a pickled copy goes on exactly as the original, and draws the same next speed
    copy = pickle.loads(pickle.dumps(conditioned))
    np.testing.assert_array_equal(copy.step(_action(TROT))[0], conditioned.step(_action(TROT))[0])
    np.testing.assert_array_equal(copy.reset()[0], conditioned.reset()[0])
