"""``quadgym/FootfallMorphology-v0``: the footfall env of any gait, conditioned on the body.

Each reset draws a morphology (m'_F, l'_Hmax, l'_Fmax) and a target speed U'_H and rebuilds
the MuJoCo model for them, so one policy proposes footfall patterns for any dog in the ranges.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from quadgym.envs.footfall_asymmetric_v0 import FootfallAsymmetricEnv
from quadgym.envs.observation import ObservationBlock, ObservationStructure
from quadgym.morphology import PRESETS, Morphology

__all__ = ["MORPHOLOGY_EXTRAS", "STRIDE_RELATION", "FootfallMorphologyEnv"]

#: D'(U'_H) = 1.04 + 1.36 U'_H [l_B], the Belgian Malinois's stride relation (Table 2), the
#: one relation the study gives as a function of speed: every drawn body strides by it, times
#: the episode's stride scale (``stride_scale_range``, default 1).
STRIDE_RELATION = PRESETS["malinois"].stride

#: What FootfallMorphologyEnv appends to FootfallAsymmetricEnv's speed-conditioned observation:
#: the episode's body and stride length, bounded by what :class:`~quadgym.morphology.Morphology`
#: and :class:`~quadgym.morphology.Condition` allow.
MORPHOLOGY_EXTRAS = ObservationStructure(
    (
        ObservationBlock("fore_mass", 1, "fore mass fraction m'_F", "1", 1.0),
        ObservationBlock("hind_leg_length", 1, "hind leg length l'_Hmax", "l_B", 5.0),
        ObservationBlock("fore_leg_length", 1, "fore leg length l'_Fmax", "l_B", 5.0),
        ObservationBlock(
            "stride_length", 1, "stride length D' = s (1.04 + 1.36 U'_H)", "l_B", 20.0
        ),
    )
)

#: Each drawn quantity: its range argument, the Morphology field it sets ("speed": U'_H) and
#: the interval its range must lie in, as (low, high, low end open, high end open).
_RANGES = (
    ("fore_mass_range", "fore_mass", (0.0, 1.0, True, True)),
    ("hind_leg_range", "hind_leg_length", (0.05, 5.0, True, False)),
    ("fore_leg_range", "fore_leg_length", (0.05, 5.0, True, False)),
    ("speed_range", "speed", (0.0, 10.0, True, False)),
)
#: Arguments of QuadrupedEnv that the draws set.
_DRAWN = ("preset", "morphology", "speed", "stride_length")


class FootfallMorphologyEnv(FootfallAsymmetricEnv):
    """:class:`~quadgym.envs.footfall_asymmetric_v0.FootfallAsymmetricEnv` on a body drawn per
    episode.

    ## Description
    The footfall-pattern env of any gait of ``quadgym/FootfallAsymmetric-v0`` (same leg rules,
    force-profile generator, action, rewards), speed-conditioned as with its ``speed_range``,
    whose body changes between episodes too: each reset draws the fore mass fraction m'_F and
    the leg lengths l'_Hmax and l'_Fmax uniformly from their ranges, the target speed U'_H
    from ``speed_range``, sets the stride length by the Malinois's relation times a stride
    scale s, D' = s (1.04 + 1.36 U'_H) (:data:`STRIDE_RELATION`; Table 2; s = 1 unless
    ``stride_scale_range`` is given, e.g. to cover dogs that stride shorter: the Dalmatian's
    and the Labrador's measured D' are 0.77 times the relation's), and rebuilds the MuJoCo model
    and the QuadrupedEnv for that morphology and condition. The policy observes the body and
    the task, so one policy proposes footfall patterns for any dog in the ranges (the
    defaults hold the four Table 2 dogs' proportions). A step is bit for bit that of
    ``FootfallAsymmetricEnv(morphology=..., speed=U'_H, stride_length=D')`` at the drawn
    values, and so is a seeded reset's start state.

    ## Action space
    ``Box(-1, 1, (13,), float32)``: FootfallAsymmetricEnv's footfall pattern of any gait
    (per-limb touchdowns and duty factors, per-pair offsets, heights and force shapes).

    ## Observation space
    ``Box(low, high, (52,), float64)``: FootfallAsymmetricEnv's 48-entry speed-conditioned
    observation (QuadrupedEnv's 32 entries at the stride's start, then the blocks below to
    ``speed``), then the episode's body and stride length, clipped to their bounds. D' is
    also entry 27, QuadrupedEnv's ``target_x_velocity`` (one stride per T).
    ``observation_structure`` (block name -> size) names all blocks.

    | Num   | Name            | Observation                                   | Unit | Bound   |
    |-------|-----------------|-----------------------------------------------|------|---------|
    | 32-44 | previous_action | previous stride's action (0 before first)     | 1    | +-1     |
    | 45    | previous_speed  | its mean fore-aft speed / D' (1 before first) | 1    | [0, 3]  |
    | 46    | touchdown_trim  | the generator's touchdown trim                | l_B  | +-0.3   |
    | 47    | speed           | target speed U'_H (Eq 28; speed_range only)   | 1    | [0, 10] |
    | 48    | fore_mass       | fore mass fraction m'_F                       | 1    | [0, 1]  |
    | 49    | hind_leg_length | hind leg length l'_Hmax                       | l_B  | [0, 5]  |
    | 50    | fore_leg_length | fore leg length l'_Fmax                       | l_B  | [0, 5]  |
    | 51    | stride_length   | stride length D' = s (1.04 + 1.36 U'_H)       | l_B  | [0, 20] |

    ## Rewards
    As FootfallEnv's, per stride, in the drawn body's normalised units (J per D', distance
    per D'). ``info`` holds FootfallAsymmetricEnv's entries (every value finite; the costs per
    distance absent where undefined, as there) and, at reset and every step, ``morphology``
    (``fore_mass`` m'_F [1], ``hind_leg_length`` l'_Hmax and ``fore_leg_length`` l'_Fmax
    [l_B]: the drawn body) and ``condition`` (``speed`` U'_H [1], ``stride_length`` D'
    [l_B]).

    ## Starting state
    FootfallAsymmetricEnv's: the start of a stride of ``reset_pattern`` (action 0) with
    uniform noise of +-``reset_noise_scale`` on the six trunk states, on the drawn body. The
    noise is drawn before the body and the speed, so a reset with a given seed starts from
    the state FootfallAsymmetricEnv's reset with that seed starts from at the same body and
    speed. The model is rebuilt only when the drawn morphology or speed differs from the
    current one (ranges (a, a) pin a value; with all four pinned it is built once).

    ``reset(options=...)`` may set the episode's body and speed instead of drawing them:
    ``"morphology"``, a :class:`~quadgym.morphology.Morphology` whose m'_F, l'_Hmax and
    l'_Fmax lie in the ranges (its ``body_length`` is replaced by the env's), and
    ``"speed"`` (U'_H in ``speed_range``). Any other options are QuadrupedEnv's reset
    options (a start state, no noise).

    ## Rendering
    As FootfallEnv's (one frame per stride, ``render_fps`` = 1 / T of the current build),
    drawn with the current episode's model: a reset that rebuilds the model closes the
    renderer, and the next ``render()`` opens one for the new model.

    ## Episode end
    As FootfallEnv's: ``terminated`` on a fall; truncation after ``max_episode_steps``
    strides at registration (20).

    ## Arguments
    - ``fore_mass_range``: (low, high) of m'_F, in (0, 1); default (0.55, 0.70).
    - ``hind_leg_range``: (low, high) of l'_Hmax [l_B], in (0.05, 5]; default (0.80, 1.10).
    - ``fore_leg_range``: (low, high) of l'_Fmax [l_B], in (0.05, 5]; default (0.70, 1.05).
    - ``speed_range``: (low, high) of U'_H, in (0, 10]; default (0.3, 2.8).
    - ``stride_scale_range``: (low, high) of the stride scale s, in (0, 5]; default (1, 1),
      the relation itself. A pinned range draws nothing from the env's random generator.
    - ``body_length``: l_B [m] of every drawn body, in (0, 10]; default 1. It sets physical
      units only (MuJoCo's scale, T in seconds, ``render_fps``).

    Each range needs low <= high; (a, a) pins the value. ``cost_weight``, ``speed_weight``,
    ``healthy_reward``, ``gains``, ``render_mode`` and QuadrupedEnv's other keywords
    (``force_rate_coefficient``, ``substeps_per_stride``, ``max_force``, ``max_pitch``,
    ``min_swing``, ``reset_noise_scale``, ...) as in FootfallEnv; ``preset``,
    ``morphology``, ``speed`` and ``stride_length`` are drawn, not given.

    ## Version history
    - v0: first version.
    """

    def __init__(
        self,
        fore_mass_range: tuple[float, float] = (0.55, 0.70),
        hind_leg_range: tuple[float, float] = (0.80, 1.10),
        fore_leg_range: tuple[float, float] = (0.70, 1.05),
        speed_range: tuple[float, float] = (0.3, 2.8),
        stride_scale_range: tuple[float, float] = (1.0, 1.0),
        body_length: float = 1.0,
        **footfall_kwargs,
    ):
        for name in _DRAWN:
            if name in footfall_kwargs:
                raise ValueError(f"FootfallMorphologyEnv draws {name!r}; it does not take it")
        given = {
            "fore_mass_range": fore_mass_range,
            "hind_leg_range": hind_leg_range,
            "fore_leg_range": fore_leg_range,
            "speed_range": speed_range,
        }
        #: Field ("fore_mass", ..., "speed") -> its (low, high) range.
        self.ranges = {
            field: _check_range(argument, given[argument], *allowed)
            for argument, field, allowed in _RANGES
        }
        self.fore_mass_range = self.ranges["fore_mass"]
        self.hind_leg_range = self.ranges["hind_leg_length"]
        self.fore_leg_range = self.ranges["fore_leg_length"]
        self.stride_scale_range = _check_range(
            "stride_scale_range", stride_scale_range, 0.0, 5.0, True, False
        )
        self._stride_scale = self.stride_scale_range[0]
        # the middle of the ranges until the first reset draws a body
        self._body = Morphology(
            *(sum(self.ranges[f]) / 2 for f in ("fore_mass", "hind_leg_length", "fore_leg_length")),
            body_length=body_length,
        )
        super().__init__(preset="malinois", speed_range=self.ranges["speed"], **footfall_kwargs)
        base = self.observation_space
        low, high = MORPHOLOGY_EXTRAS.bounds()
        self._morphology_low, self._morphology_high = low, high
        self.observation_structure = {**self.observation_structure, **MORPHOLOGY_EXTRAS.sizes()}
        self.observation_space = spaces.Box(
            np.concatenate([base.low, low]), np.concatenate([base.high, high]), dtype=np.float64
        )

    def _build(self, speed: float | None) -> None:
        """(Re)build the QuadrupedEnv at the current body and target speed ``speed``."""
        stride = self._stride_scale * STRIDE_RELATION(speed)
        self._base_kwargs.update(morphology=self._body, stride_length=stride)
        super()._build(speed)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        gym.Env.reset(self, seed=seed)
        options = dict(options or {})
        body, speed = options.pop("morphology", None), options.pop("speed", None)
        noise = None
        if not options:  # the start noise first: FootfallAsymmetricEnv draws it first too
            s = self.base.reset_noise_scale
            noise = self.np_random.uniform(-s, s, size=6)
        drawn = self._draw()
        if body is not None:
            drawn.update(self._given_body(body))
        if speed is not None:
            low, high = self.ranges["speed"]
            if not low <= speed <= high:
                raise ValueError(f"options['speed'] must be in speed_range [{low}, {high}]")
            drawn["speed"] = float(speed)
        body = Morphology(
            drawn["fore_mass"],
            drawn["hind_leg_length"],
            drawn["fore_leg_length"],
            self._body.body_length,
        )
        low, high = self.stride_scale_range
        scale = float(self.np_random.uniform(low, high)) if high > low else low
        if (
            body != self.morphology
            or drawn["speed"] != self.condition.speed
            or scale != self._stride_scale
        ):
            self._body, self._stride_scale = body, scale
            self._build(drawn["speed"])
        if noise is not None:
            options = self.generator.start_state(self.reset_pattern, noise)
        obs, info = self.base.reset(seed=seed, options=options)
        self.generator.reset()
        self._previous, self._speed, self._first = np.zeros(len(self._fields)), 1.0, True
        return self._get_obs(obs), {**info, **self._task_info()}

    def _draw(self) -> dict[str, float]:
        """One uniform draw of each quantity in its range (a pinned range gives its value)."""
        fields = [field for _, field, _ in _RANGES]
        low = np.array([self.ranges[f][0] for f in fields])
        high = np.array([self.ranges[f][1] for f in fields])
        values = np.where(high > low, self.np_random.uniform(low, high), low)
        return dict(zip(fields, (float(v) for v in values), strict=True))

    def _given_body(self, body) -> dict[str, float]:
        """``options["morphology"]``'s drawn fields, checked against the ranges."""
        if not isinstance(body, Morphology):
            raise ValueError(f"options['morphology'] must be a Morphology, got {body!r}")
        values = {}
        for argument, field, _ in _RANGES[:3]:
            low, high = self.ranges[field]
            value = getattr(body, field)
            if not low <= value <= high:
                raise ValueError(
                    f"options['morphology'].{field} must be in {argument} [{low}, {high}], "
                    f"got {value!r}"
                )
            values[field] = float(value)
        return values

    def _task_info(self) -> dict:
        m, c = self.morphology, self.condition
        return {
            "morphology": {
                "fore_mass": m.fore_mass,
                "hind_leg_length": m.hind_leg_length,
                "fore_leg_length": m.fore_leg_length,
            },
            "condition": {"speed": c.speed, "stride_length": c.stride_length},
        }

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        return obs, reward, terminated, truncated, {**info, **self._task_info()}

    def _get_obs(self, base_obs: np.ndarray) -> np.ndarray:
        m = self.morphology
        body = np.array(
            [m.fore_mass, m.hind_leg_length, m.fore_leg_length, self.condition.stride_length]
        )
        body = np.clip(body, self._morphology_low, self._morphology_high)
        return np.concatenate([super()._get_obs(base_obs), body])


def _check_range(name: str, value, low: float, high: float, open_low: bool, open_high: bool):
    """``value`` as a (a, b) pair of floats with a <= b, both in the interval (low, high),
    whose ends are open or closed as asked; else ``ValueError`` naming ``name``."""
    lower = "<" if open_low else "<="
    upper = "<" if open_high else "<="
    allowed = f"{low:g} {lower} low <= high {upper} {high:g}"
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a (low, high) pair, {allowed}; got {value!r}") from None
    inside = all(
        math.isfinite(v)
        and (v > low if open_low else v >= low)
        and (v < high if open_high else v <= high)
        for v in (a, b)
    )
    if not (inside and a <= b):
        raise ValueError(f"{name} must satisfy {allowed}, got {value!r}")
    return a, b
