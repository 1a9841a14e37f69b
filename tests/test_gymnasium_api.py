"""Gymnasium's conventions on every registered quadgym id: each id the only version of its
name (made without a DeprecationWarning), ``check_env`` with its render check, actions of the
wrong shape, env specs that re-create the env, and the declared render fps."""

import re
import subprocess
import sys
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("mujoco")

from gymnasium.envs.registration import parse_env_id  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402
from gymnasium.wrappers import OrderEnforcing, PassiveEnvChecker, TimeLimit  # noqa: E402

from quadgym import ENV_IDS  # noqa: E402
from quadgym.envs.mjcf import GRAVITY  # noqa: E402
from quadgym.envs.symmetric import SymmetricGait  # noqa: E402

#: One id of each family: the per-step env, its symmetrical-gait wrapper, the footfall env.
FAMILIES = [
    f"quadgym/{family}-Labrador-v0" for family in ("Quadruped", "QuadrupedSymmetric", "Footfall")
]
#: check_env's advice to check the unwrapped env instead: given for the symmetrical-gait ids,
#: whose env is a wrapper by design.
WRAPPED = "is different from the unwrapped version"


def _entry_point_env(env_id: str) -> gym.Env:
    """The env of ``env_id`` as its entry point returns it, below the wrappers gym.make adds."""
    env = gym.make(env_id)
    while isinstance(env, (TimeLimit, OrderEnforcing, PassiveEnvChecker)):
        env = env.env
    return env


def _first_steps(env: gym.Env, steps: int = 3) -> list[np.ndarray]:
    obs, _ = env.reset(seed=5)
    out = [obs]
    for _ in range(steps):
        out.append(env.step(np.full(env.action_space.shape, 0.1, np.float32))[0])
    return out


def test_every_id_is_made_without_a_deprecation_warning():
    """Gymnasium warns (a DeprecationWarning) when it makes an id of which a higher version is
    registered; in a fresh process, so that no other test's import or filter intervenes."""
    code = "import gymnasium as gym, quadgym; [gym.make(i).close() for i in quadgym.ENV_IDS]"
    run = subprocess.run(
        [sys.executable, "-W", "error::DeprecationWarning", "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr[-3000:]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_each_id_is_the_only_version_of_its_name(env_id):
    namespace, name, version = parse_env_id(env_id)
    versions = [
        spec.version
        for spec in gym.registry.values()
        if (spec.namespace, spec.name) == (namespace, name)
    ]
    assert versions == [version]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env_reports_nothing(env_id):
    env = _entry_point_env(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)  # the render check re-makes the id with render_mode="rgb_array"
    messages = [str(w.message) for w in caught]
    symmetric = isinstance(env, SymmetricGait)
    assert len(messages) == int(symmetric) and all(WRAPPED in m for m in messages), messages


@pytest.mark.parametrize("env_id", FAMILIES)
def test_an_action_of_another_shape_raises_naming_both_shapes(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    n = env.action_space.shape[0]
    for shape in [(1, n), (n, 1), (n + 1,), ()]:
        expected = re.escape(f"action must have shape ({n},), got shape {shape}")
        with pytest.raises(ValueError, match=expected):
            env.step(np.zeros(shape, dtype=np.float32))
        with pytest.raises(ValueError, match=expected):
            env.step(np.zeros(shape).tolist())


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_spec_re_creates_an_equal_env(env_id):
    env = gym.make(env_id, max_episode_steps=40)
    again = gym.make(env.spec)
    assert again.spec == env.spec and str(again) == str(env)
    for a, b in zip(_first_steps(env), _first_steps(again), strict=True):
        np.testing.assert_array_equal(a, b)


def test_the_symmetric_wrapper_records_its_arguments_in_the_spec():
    env = gym.make("quadgym/QuadrupedSymmetric-Dalmatian-v0")
    assert env.spec.kwargs == {"preset": "dalmatian"}
    assert [(w.name, w.kwargs) for w in env.spec.additional_wrappers] == [("SymmetricGait", {})]
    # around an env made by id, too: gym.make re-applies the wrapper from its spec
    wrapped = SymmetricGait(gym.make("quadgym/Quadruped-Dalmatian-v0", speed=0.5))
    again = gym.make(wrapped.spec)
    assert isinstance(again, SymmetricGait) and again.spec == wrapped.spec
    assert again.unwrapped.condition.speed == 0.5
    for a, b in zip(_first_steps(wrapped), _first_steps(again), strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_render_fps_is_one_frame_per_step_at_real_time(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    info = env.step(np.zeros(env.action_space.shape, np.float32))[4]
    base = env.unwrapped
    step_seconds = info["time"] * base.condition.period_seconds(base.morphology, GRAVITY)
    # the per-step env rounds to whole frames per second (49-116 of them), to under 1 %
    assert env.metadata["render_fps"] == pytest.approx(1.0 / step_seconds, rel=0.01)
