"""The footfall envs' compiled stride against the per-step path it replaces, to the bit: the
same observations, rewards, infos, histories and generator state for the same seeds and
actions, falls, drawn bodies, NaN and infinite commands and runs across stride ends included
(quadgym.envs._force_profile, _leg_rules.LegRules.run, ForceProfileGenerator.run)."""

import numpy as np
import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("mujoco")

from quadgym.envs.footfall_asymmetric_v0 import FootfallAsymmetricEnv  # noqa: E402
from quadgym.envs.footfall_morphology_v0 import FootfallMorphologyEnv  # noqa: E402
from quadgym.envs.footfall_v0 import FootfallEnv  # noqa: E402
from quadgym.envs.gait_generator import FootfallPattern, ForceProfileGenerator  # noqa: E402
from quadgym.envs.quadruped_v0 import QuadrupedEnv  # noqa: E402

#: How a stride runs in each rollout: compiled, step by step, or alternating between the two.
MODES = {
    "compiled": lambda stride: True,
    "per-step": lambda stride: False,
    "alternating": lambda stride: stride % 2 == 0,
}
#: The generator's state that a stride changes.
GENERATOR_STATE = ("_start", "_duty", "_hump", "_next", "_amplitude", "_soonest", "trim")


def assert_same(a, b):
    """``a`` and ``b`` are equal to the bit, and of the same types, all the way down."""
    assert type(a) is type(b)
    if isinstance(a, dict):
        assert list(a) == list(b)
        for key in a:
            assert_same(a[key], b[key])
    elif isinstance(a, tuple | list):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            assert_same(x, y)
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype
        np.testing.assert_array_equal(a, b, strict=True)
    else:
        assert a == b or (a != a and b != b), (a, b)  # NaN equals NaN here


def _rollout(make, mode, strides, seed, scale=0.7):
    """Each step's (obs, reward, terminated, truncated, info) and, at each episode end, the
    trajectory's arrays and the generator's state; random actions of at most ``scale``."""
    env = make()
    compiled = MODES[mode]
    rng = np.random.default_rng(seed)
    out = [env.reset(seed=seed)]
    for stride in range(strides):
        env.compiled_stride = compiled(stride)
        result = env.step(scale * rng.uniform(-1.0, 1.0, env.action_space.shape))
        out.append(result)
        if result[2] or stride == strides - 1:
            t = env.trajectory()
            out.append((t.time, t.trunk, t.force, t.foot))
            out.append(tuple(getattr(env.generator, name) for name in GENERATOR_STATE))
            out.append(env.reset())
    return out


@pytest.mark.parametrize(
    "make",
    [
        lambda: FootfallEnv(preset="labrador"),
        lambda: FootfallEnv(preset="dalmatian"),
        lambda: FootfallEnv(preset="labrador", speed_range=(1.0, 2.0)),
        lambda: FootfallAsymmetricEnv(preset="dalmatian"),
        lambda: FootfallMorphologyEnv(),
    ],
    ids=["labrador", "dalmatian", "speed-range", "asymmetric", "morphology"],
)
def test_the_compiled_stride_is_the_per_step_path_to_the_bit(make):
    reference = _rollout(make, "per-step", 24, seed=3)
    falls = sum(1 for item in reference if len(item) == 5 and item[2])
    assert falls >= 1  # the random patterns include strides that end in a fall
    for mode in ("compiled", "alternating"):
        assert_same(_rollout(make, mode, 24, seed=3), reference)


def test_the_benchmarks_walks_and_trots_run_to_the_bit():
    """benchmarks/bench_footfall.py's strides: action 0 (a singlefoot walk) and a trot."""
    for preset in ("labrador", "dalmatian"):
        for action in (np.zeros(7), np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0])):
            rollouts = []
            for compiled in (True, False):
                env = FootfallEnv(preset=preset)
                env.compiled_stride = compiled
                env.reset(seed=0)
                rollouts.append([env.step(action) for _ in range(12)])
                rollouts[-1].append(env.trajectory().force)
            assert_same(*rollouts)


def test_nan_and_infinite_commands_are_sanitised_as_step_does():
    """Infinite gains make the commands inf and NaN (inf * 0 in swing), which the compiled
    stride sanitises as QuadrupedEnv.step does: NaN to the neutral action, the rest clipped."""
    gains = {"height": np.inf, "speed": np.inf, "placement": np.inf}
    with np.errstate(invalid="ignore"):
        rollouts = [
            _rollout(lambda: FootfallEnv(preset="labrador", gains=gains), mode, 6, seed=1)
            for mode in ("per-step", "compiled")
        ]
    assert_same(*rollouts)


def test_a_run_across_stride_ends_closes_each_stride_as_step_does():
    """One run of 150 steps from one plan: the strides that end within it close as step closes
    them (the per-stride figures, the next stride's start), up to the fall."""
    results, books = [], []
    for compiled in (True, False):
        env = QuadrupedEnv(preset="labrador")
        generator = ForceProfileGenerator(env)
        pattern = FootfallPattern(duty_hind=0.8, duty_fore=0.8)
        env.reset(seed=0, options=generator.start_state(pattern, np.zeros(6)))
        generator.plan(pattern, 0.0)
        obs, cost, terminated, info = generator.run(150, compiled)
        results.append((obs, cost, terminated, info["x_position"], info["time"]))
        books.append({k: v for k, v in vars(env).items() if k.startswith("_stride")})
        books[-1]["history"] = env.trajectory().trunk
    assert_same(*results)
    assert_same(*books)
    assert books[0]["_stride_index"] >= 1  # a stride closed within the run


def test_a_run_needs_a_plan_and_a_step():
    env = QuadrupedEnv()
    generator = ForceProfileGenerator(env)
    with pytest.raises(RuntimeError, match="plan a stride"):
        generator.run(50)
    generator.plan(FootfallPattern(), 0.0)
    with pytest.raises(ValueError, match="steps must be >= 1, got 0"):
        generator.run(0)
