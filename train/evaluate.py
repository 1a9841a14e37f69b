"""What a policy does in the env: its rollout, cost of transport, speed and gait class."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import gymnasium as gym
import numpy as np

from quadgym.gait import analyse_gait
from quadgym.trajectory import LIMBS, Trajectory

__all__ = [
    "PolicyRollout",
    "env_at",
    "rollout",
    "speed_figure",
    "speed_table",
    "trained_speed_range",
]


@dataclass(frozen=True)
class PolicyRollout:
    """One deterministic episode of a policy.

    Attributes:
        steps: env steps taken; terminated: whether the trunk fell (or left its bounds).
        strides: strides completed.
        cost_of_transport: mean ``stride_cost_of_transport`` over the completed strides after
            the first (the first starts from the standing reset state); NaN if there are none
            or one of them did not advance (and so has no cost per distance).
        speed_ratio: mean fore-aft speed over those strides / the target D' [1].
        gait: class of the last completed stride by :func:`quadgym.gait.analyse_gait`, or
            ``"none"`` if no stride completed.
        duty_factors, lags: of that stride (LH, RH, LF, RF; HL, PL, FL), NaN if none.
        episode_return: the env rewards summed over the episode.
        speed_error: the largest |stride distance / D' - 1| over the completed strides after
            the first [1]; NaN if there are none.
    """

    steps: int
    terminated: bool
    strides: int
    cost_of_transport: float
    speed_ratio: float
    gait: str
    duty_factors: tuple
    lags: tuple
    episode_return: float = math.nan
    speed_error: float = math.nan

    def as_dict(self) -> dict:
        return asdict(self)

    def gait_columns(self) -> dict:
        """The last stride's readout as table columns (docs/names.md): gait,
        duty_factor_<limb> for LH, RH, LF, RF, hind_lag, pair_lag, fore_lag."""
        return {
            "gait": self.gait,
            **{f"duty_factor_{k}": v for k, v in zip(LIMBS, self.duty_factors, strict=True)},
            **dict(zip(("hind_lag", "pair_lag", "fore_lag"), self.lags, strict=True)),
        }


def env_at(env_id: str, env_kwargs: dict, morphology, condition) -> gym.Env:
    """The env ``env_id`` (made with a policy's training ``env_kwargs``) at one condition.

    A speed-conditioned env (``speed_range`` in ``env_kwargs``) is pinned to the condition's
    speed by a one-point range, so the policy sees the observation it was trained on. An env
    that draws the body per episode (``quadgym/FootfallMorphology-v0``) has every range pinned
    to the condition's morphology and speed, and its body length set to the morphology's. The
    env's c'_1 is the condition's, so its cost of transport is the optimiser's J_tot there.

    Raises:
        ValueError: if the condition's speed lies outside a speed-conditioned policy's range;
            for an env that draws the body, if a body value or the speed lies outside the
            policy's trained range, or the condition's stride length is not the env's
            D'(U'_H) (:data:`~quadgym.envs.footfall_morphology_v0.STRIDE_RELATION`) times a
            stride scale in the policy's trained ``stride_scale_range``.
    """
    if _draws_body(env_id):
        return _drawn_body_env_at(env_id, env_kwargs, morphology, condition)
    kwargs = {
        **env_kwargs,
        "morphology": morphology,
        "stride_length": condition.stride_length,
        "force_rate_coefficient": condition.force_rate_coefficient(morphology),
    }
    u = condition.speed
    if env_kwargs.get("speed_range") is None:
        kwargs["speed"] = u
    else:
        low, high = env_kwargs["speed_range"]
        if not low <= u <= high:
            raise ValueError(
                f"speed U'_H = {u} is outside the policy's trained speed_range [{low}, {high}]"
            )
        kwargs["speed_range"] = (u, u)
    return gym.make(env_id, **kwargs)


def trained_speed_range(env_id: str, env_kwargs: dict) -> tuple[float, float] | None:
    """The (low, high) U'_H range a policy of ``env_id`` with ``env_kwargs`` was trained over,
    or None for an env at one speed."""
    if _draws_body(env_id):
        return _drawn_range(env_kwargs, "speed_range")
    speeds = env_kwargs.get("speed_range")
    return None if speeds is None else tuple(speeds)


def _draws_body(env_id: str) -> bool:
    """Whether ``env_id`` draws its body per episode (a FootfallMorphologyEnv)."""
    from gymnasium.envs.registration import load_env_creator

    from quadgym.envs.footfall_morphology_v0 import FootfallMorphologyEnv

    creator = gym.spec(env_id).entry_point
    creator = load_env_creator(creator) if isinstance(creator, str) else creator
    return isinstance(creator, type) and issubclass(creator, FootfallMorphologyEnv)


def _drawn_range(env_kwargs: dict, name: str) -> tuple[float, float]:
    """The range ``name`` of an env that draws the body: ``env_kwargs``'s, else its default."""
    import inspect

    from quadgym.envs.footfall_morphology_v0 import FootfallMorphologyEnv

    value = (
        env_kwargs.get(name) or inspect.signature(FootfallMorphologyEnv).parameters[name].default
    )
    return tuple(value)


def _drawn_body_env_at(env_id: str, env_kwargs: dict, morphology, condition) -> gym.Env:
    """:func:`env_at` for an env that draws the body: every range pinned (a, a)."""
    from quadgym.envs.footfall_morphology_v0 import STRIDE_RELATION

    u = condition.speed
    scale = condition.stride_length / STRIDE_RELATION(u)
    low, high = _drawn_range(env_kwargs, "stride_scale_range")
    if not low - 1e-9 <= scale <= high + 1e-9:
        raise ValueError(
            f"stride_length D' = {condition.stride_length} is {scale:.4g} times {env_id}'s "
            f"relation D'(U'_H) = {STRIDE_RELATION.intercept} + {STRIDE_RELATION.slope} U'_H = "
            f"{STRIDE_RELATION(u):.4g} at U'_H = {u}, outside the policy's trained "
            f"stride_scale_range [{low}, {high}]"
        )
    kwargs = {
        **env_kwargs,
        "stride_scale_range": (scale, scale),
        "body_length": morphology.body_length,
        "force_rate_coefficient": condition.force_rate_coefficient(morphology),
    }
    for name, label, value in (
        ("fore_mass_range", "fore_mass m'_F", morphology.fore_mass),
        ("hind_leg_range", "hind_leg_length l'_Hmax", morphology.hind_leg_length),
        ("fore_leg_range", "fore_leg_length l'_Fmax", morphology.fore_leg_length),
        ("speed_range", "speed U'_H", u),
    ):
        low, high = _drawn_range(env_kwargs, name)
        if not low <= value <= high:
            raise ValueError(
                f"{label} = {value} is outside the policy's trained {name} [{low}, {high}]"
            )
        kwargs[name] = (value, value)
    return gym.make(env_id, **kwargs)


def rollout(
    policy,
    env: gym.Env,
    seed: int,
    max_steps: int | None = None,
    normalize=None,
    deterministic: bool = True,
) -> tuple[PolicyRollout, Trajectory]:
    """Run ``policy`` for one episode of ``env`` from ``env.reset(seed)``.

    Args:
        policy: anything with ``predict(obs, deterministic=...)`` (an SB3 model).
        env: a (wrapped) quadgym env with a time limit; its unwrapped env records the
            trajectory.
        seed: reset seed; also seeds the policy's action noise when not ``deterministic``
            (``policy.set_random_seed``, so the rollout is reproducible).
        max_steps: stop after this many steps (default: until the episode ends).
        normalize: a ``VecNormalize`` whose observation statistics the policy was trained with.
        deterministic: take the policy's mean actions, else sample its action distribution
            (the exploration noise it was trained with).

    Returns:
        The rollout's summary and its trajectory.
    """
    obs, _ = env.reset(seed=seed)
    if not deterministic:
        policy.set_random_seed(seed)
    strides, steps, terminated, total = [], 0, False, 0.0
    while max_steps is None or steps < max_steps:
        x = normalize.normalize_obs(obs[None])[0] if normalize is not None else obs
        action, _ = policy.predict(x, deterministic=deterministic)
        obs, reward, terminated, truncated, info = env.step(action)
        steps += 1
        total += float(reward)
        if "stride_distance" in info:  # a completed stride
            strides.append(info)
        if terminated or truncated:
            break
    trajectory = env.unwrapped.trajectory()
    steady = strides[1:]
    d = env.unwrapped.condition.stride_length
    if steady:
        # NaN if a stride did not advance (its info has no cost per distance)
        cot = float(np.mean([s.get("stride_cost_of_transport", math.nan) for s in steady]))
        ratios = np.array([s["stride_distance"] for s in steady]) / d
        speed, error = float(np.mean(ratios)), float(np.max(np.abs(ratios - 1.0)))
    else:
        cot = speed = error = math.nan
    gait, duty, lags = "none", (math.nan,) * 4, (math.nan,) * 3
    if strides:
        k = len(strides)
        summary = analyse_gait(trajectory.window(k - 1, k))
        gait = summary.gait
        duty = tuple(float(v) for v in summary.duty_factor.values())
        lags = (summary.hind_lag, summary.pair_lag, summary.fore_lag)
    result = PolicyRollout(
        steps, bool(terminated), len(strides), cot, speed, gait, duty, lags, total, error
    )
    return result, trajectory


def speed_table(
    policy, normalize, config, morphology, conditions: list, seeds: int = 2
) -> list[dict]:
    """The policy's mean-action episodes at each condition, one row per (condition, seed).

    Args:
        policy, normalize, config: as :func:`quadgym.train.ppo.load_policy` returns them.
        morphology: the body the episodes run with.
        conditions: :class:`quadgym.morphology.Condition` objects (e.g. a preset's speeds).
        seeds: reset seeds 0 .. seeds - 1 per condition.

    Returns:
        Rows of speed (U'_H), stride_length (D'), seed, strides completed, whether it fell,
        cost_of_transport and speed_ratio (over the strides after the first), and the last
        stride's :meth:`PolicyRollout.gait_columns`.
    """
    rows = []
    for condition in conditions:
        env = env_at(config.env_id, config.env_kwargs, morphology, condition)
        for seed in range(seeds):
            r, _ = rollout(policy, env, seed, normalize=normalize)
            rows.append(
                {
                    "speed": condition.speed,
                    "stride_length": condition.stride_length,
                    "seed": seed,
                    "strides": r.strides,
                    "fell": r.terminated,
                    "cost_of_transport": r.cost_of_transport,
                    "speed_ratio": r.speed_ratio,
                    **r.gait_columns(),
                }
            )
        env.close()
    return rows


def speed_figure(rows: list[dict]):
    """:func:`speed_table`'s rows against U'_H: cost of transport in simulation, mean duty
    factor and Pair Lag of the last stride, one marker per episode, by gait class."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 3.8), layout="constrained")
    axes = fig.subplots(1, 3, sharex=True)
    gaits = sorted({r["gait"] for r in rows})
    markers = dict(zip(gaits, "osD^v<>p*hX", strict=False))
    for gait in gaits:
        mine = [r for r in rows if r["gait"] == gait]
        u = [r["speed"] for r in mine]
        duty = [np.mean([r[f"duty_factor_{k}"] for k in LIMBS]) for r in mine]
        for ax, values in zip(
            axes,
            ([r["cost_of_transport"] for r in mine], duty, [r["pair_lag"] for r in mine]),
            strict=True,
        ):
            ax.scatter(u, values, marker=markers[gait], label=gait, alpha=0.8)
    for ax, label in zip(
        axes, ("CoT in simulation", "mean duty factor", "Pair Lag [T]"), strict=True
    ):
        ax.set(xlabel="U'_H", ylabel=label)
    axes[2].set_ylim(0, 1)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncols=4)
    return fig
