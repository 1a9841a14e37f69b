"""The observation's structure (quadgym.envs.observation): the docstring tables, the bounds and
the named blocks of real observations, each against the structure or a hand computation."""

import inspect
import math

import numpy as np
import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("mujoco")

from quadgym.envs.footfall_v0 import FOOTFALL_EXTRAS, FootfallEnv  # noqa: E402
from quadgym.envs.observation import (  # noqa: E402
    QUADRUPED_OBSERVATION,
    ObservationBlock,
    ObservationStructure,
)
from quadgym.envs.quadruped_v0 import QuadrupedEnv  # noqa: E402
from quadgym.trajectory import HIND  # noqa: E402

OBS = QUADRUPED_OBSERVATION.slices()


def test_the_docstring_tables_are_the_structures():
    quadruped = inspect.cleandoc(QuadrupedEnv.__doc__)
    assert QUADRUPED_OBSERVATION.table() in quadruped
    assert f"``Box(low, high, ({QUADRUPED_OBSERVATION.size},), float64)``" in quadruped
    footfall = inspect.cleandoc(FootfallEnv.__doc__)
    assert FOOTFALL_EXTRAS.table(first=QUADRUPED_OBSERVATION.size) in footfall
    size = QUADRUPED_OBSERVATION.size + FOOTFALL_EXTRAS.size - 1  # "speed" with speed_range only
    assert f"``Box(low, high, ({size},), float64)``" in footfall


def test_observation_structure_is_gymnasiums_name_to_size_dict():
    env = QuadrupedEnv()
    assert env.observation_structure == QUADRUPED_OBSERVATION.sizes()
    assert sum(env.observation_structure.values()) == env.observation_space.shape[0] == 32
    assert list(env.observation_structure)[:3] == ["height", "pitch", "x_velocity"]
    plain, conditioned = FootfallEnv(), FootfallEnv(speed_range=(0.5, 1.0))
    assert (
        list(plain.observation_structure)
        == [*env.observation_structure, *FOOTFALL_EXTRAS.sizes()][:-1]
    )
    assert list(conditioned.observation_structure)[-1] == "speed"
    for footfall in (plain, conditioned):
        assert sum(footfall.observation_structure.values()) == footfall.observation_space.shape[0]


def test_bounds_follow_the_structure():
    env = QuadrupedEnv(preset="dalmatian", max_force=2.5)
    low, high = env.observation_space.low, env.observation_space.high
    d = env.condition.stride_length
    np.testing.assert_array_equal(high[OBS["x_velocity"]], [10 * d])
    np.testing.assert_array_equal(low[OBS["leg_length_rate"]], [-10 * d] * 4)
    np.testing.assert_array_equal(high[OBS["pitch_rate"]], [20 * math.pi])
    np.testing.assert_array_equal(high[OBS["force"]], [2.5] * 4)
    np.testing.assert_array_equal(low[OBS["force"]], [0.0] * 4)
    np.testing.assert_array_equal(low[OBS["phase_clock"]], [-1.0, -1.0])
    footfall = FootfallEnv().observation_space
    np.testing.assert_array_equal(footfall.low[32:], [-1.0] * 7 + [0.0, -0.3])
    np.testing.assert_array_equal(footfall.high[32:], [1.0] * 7 + [3.0, 0.3])
    with pytest.raises(ValueError, match="needs max_force"):
        QUADRUPED_OBSERVATION.bounds(stride_length=1.0)


def test_blocks_name_their_bounds_and_check_their_fields():
    assert ObservationBlock("a", 1, "", "1", 1.0, "F'max").bound_text == "[0, F'max]"
    assert ObservationBlock("a", 1, "", "1", 20.0, "pi", signed=True).bound_text == "+-20 pi"
    assert ObservationBlock("a", 1, "", "1", 0.3, signed=True).bound_text == "+-0.3"
    with pytest.raises(ValueError, match="scale"):
        ObservationBlock("a", 1, "", "1", 1.0, "g")
    with pytest.raises(ValueError, match="unique"):
        ObservationStructure((ObservationBlock("a", 1, "", "1", 1.0),) * 2)


def test_each_named_block_holds_what_it_says_on_a_hand_set_state():
    env = QuadrupedEnv(preset="labrador", min_swing=0.2)
    m, d = env.morphology, env.condition.stride_length
    x, y, theta, vx, vy, omega = trunk = [0.1, 0.75, -0.08, 1.3, 0.2, 0.5]
    foot = np.array([-0.3, 0.2, 0.7, 0.5])
    force = np.array([0.4, 0.0, 0.0, 0.3])
    contact = force > 0
    obs, _ = env.reset(options={"trunk": trunk, "foot": foot, "force": force})
    block = {name: obs[s] for name, s in OBS.items()}

    np.testing.assert_array_equal(
        [*block["height"], *block["pitch"], *block["x_velocity"]], [y, theta, vx]
    )
    np.testing.assert_array_equal([*block["y_velocity"], *block["pitch_rate"]], [vy, omega])
    # Eq 2-5 by hand: shoulder/hip position and velocity, leg vector from the foot
    offset = np.where(HIND, -m.hip_offset, m.shoulder_offset)
    attach = np.stack([x + offset * math.cos(theta), y + offset * math.sin(theta)])
    attach_rate = np.stack(
        [vx - offset * math.sin(theta) * omega, vy + offset * math.cos(theta) * omega]
    )
    leg = attach - np.stack([foot, np.zeros(4)])
    length = np.hypot(*leg)
    max_length = np.where(HIND, m.hind_leg_length, m.fore_leg_length)
    rate = (leg * attach_rate).sum(axis=0) / length
    np.testing.assert_allclose(block["leg_length"], np.where(contact, length / max_length, 0))
    np.testing.assert_allclose(block["leg_length_rate"], np.where(contact, rate, 0), atol=1e-12)
    np.testing.assert_allclose(block["foot_offset"], np.where(contact, foot - attach[0], 0))
    np.testing.assert_array_equal(block["force"], force)
    np.testing.assert_array_equal(block["contact"], contact)
    np.testing.assert_array_equal(block["phase_clock"], [0.0, 1.0])  # t' = 0
    np.testing.assert_array_equal(block["target_x_velocity"], [d])
    # never lifted in this episode: ready; planted: 0
    np.testing.assert_array_equal(block["swing_readiness"], np.where(contact, 0.0, 1.0))

    # release the left hind: it lifts off at the end of the step, t' = dt'
    release = env.action_for(force, np.zeros(4))
    release[0] = -1.0
    env.step(release)
    obs, *_ = env.step(release)
    dt = env.dt_normalised
    assert obs[OBS["contact"]][0] == 0.0 and obs[OBS["force"]][0] == 0.0
    assert obs[OBS["swing_readiness"]][0] == pytest.approx(dt / 0.2)  # a step in swing
    np.testing.assert_allclose(
        obs[OBS["phase_clock"]], [math.sin(4 * math.pi * dt), math.cos(4 * math.pi * dt)]
    )


def test_the_footfall_blocks_hold_what_they_say():
    env = FootfallEnv(preset="malinois", speed_range=(0.5, 1.1))
    slices = (QUADRUPED_OBSERVATION + FOOTFALL_EXTRAS).slices()
    obs, _ = env.reset(seed=0, options={"speed": 0.8})
    start = env.base.trunk_state()[0]
    np.testing.assert_array_equal(obs[slices["previous_action"]], np.zeros(7))
    assert obs[slices["previous_speed"]] == 1.0 and obs[slices["touchdown_trim"]] == 0.0
    assert obs[slices["speed"]] == 0.8
    action = np.linspace(-0.5, 0.5, 7)
    obs, _, _, _, info = env.step(action)
    np.testing.assert_array_equal(obs[slices["previous_action"]], action)
    distance = (info["x_position"] - start) / env.condition.stride_length
    assert obs[slices["previous_speed"]] == pytest.approx(min(max(distance, 0.0), 3.0))
    assert obs[slices["touchdown_trim"]] == env.generator.trim
