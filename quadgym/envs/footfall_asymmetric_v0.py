"""``quadgym/FootfallAsymmetric-v0``: one action = one stride's footfall pattern of any gait."""

from __future__ import annotations

from quadgym.envs.footfall_v0 import FootfallEnv, footfall_extras
from quadgym.envs.gait_generator import ASYMMETRIC_ACTION, AsymmetricFootfallPattern

__all__ = ["ASYMMETRIC_EXTRAS", "FootfallAsymmetricEnv"]

#: What FootfallAsymmetricEnv appends to QuadrupedEnv's observation (:func:`footfall_extras`
#: of its 13-component action).
ASYMMETRIC_EXTRAS = footfall_extras(ASYMMETRIC_ACTION.size)


class FootfallAsymmetricEnv(FootfallEnv):
    """:class:`~quadgym.envs.footfall_v0.FootfallEnv` with footfall patterns of any gait.

    ## Description
    The footfall-pattern env of ``quadgym/Footfall-v0`` (same MuJoCo model, leg rules,
    force-profile generator and feedback, rewards, speed conditioning) whose action is an
    :class:`~quadgym.envs.gait_generator.AsymmetricFootfallPattern`: each limb's touchdown
    (left hind at t' = 0, the others by the Hind, Pair and Fore Lag of Table 1 and Fig 9,
    each free in [0, 1)), each limb's duty factor, and per pair a touchdown offset, a held
    height and a stance force shape between one hump (runs) and two (walks, Fig 3A, Fig 5),
    each limb carrying half its pair's share of body weight over the stride whatever the
    shape. So every gait the optimiser finds, symmetrical or not (gallops, bounds, Fig 6,
    Fig 9), is an action; the symmetrical patterns of ``quadgym/Footfall-v0`` are those with
    HL = FL = 0.5 and one-hump forces, and run to the same forces.

    ## Action space
    ``Box(-1, 1, (13,), float32)``, each component mapped linearly onto its range
    (:data:`~quadgym.envs.gait_generator.ASYMMETRIC_ACTION`,
    :meth:`AsymmetricFootfallPattern.from_action`). A lag runs once round the stride as its
    component runs from -1 to 1, from half a stride before its value at a = 0 to half a stride
    after it; a = 0 is ``quadgym/Footfall-v0``'s a = 0, a singlefoot walk (HL = FL = 0.5,
    PL = 0.25), with hump weights 0.5:

    | Num | Name        | Meaning                                  | Range       | a = 0 | Unit    |
    |-----|-------------|------------------------------------------|-------------|-------|---------|
    | 0   | hind_lag    | Hind Lag HL: RH touchdown after LH       | [0, 1)      | 0.5   | T       |
    | 1   | pair_lag    | Pair Lag PL: LF touchdown after LH       | [0, 1)      | 0.25  | T       |
    | 2   | fore_lag    | Fore Lag FL: RF touchdown after LF       | [0, 1)      | 0.5   | T       |
    | 3   | duty_LH     | LH stance duration / T                   | [0.25, 0.8] | 0.525 | 1       |
    | 4   | duty_RH     | RH stance duration / T                   | [0.25, 0.8] | 0.525 | 1       |
    | 5   | duty_LF     | LF stance duration / T                   | [0.25, 0.8] | 0.525 | 1       |
    | 6   | duty_RF     | RF stance duration / T                   | [0.25, 0.8] | 0.525 | 1       |
    | 7   | offset_hind | hind touchdown offset from neutral point | [-0.2, 0.2] | 0     | l_B     |
    | 8   | offset_fore | fore touchdown offset from neutral point | [-0.2, 0.2] | 0     | l_B     |
    | 9   | height_hind | hip height held in stance                | [0.6, 1]    | 0.8   | l'_Hmax |
    | 10  | height_fore | shoulder height held in stance           | [0.6, 1]    | 0.8   | l'_Fmax |
    | 11  | hump_hind   | hind force shape w: 0 one hump, 1 two    | [0, 1]      | 0.5   | 1       |
    | 12  | hump_fore   | fore force shape w: 0 one hump, 1 two    | [0, 1]      | 0.5   | 1       |

    NaN entries become 0 (the value at a = 0) and +-inf or out-of-range entries are
    clipped; any shape but (13,), (1, 13) and (13, 1) included, raises ``ValueError``. A
    pattern built from values (not from an action) outside these ranges raises
    ``ValueError`` naming the entry, its range and unit.

    ## Observation space
    ``Box(low, high, (47,), float64)``: QuadrupedEnv's 32-entry observation at the stride's
    start, then the blocks of :data:`ASYMMETRIC_EXTRAS` below, clipped to their bounds; the
    48th entry, the episode's target speed, only with ``speed_range``.
    ``observation_structure`` (block name -> size) names all blocks.

    | Num   | Name            | Observation                                   | Unit | Bound   |
    |-------|-----------------|-----------------------------------------------|------|---------|
    | 32-44 | previous_action | previous stride's action (0 before first)     | 1    | +-1     |
    | 45    | previous_speed  | its mean fore-aft speed / D' (1 before first) | 1    | [0, 3]  |
    | 46    | touchdown_trim  | the generator's touchdown trim                | l_B  | +-0.3   |
    | 47    | speed           | target speed U'_H (Eq 28; speed_range only)   | 1    | [0, 10] |

    ## Rewards, starting state, rendering, episode end, arguments
    As :class:`~quadgym.envs.footfall_v0.FootfallEnv`'s (its ``info`` keys: every value
    finite, the costs per distance absent where undefined; one step is one stride,
    ``dt_normalised`` 1 [T]); ``info["pattern"]`` holds the 13 entries above in their units,
    and the reset state starts a stride of ``reset_pattern``, the pattern of action 0 (the
    singlefoot walk above).

    ## Version history
    - v0: first version.
    """

    pattern_type = AsymmetricFootfallPattern
