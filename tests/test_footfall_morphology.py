"""The footfall env of any gait on a body drawn per episode (quadgym.envs.footfall_morphology_v0):
its physics equals the fixed-body env's bit for bit, its model is rebuilt for the drawn body,
its draws, observation, registration and argument checks."""

import inspect
from dataclasses import replace

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
mujoco = pytest.importorskip("mujoco")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from quadgym.envs.footfall_asymmetric_v0 import (  # noqa: E402
    ASYMMETRIC_EXTRAS,
    FootfallAsymmetricEnv,
)
from quadgym.envs.footfall_morphology_v0 import (  # noqa: E402
    MORPHOLOGY_EXTRAS,
    STRIDE_RELATION,
    FootfallMorphologyEnv,
)
from quadgym.envs.observation import QUADRUPED_OBSERVATION  # noqa: E402
from quadgym.envs.quadruped_v0 import QuadrupedEnv  # noqa: E402
from quadgym.morphology import PRESETS, Morphology  # noqa: E402

#: The observation's blocks; FootfallAsymmetricEnv's speed-conditioned part comes first.
BLOCKS = QUADRUPED_OBSERVATION + ASYMMETRIC_EXTRAS + MORPHOLOGY_EXTRAS
SHARED = QUADRUPED_OBSERVATION.size + ASYMMETRIC_EXTRAS.size - 1  # without "speed"
#: Info entries the drawn-body env adds.
TASK_INFO = ("morphology", "condition")


def _pinned(morphology: Morphology, speed: float, **kwargs) -> FootfallMorphologyEnv:
    """The drawn-body env with every range pinned to ``morphology`` and ``speed``."""
    return FootfallMorphologyEnv(
        fore_mass_range=(morphology.fore_mass,) * 2,
        hind_leg_range=(morphology.hind_leg_length,) * 2,
        fore_leg_range=(morphology.fore_leg_length,) * 2,
        speed_range=(speed, speed),
        body_length=morphology.body_length,
        **kwargs,
    )


def _fixed(morphology: Morphology, speed: float) -> FootfallAsymmetricEnv:
    """FootfallAsymmetricEnv at ``morphology`` and ``speed``, striding by the relation."""
    return FootfallAsymmetricEnv(
        morphology=morphology, speed=speed, stride_length=STRIDE_RELATION(speed)
    )


def _assert_info_equal(drawn: dict, fixed: dict):
    assert set(drawn) == set(fixed) | set(TASK_INFO)
    for key, value in fixed.items():
        if isinstance(value, dict):
            assert drawn[key] == value, key
        else:
            np.testing.assert_array_equal(drawn[key], value, err_msg=key)


def _assert_same_rollout(drawn, fixed, seed: int, steps: int, rng):
    """Seeded reset and ``steps`` random actions: equal observations (the shared part, then
    the speed), rewards, terminations and info, bit for bit."""
    a, info_a = drawn.reset(seed=seed)
    b, info_b = fixed.reset(seed=seed)
    np.testing.assert_array_equal(a[:SHARED], b)
    _assert_info_equal(info_a, info_b)
    for _ in range(steps):
        action = rng.uniform(-1.0, 1.0, 13).astype(np.float32)
        a, reward_a, term_a, trunc_a, info_a = drawn.step(action)
        b, reward_b, term_b, trunc_b, info_b = fixed.step(action)
        np.testing.assert_array_equal(a[:SHARED], b)
        assert (reward_a, term_a, trunc_a) == (reward_b, term_b, trunc_b)
        _assert_info_equal(info_a, info_b)
        if term_b:
            break
    return a


def _model_arrays(model) -> dict[str, np.ndarray]:
    arrays = {
        name: getattr(model, name)
        for name in dir(model)
        if not name.startswith("_") and isinstance(getattr(model, name), np.ndarray)
    }
    arrays["opt.timestep"] = np.array(model.opt.timestep)
    arrays["opt.gravity"] = model.opt.gravity
    return arrays


def test_the_docstring_holds_the_observation_table():
    doc = inspect.cleandoc(FootfallMorphologyEnv.__doc__)
    assert (ASYMMETRIC_EXTRAS + MORPHOLOGY_EXTRAS).table(first=QUADRUPED_OBSERVATION.size) in doc
    assert f"``Box(low, high, ({BLOCKS.size},), float64)``" in doc
    assert "``Box(-1, 1, (13,), float32)``" in doc
    # the study's relation, reused from the Malinois preset
    assert STRIDE_RELATION(1.0) == 1.04 + 1.36


@pytest.mark.parametrize(
    ("name", "speed"), [("malinois", 1.0), ("dalmatian", PRESETS["dalmatian"].speed)]
)
def test_pinned_to_a_preset_body_the_physics_equals_the_fixed_body_env(name, speed):
    morphology = PRESETS[name].morphology
    drawn, fixed = _pinned(morphology, speed), _fixed(morphology, speed)
    base = drawn.base
    rng = np.random.default_rng(7)
    for seed in (0, 11):
        obs = _assert_same_rollout(drawn, fixed, seed, steps=4, rng=rng)
        expected = [morphology.fore_mass, morphology.hind_leg_length]
        expected += [morphology.fore_leg_length, STRIDE_RELATION(speed), speed]
        slices = BLOCKS.slices()
        names = ("fore_mass", "hind_leg_length", "fore_leg_length", "stride_length", "speed")
        np.testing.assert_array_equal([obs[slices[n]][0] for n in names], expected)
    assert drawn.base is base  # pinned: built once, never rebuilt
    assert drawn.observation_space.contains(obs)


def test_a_drawn_body_rebuilds_the_model_and_runs_as_the_fixed_body_env():
    drawn = FootfallMorphologyEnv(body_length=0.5)
    first_model = drawn.base.model
    rng = np.random.default_rng(3)
    for seed in (2, 5):
        _, info = drawn.reset(seed=seed)
        body, condition = drawn.morphology, drawn.condition
        assert info["morphology"] == {
            "fore_mass": body.fore_mass,
            "hind_leg_length": body.hind_leg_length,
            "fore_leg_length": body.fore_leg_length,
        }
        assert info["condition"] == {
            "speed": condition.speed,
            "stride_length": condition.stride_length,
        }
        assert condition.stride_length == STRIDE_RELATION(condition.speed)
        assert drawn.base.model is not first_model and body.body_length == 0.5
        # the model is the one a fresh QuadrupedEnv builds for the drawn body and condition
        fresh = QuadrupedEnv(
            morphology=body, speed=condition.speed, stride_length=condition.stride_length
        ).model
        got, want = _model_arrays(drawn.base.model), _model_arrays(fresh)
        assert got.keys() == want.keys()
        for key in want:
            np.testing.assert_array_equal(got[key], want[key], err_msg=key)
        np.testing.assert_allclose(
            drawn.base.model.body("trunk").inertia[0], body.pitch_inertia * 0.5**2, rtol=1e-8
        )
        np.testing.assert_allclose(
            drawn.base.model.site("shoulder_L").pos[0], body.shoulder_offset * 0.5, rtol=1e-8
        )
        # and its physics is the fixed-body env's at the drawn values, bit for bit
        fixed = _fixed(body, condition.speed)
        _assert_same_rollout(drawn, fixed, seed, steps=3, rng=rng)


def test_draws_stay_in_the_ranges_and_seeded_resets_repeat():
    ranges = {
        "fore_mass_range": (0.58, 0.62),
        "hind_leg_range": (0.9, 1.0),
        "fore_leg_range": (0.75, 0.75),
        "speed_range": (0.5, 1.5),
    }
    env, again = FootfallMorphologyEnv(**ranges), FootfallMorphologyEnv(**ranges)
    seen = []
    for seed in range(8):
        obs, info = env.reset(seed=seed)
        m, c = info["morphology"], info["condition"]
        assert 0.58 <= m["fore_mass"] <= 0.62 and 0.9 <= m["hind_leg_length"] <= 1.0
        assert m["fore_leg_length"] == 0.75 and 0.5 <= c["speed"] <= 1.5
        assert env.observation_space.contains(obs)
        seen.append(m["fore_mass"])
        np.testing.assert_array_equal(again.reset(seed=seed)[0], obs)
    assert len(set(seen)) == len(seen)  # each seed its own body
    # unseeded resets go on drawing from the seeded stream
    env.reset(seed=1), again.reset(seed=1)
    for _ in range(3):
        np.testing.assert_array_equal(env.reset()[0], again.reset()[0])


def test_a_stride_scale_range_draws_the_stride_length_about_the_relation():
    """D' = s (1.04 + 1.36 U'_H) with s drawn in its range, observed, and the physics that of
    the fixed-body env at that D'; the default range (1, 1) draws nothing extra."""
    env = FootfallMorphologyEnv(stride_scale_range=(0.7, 1.1), speed_range=(0.5, 1.5))
    scales = []
    for seed in range(6):
        obs, info = env.reset(seed=seed)
        c = info["condition"]
        scale = c["stride_length"] / STRIDE_RELATION(c["speed"])
        assert 0.7 <= scale <= 1.1
        assert obs[BLOCKS.slices()["stride_length"]][0] == c["stride_length"]
        scales.append(scale)
    assert len(set(np.round(scales, 12))) == 6
    fixed = FootfallAsymmetricEnv(
        morphology=env.morphology, speed=env.condition.speed, stride_length=c["stride_length"]
    )
    fixed.reset(seed=5)
    np.testing.assert_array_equal(env.base.model.opt.timestep, fixed.base.model.opt.timestep)
    action = np.linspace(-0.5, 0.5, 13).astype(np.float32)
    a, reward_a, *_ = env.step(action)
    b, reward_b, *_ = fixed.step(action)
    np.testing.assert_array_equal(a[: b.size], b)
    assert reward_a == reward_b
    # a pinned scale of 1 is the env without the argument, draw for draw
    plain, pinned = FootfallMorphologyEnv(), FootfallMorphologyEnv(stride_scale_range=(1, 1))
    plain.reset(seed=3), pinned.reset(seed=3)
    for _ in range(3):
        np.testing.assert_array_equal(plain.reset()[0], pinned.reset()[0])


def test_reset_options_set_the_body_and_speed():
    env = FootfallMorphologyEnv()
    dalmatian = PRESETS["dalmatian"].morphology
    obs, info = env.reset(seed=0, options={"morphology": dalmatian, "speed": 0.39})
    assert env.morphology == replace(dalmatian, body_length=1.0)
    assert info["condition"]["speed"] == 0.39
    with pytest.raises(ValueError, match=r"fore_mass must be in fore_mass_range \[0.55, 0.7\]"):
        env.reset(options={"morphology": replace(dalmatian, fore_mass=0.5)})
    with pytest.raises(ValueError, match=r"must be in speed_range \[0.3, 2.8\]"):
        env.reset(options={"speed": 3.0})
    with pytest.raises(ValueError, match="must be a Morphology"):
        env.reset(options={"morphology": "dalmatian"})


def test_the_id_is_registered_and_passes_check_env():
    from quadgym.envs import ENV_IDS

    assert "quadgym/FootfallMorphology-v0" in ENV_IDS
    env = gym.make("quadgym/FootfallMorphology-v0")
    assert env.spec.max_episode_steps == 20
    obs, _ = env.reset(seed=0)
    assert obs.shape == (52,) and env.observation_space.contains(obs)
    assert env.unwrapped.observation_structure == BLOCKS.sizes()
    check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"fore_mass_range": (0.7, 0.55)}, r"fore_mass_range must satisfy 0 < low <= high < 1"),
        ({"fore_mass_range": (0.5, 1.0)}, r"fore_mass_range must satisfy 0 < low <= high < 1"),
        ({"hind_leg_range": (0.0, 1.0)}, r"hind_leg_range must satisfy 0.05 < low <= high <= 5"),
        ({"fore_leg_range": (1.0, 6.0)}, r"fore_leg_range must satisfy 0.05 < low <= high <= 5"),
        ({"fore_leg_range": (np.nan, 1.0)}, "fore_leg_range must satisfy"),
        ({"speed_range": (0.0, 1.0)}, r"speed_range must satisfy 0 < low <= high <= 10"),
        ({"speed_range": 1.0}, r"speed_range must be a \(low, high\) pair"),
        ({"speed_range": None}, r"speed_range must be a \(low, high\) pair"),
        ({"hind_leg_range": (0.8, 0.9, 1.0)}, r"hind_leg_range must be a \(low, high\) pair"),
        ({"stride_scale_range": (0.0, 1.0)}, r"stride_scale_range must satisfy 0 < low"),
        ({"body_length": 0.0}, r"body_length \(l_B, m\) must lie in \(0.0, 10.0\]"),
        ({"speed": 1.0}, "draws 'speed'"),
        ({"preset": "labrador"}, "draws 'preset'"),
    ],
)
def test_bad_arguments_raise_naming_them(kwargs, message):
    with pytest.raises(ValueError, match=message):
        FootfallMorphologyEnv(**kwargs)
