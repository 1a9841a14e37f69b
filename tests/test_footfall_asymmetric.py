"""The footfall-pattern env of any gait: the asymmetric pattern, its action layout, the stance
force shapes, and the env (quadgym.envs.footfall_asymmetric_v0, gait_generator,
action_layout)."""

import inspect
import math
from dataclasses import replace

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("mujoco")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from quadgym.envs.action_layout import ActionEntry, ActionLayout  # noqa: E402
from quadgym.envs.footfall_asymmetric_v0 import (  # noqa: E402
    ASYMMETRIC_EXTRAS,
    FootfallAsymmetricEnv,
)
from quadgym.envs.gait_generator import (  # noqa: E402
    ASYMMETRIC_ACTION,
    AsymmetricFootfallPattern,
    FootfallPattern,
    ForceProfileGenerator,
    stance_shape,
)
from quadgym.envs.observation import QUADRUPED_OBSERVATION  # noqa: E402
from quadgym.envs.quadruped_v0 import QuadrupedEnv  # noqa: E402
from quadgym.gait import analyse_gait, grf_humps  # noqa: E402

P = AsymmetricFootfallPattern
#: Asymmetric patterns the env holds: a Labrador trot with unequal lags and duty factors, and a
#: Dalmatian singlefoot walk with two-hump forces, lags and duty factors off the symmetry.
LABRADOR_RUN = P(0.45, 0.55, 0.55, 0.42, 0.45, 0.44, 0.47, 0.0, 0.0, 0.75, 0.75, 0.0, 0.0)
DALMATIAN_WALK = P(0.55, 0.22, 0.45, 0.66, 0.7, 0.64, 0.68, 0.0, 0.0, 0.85, 0.85, 0.35, 0.35)


def _circular(a, b):
    """Distance between phases on the unit circle."""
    d = (np.asarray(a) - np.asarray(b)) % 1.0
    return np.minimum(d, 1.0 - d)


def test_the_layout_is_the_pattern_and_the_docstring_table():
    assert [f for f in P.__dataclass_fields__] == list(ASYMMETRIC_ACTION.names)
    doc = inspect.cleandoc(FootfallAsymmetricEnv.__doc__)
    assert ASYMMETRIC_ACTION.table() in doc
    assert ASYMMETRIC_EXTRAS.table(first=QUADRUPED_OBSERVATION.size) in doc
    size = QUADRUPED_OBSERVATION.size + ASYMMETRIC_EXTRAS.size - 1  # "speed" with speed_range
    assert f"``Box(low, high, ({size},), float64)``" in doc
    assert f"``Box(-1, 1, ({ASYMMETRIC_ACTION.size},), float32)``" in doc
    # the defaults are the symmetrical pattern's defaults
    assert P() == P.from_symmetric(FootfallPattern())


def test_actions_map_linearly_onto_the_ranges_and_lags_wrap():
    low, high, mid = (P.from_action(np.full(13, v)) for v in (-1.0, 1.0, 0.0))
    assert (low.hind_lag, low.duty_RF, low.offset_fore, low.height_hind, low.hump_fore) == (
        0.0,
        FootfallPattern.DUTY_MIN,
        -FootfallPattern.OFFSET_MAX,
        FootfallPattern.HEIGHT_MIN,
        0.0,
    )
    assert high.duty_LH == pytest.approx(FootfallPattern.DUTY_MAX)
    # a lag runs once round the stride: a = -1 and +1 are half a stride from its a = 0
    assert (high.hind_lag, high.pair_lag, low.pair_lag) == (0.0, 0.75, 0.75)
    # a = 0 is quadgym/Footfall-v0's a = 0 (a singlefoot walk) with hump weights 0.5
    symmetric = P.from_symmetric(FootfallPattern.from_action(np.zeros(7)))
    np.testing.assert_allclose(
        mid.as_array(), replace(symmetric, hump_hind=0.5, hump_fore=0.5).as_array(), atol=1e-15
    )
    assert FootfallAsymmetricEnv().reset_pattern == mid
    for pattern in (LABRADOR_RUN, DALMATIAN_WALK):
        again = P.from_action(pattern.action())
        np.testing.assert_allclose(again.as_array(), pattern.as_array(), atol=1e-12)
    np.testing.assert_allclose(LABRADOR_RUN.touchdown_phases(), [0.0, 0.45, 0.55, 0.1])


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("hind_lag", 1.0, r"hind_lag must be in \[0, 1\) \(T\), got 1.0"),
        ("pair_lag", -0.1, r"pair_lag must be in \[0, 1\) \(T\), got -0.1"),
        ("duty_RF", 0.9, r"duty_RF must be in \[0.25, 0.8\] \(1\), got 0.9"),
        ("offset_fore", 0.3, r"offset_fore must be in \[-0.2, 0.2\] \(l_B\), got 0.3"),
        ("height_fore", 0.5, r"height_fore must be in \[0.6, 1\] \(l'_Fmax\), got 0.5"),
        ("hump_hind", math.nan, r"hump_hind must be in \[0, 1\] \(1\), got nan"),
    ],
)
def test_values_out_of_range_raise_naming_the_entry_its_range_and_unit(field, value, message):
    with pytest.raises(ValueError, match=message):
        P(**{field: value})


def test_bad_layouts_and_actions_raise():
    with pytest.raises(ValueError, match="low must be < high"):
        ActionEntry("a", "", "1", 1.0, 1.0)
    with pytest.raises(ValueError, match="origin must be a periodic entry's value"):
        ActionEntry("a", "", "1", 0.0, 1.0, origin=0.5)
    with pytest.raises(ValueError, match="unique"):
        ActionLayout((ActionEntry("a", "", "1", 0.0, 1.0),) * 2)
    with pytest.raises(ValueError, match=r"action must have shape \(13,\), got shape \(7,\)"):
        P.from_action(np.zeros(7))
    env = FootfallAsymmetricEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must have shape \(13,\), got shape \(1, 13\)"):
        env.step(np.zeros((1, 13)))
    # NaN becomes the middle of its range, +-inf the range's end, as in quadgym/Footfall-v0
    bad, fixed = np.zeros(13), np.zeros(13)
    bad[[0, 3]], fixed[[0, 3]] = [np.nan, np.inf], [0.0, 1.0]
    a, b = FootfallAsymmetricEnv(), FootfallAsymmetricEnv()
    a.reset(seed=1), b.reset(seed=1)
    np.testing.assert_array_equal(a.step(bad)[0], b.step(fixed)[0])


def test_stance_shapes_keep_the_mean_load_and_have_one_or_two_humps():
    tau = np.linspace(0.0, 1.0, 20001)
    angle = math.pi * tau
    np.testing.assert_array_equal(stance_shape(angle, 0.0), np.sin(angle))
    for w in (0.0, 0.1, 0.35, 1.0):
        s = stance_shape(angle, w)
        assert np.trapezoid(s, tau) == pytest.approx(2.0 / math.pi, abs=1e-8)
        assert s.min() >= 0.0
        assert grf_humps(s) == (2 if w > 1 / 7 else 1)
    assert stance_shape(math.pi / 2, 1.0) == pytest.approx(0.0, abs=1e-15)


def test_a_symmetrical_pattern_as_an_asymmetric_one_gives_the_same_forces_bit_for_bit():
    walk = FootfallPattern(0.7, 0.66, 0.25, 0.02, -0.03, 0.85, 0.8)
    trot = FootfallPattern(0.45, 0.4, 0.5, 0.0, 0.05, 0.75, 0.78)
    envs = [QuadrupedEnv(preset="labrador"), QuadrupedEnv(preset="labrador")]
    generators = [ForceProfileGenerator(env) for env in envs]
    converted = [P.from_symmetric(p) for p in (walk, trot, walk)]
    noise = np.full(6, 0.01)
    starts = [
        g.start_state(p, noise) for g, p in zip(generators, (walk, converted[0]), strict=True)
    ]
    for key in ("trunk", "foot", "force", "contact"):
        np.testing.assert_array_equal(starts[0][key], starts[1][key])
    for env, start in zip(envs, starts, strict=True):
        env.reset(seed=0, options=start)
    steps = 0
    for symmetric, asymmetric in zip((walk, trot, walk), converted, strict=True):
        np.testing.assert_array_equal(symmetric.touchdown_phases(), asymmetric.touchdown_phases())
        for g, p in zip(generators, (symmetric, asymmetric), strict=True):
            g.plan(p, envs[0].time, None if steps == 0 else 1.0)
        for _ in range(envs[0].substeps_per_stride):
            commands = [
                g.command(env.time, env.dt_normalised)
                for g, env in zip(generators, envs, strict=True)
            ]
            np.testing.assert_array_equal(commands[0][0], commands[1][0])  # forces
            np.testing.assert_array_equal(commands[0][1], commands[1][1])  # touchdown offsets
            for env, (force, offset) in zip(envs, commands, strict=True):
                env.step(env.action_for(force, offset))
            steps += 1
    np.testing.assert_array_equal(envs[0].trajectory().force, envs[1].trajectory().force)
    assert envs[0].trajectory().force.max() > 0.3  # the strides loaded the legs


@pytest.mark.parametrize(
    ("preset", "pattern"), [("labrador", LABRADOR_RUN), ("dalmatian", DALMATIAN_WALK)]
)
def test_a_rollout_reads_back_the_lags_and_duty_factors_it_was_given(preset, pattern):
    """Touchdowns happen at the scheduled env step, so the lags are the pattern's to within one
    step (1/50 T); lift-offs come when the force falls through the contact threshold or Eq 7
    ends the stance at full leg length, so duty factors are within 0.04 (measured: at most
    0.006 for the run, 0.029 for the walk's RH)."""
    env = FootfallAsymmetricEnv(preset=preset)
    env.reset(seed=0)
    for _ in range(10):
        *_, terminated, _, info = env.step(pattern.action())
        assert not terminated
    assert info["pattern"] == pytest.approx(
        dict(zip(ASYMMETRIC_ACTION.names, pattern.as_array(), strict=True))
    )
    summary = analyse_gait(env.trajectory().window(9, 10))
    hl, pl, fl = pattern.hind_lag, pattern.pair_lag, pattern.fore_lag
    duty = pattern.duty_factors()
    if summary.forelimbs_swapped:  # the transformation relabelled LF and RF
        pl, fl, duty = (pl + fl) % 1.0, -fl % 1.0, duty[[0, 1, 3, 2]]
    read = (summary.hind_lag, summary.pair_lag, summary.fore_lag)
    assert _circular(read, (hl, pl, fl)).max() <= 1.0 / env.steps_per_stride
    assert np.abs(np.array(list(summary.duty_factor.values())) - duty).max() <= 0.04


def test_the_ids_are_registered_and_pass_check_env():
    ids = [i for i in gym.envs.registry if i.startswith("quadgym/FootfallAsymmetric")]
    assert sorted(ids) == sorted(
        f"quadgym/FootfallAsymmetric{case}-v0"
        for case in ("", "-RidgebackMix", "-Dalmatian", "-Labrador", "-Malinois")
    )
    env = gym.make("quadgym/FootfallAsymmetric-Dalmatian-v0")
    assert env.spec.max_episode_steps == 20
    obs, _ = env.reset(seed=0)
    assert obs.shape == (47,) and env.observation_space.contains(obs)
    assert env.unwrapped.observation_structure["previous_action"] == 13
    check_env(env.unwrapped, skip_render_check=True)
    conditioned = FootfallAsymmetricEnv(preset="malinois", speed_range=(0.5, 1.1))
    check_env(conditioned, skip_render_check=True)
    assert conditioned.reset(seed=0)[0].shape == (48,)
