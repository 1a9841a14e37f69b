"""Every registered id, as Gymnasium's own env tests run it: no NaN anywhere in an info, and two
rollouts with the same seeds equal to the bit (observations, rewards, terminations,
truncations, infos), one env and two envs vectorised under either autoreset mode. Each rollout
crosses at least one episode end: the footfall families' episodes (20 strides, one step each)
are outrun, the per-step families' (1000 steps) end in falls under random actions."""

import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("mujoco")

from gymnasium.utils.env_checker import data_equivalence  # noqa: E402
from gymnasium.vector import AutoresetMode  # noqa: E402

from quadgym import ENV_IDS  # noqa: E402

SEED = 7
#: Steps of a rollout of an env whose episodes are longer than this (the per-step families):
#: random actions make them fall well within it.
PER_STEP_ROLLOUT = 150


def _steps(env_id: str) -> int:
    """Rollout steps: past the registered episode length (the TimeLimit wrapper's) where it is
    short, else :data:`PER_STEP_ROLLOUT`."""
    episode = gym.spec(env_id).max_episode_steps
    return episode + 5 if episode < PER_STEP_ROLLOUT else PER_STEP_ROLLOUT


def _leaves(value):
    """Every number in ``value`` (nested dicts, lists, tuples and arrays, object arrays too)."""
    if isinstance(value, dict):
        for item in value.values():
            yield from _leaves(item)
    elif isinstance(value, (list, tuple)) or (
        isinstance(value, np.ndarray) and value.dtype == object
    ):
        for item in value:
            yield from _leaves(item)
    elif isinstance(value, np.ndarray):
        yield from value.ravel().tolist()
    elif isinstance(value, (int, float, np.number, np.bool_)):
        yield value


def _assert_no_nan(info: dict, where: str) -> None:
    bad = [v for v in _leaves(info) if isinstance(v, (float, np.floating)) and math.isnan(v)]
    assert not bad, f"NaN in the info of {where}: {info}"


def _rollout(env, steps: int) -> tuple[list, int]:
    """Reset with :data:`SEED`, step ``steps`` seeded random actions (resetting a single env
    at each episode end); returns every reset's and step's output and the episode ends."""
    env.action_space.seed(SEED)
    record, ends = [env.reset(seed=SEED)], 0
    vector = isinstance(env, gym.vector.VectorEnv)
    for _ in range(steps):
        step = env.step(env.action_space.sample())
        record.append(step)
        done = np.logical_or(step[2], step[3])
        ends += int(np.sum(done))
        if not vector and done:
            record.append(env.reset())
    env.close()
    return record, ends


def _assert_equal_rollouts(make, steps: int, where: str) -> None:
    first, ends = _rollout(make(), steps)
    again, _ = _rollout(make(), steps)
    assert ends >= 1, f"{where}: no episode ended in {steps} steps"
    assert len(first) == len(again)
    for k, (a, b) in enumerate(zip(first, again, strict=True)):
        _assert_no_nan(a[-1], f"{where}, output {k}")
        assert data_equivalence(a, b, exact=True), f"{where}: output {k} differs: {a} != {b}"


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_two_rollouts_with_the_same_seeds_are_equal_and_their_infos_hold_no_nan(env_id):
    _assert_equal_rollouts(lambda: gym.make(env_id), _steps(env_id), env_id)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_two_vectorised_rollouts_with_the_same_seeds_are_equal(env_id, mode):
    def make():
        return gym.make_vec(
            env_id, num_envs=2, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode}
        )

    _assert_equal_rollouts(make, _steps(env_id), f"{env_id}, {mode}")
