"""Footfall patterns and the force-profile generator that executes them in a QuadrupedEnv.

A :class:`FootfallPattern` is one stride of a symmetrical gait in the optimiser's convention
(left hind touches down at t' = 0; the right limbs repeat the left ones half a stride later):
duty factors, the left fore's touchdown phase, touchdown offsets and stance heights. An
:class:`AsymmetricFootfallPattern` is any stride: each limb's touchdown phase (through the
Hind, Pair and Fore Lag of Table 1 and Fig 9), each limb's duty factor, and a stance force
shape per pair between one hump (runs) and two (walks, Fig 3A, Fig 5); its entries, units and
ranges are data (:data:`ASYMMETRIC_ACTION`). A symmetrical pattern is the asymmetric one with
HL = FL = 0.5 and one-hump forces (:meth:`AsymmetricFootfallPattern.from_symmetric`), and the
generator runs it so, with the same forces to the last bit.
:class:`ForceProfileGenerator` turns a pattern into the per-step force commands and touchdown
offsets of :class:`~quadgym.envs.quadruped_v0.QuadrupedEnv`, with feedback that keeps the trunk
periodic: :meth:`ForceProfileGenerator.command` gives one env step's in NumPy, and
:meth:`ForceProfileGenerator.run` runs a stride's env steps in one call of compiled code
(:mod:`quadgym.envs._force_profile`, the same arithmetic; the footfall envs' path) or step by
step through ``command``, to the same result bit for bit. :func:`feedforward_stride` builds
the stride a pattern describes without the env (its footfalls and the generator's feedforward
forces, the trunk level at D'). All quantities are in the paper's normalised units: lengths
[l_B], time [T], forces [m g].

The generator, per limb i in scheduled stance (touchdown at t_i, duty factor beta_i,
tau = (t' - t_i) / beta_i in [0, 1)), commands at each env step's end

    F'_i = max(0, A_i (1 + k_y (h_i l'_max - y'_i) / l'_max - k_v y'dot_i / l'_max) s_i(tau)
               + k_x s_i(tau) c_i (D' - x'dot) / D'),

    s_i(tau) = (1 - w_i) sin(pi tau) + w_i 3 sin(pi tau) cos^2(pi tau)    (:func:`stance_shape`)

with y'_i, y'dot_i the height and vertical velocity of the limb's shoulder/hip,
c_i = (x'_attach - x'_foot) / l'_max the leg's fore-aft lean, and A_i = pi m'_pair / (4 beta_i)
the amplitude at which the pair's two stances carry the pair's share m'_pair of body weight
over a stride (the vertical impulse m'_pair [m g T], leg lean neglected). The hump weight w_i
in [0, 1] blends the sin hump (w = 0, the symmetrical pattern's) with a two-hump profile that
is zero at mid-stance (w = 1; peaks 1.15 at tau = 0.20 and 0.80); both have the mean 2 / pi
over the stance, so every w keeps the limb's vertical impulse m'_pair / 2, and s_i dips at
mid-stance (two humps) for w > 1/7 (the optima's walking GRF, Fig 3A and Fig 5). The first
term holds the shoulder or hip at h_i l'_max: for the two-point-mass trunk, the hip's
vertical acceleration depends on the hind legs' vertical forces only (and the shoulder's on
the fore legs'), so each pair regulates its own end. The second pushes with legs behind the
shoulder/hip (c > 0) and brakes with legs ahead of it when the trunk is too slow, and the
reverse when it is too fast. A swing foot touches down at

    x'_foot - x'_attach = x'dot beta_i / 2 + offset_i + trim + k_p (x'dot - D'),

the neutral point (the stance centred below the shoulder/hip) plus the pattern's offset, a
per-stride integral ``trim`` of the speed error and a Raibert-style speed correction. After
each stride of mean speed s D', trim -= k_s (1 - s) (clipped to +-``TRIM_MAX``): feet land
further back, so the legs push more, after a stride that was too slow. The env's leg rules
then apply (Eq 7, reach, ``min_swing``). The gains (:class:`GeneratorGains`) keep the
scripted walk and trot of ``tests/test_footfall.py`` (Dalmatian and Labrador presets) running
for 30 strides and more. For that trot the trim brings the mean stride speed to D' whatever
the pattern's offsets, which set the speed without it (docs: benchmarks, "Design choices and
the figures behind them"); it changes once per stride, since a continuous integral of the
speed error destabilises the trots.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from quadgym.envs._force_profile import StanceController
from quadgym.envs.action_layout import ActionEntry, ActionLayout
from quadgym.envs.legs import action_array, limb_constants
from quadgym.morphology import Condition, Morphology
from quadgym.trajectory import HIND, Trajectory

__all__ = [
    "ASYMMETRIC_ACTION",
    "AsymmetricFootfallPattern",
    "FootfallPattern",
    "ForceProfileGenerator",
    "GeneratorGains",
    "feedforward_stride",
    "level_trunk",
    "stance_amplitude",
    "stance_shape",
]


def _range(name: str, value: float, low: float, high: float) -> None:
    if not low <= value <= high:
        raise ValueError(f"{name} must be in [{low}, {high}], got {value}")


class _PairedValues:
    """What both pattern types share: the attributes as an array, and per-pair attributes
    (``<name>_hind``, ``<name>_fore``) as per-limb arrays in LH, RH, LF, RF order."""

    def as_array(self) -> np.ndarray:
        """The attributes in order, as floats."""
        return np.array([getattr(self, f.name) for f in fields(self)], dtype=np.float64)

    def _per_limb(self, name: str) -> np.ndarray:
        return np.array([getattr(self, f"{name}_hind")] * 2 + [getattr(self, f"{name}_fore")] * 2)

    def offsets(self) -> np.ndarray:
        """(4,) touchdown offsets [l_B]."""
        return self._per_limb("offset")

    def heights(self) -> np.ndarray:
        """(4,) held heights / l'_max."""
        return self._per_limb("height")


@dataclass(frozen=True)
class FootfallPattern(_PairedValues):
    """One stride of a symmetrical gait (the right limbs follow the left ones by T/2).

    Attributes:
        duty_hind, duty_fore: stance duration / T of each hind and fore limb, in
            [``DUTY_MIN``, ``DUTY_MAX``].
        fore_phase: touchdown of the left fore after the left hind [T], in [0, 0.5]: about
            0.25 a singlefoot walk, 0.5 a trot, 0 a pace. In the planar model the left and
            right limbs of a pair act at the same shoulder/hip, so a phase and the phase + 0.5
            (the fore limbs relabelled) are the same gait: trot and pace coincide, and
            [0, 0.5] covers every symmetrical gait once.
        offset_hind, offset_fore: touchdown offset from the neutral point [l_B], in
            +-``OFFSET_MAX``.
        height_hind, height_fore: hip and shoulder height held in stance / l'_max, in
            [``HEIGHT_MIN``, 1].
    """

    duty_hind: float = 0.6
    duty_fore: float = 0.6
    fore_phase: float = 0.25
    offset_hind: float = 0.0
    offset_fore: float = 0.0
    height_hind: float = 0.85
    height_fore: float = 0.85

    DUTY_MIN = 0.25
    DUTY_MAX = 0.8
    OFFSET_MAX = 0.2
    HEIGHT_MIN = 0.6

    def __post_init__(self):
        for name in ("duty_hind", "duty_fore"):
            _range(name, getattr(self, name), self.DUTY_MIN, self.DUTY_MAX)
        _range("fore_phase", self.fore_phase, 0.0, 0.5)
        for name in ("offset_hind", "offset_fore"):
            _range(name, getattr(self, name), -self.OFFSET_MAX, self.OFFSET_MAX)
        for name in ("height_hind", "height_fore"):
            _range(name, getattr(self, name), self.HEIGHT_MIN, 1.0)

    @classmethod
    def from_action(cls, action) -> FootfallPattern:
        """The pattern of an action in [-1, 1]^7, each entry mapped linearly onto its range
        in the order of the attributes: a = 0 is the middle of each range (a singlefoot walk
        with ``fore_phase`` 0.25), a = +-1 its ends; a shape other than (7,) raises
        ``ValueError``."""
        a = np.clip(action_array(action, len(fields(cls))), -1.0, 1.0)
        mid_duty, half_duty = (cls.DUTY_MAX + cls.DUTY_MIN) / 2, (cls.DUTY_MAX - cls.DUTY_MIN) / 2
        mid_height, half_height = (1.0 + cls.HEIGHT_MIN) / 2, (1.0 - cls.HEIGHT_MIN) / 2
        return cls(
            duty_hind=mid_duty + half_duty * a[0],
            duty_fore=mid_duty + half_duty * a[1],
            fore_phase=(a[2] + 1.0) / 4.0,
            offset_hind=cls.OFFSET_MAX * a[3],
            offset_fore=cls.OFFSET_MAX * a[4],
            height_hind=mid_height + half_height * a[5],
            height_fore=mid_height + half_height * a[6],
        )

    def touchdown_phases(self) -> np.ndarray:
        """(4,) touchdown phases of LH, RH, LF, RF in [0, 1) [T]."""
        f = self.fore_phase
        return np.array([0.0, 0.5, f, (f + 0.5) % 1.0])

    def duty_factors(self) -> np.ndarray:
        """(4,) duty factors of LH, RH, LF, RF."""
        return np.array([self.duty_hind] * 2 + [self.duty_fore] * 2)


def _pair_entries(name: str, meaning: str, unit: str, low: float, high: float):
    """The hind and fore entries of a per-pair quantity; ``meaning`` and ``unit`` name the
    pair as ``{0}`` (hind, fore), ``{1}`` (hip, shoulder) and ``{2}`` (H, F)."""
    return tuple(
        ActionEntry(f"{name}_{pair}", meaning.format(*where), unit.format(*where), low, high)
        for pair, where in (("hind", ("hind", "hip", "H")), ("fore", ("fore", "shoulder", "F")))
    )


_P = FootfallPattern  # the symmetrical pattern's ranges, shared
#: The entries of an :class:`AsymmetricFootfallPattern`, in action order (the action of
#: ``quadgym/FootfallAsymmetric-v0``, each component mapped linearly from [-1, 1]).
ASYMMETRIC_ACTION = ActionLayout(
    (
        ActionEntry("hind_lag", "Hind Lag HL: RH touchdown after LH", "T", 0.0, 1.0, True),
        ActionEntry("pair_lag", "Pair Lag PL: LF touchdown after LH", "T", 0.0, 1.0, True, 0.25),
        ActionEntry("fore_lag", "Fore Lag FL: RF touchdown after LF", "T", 0.0, 1.0, True),
        *(
            ActionEntry(
                f"duty_{limb}", f"{limb} stance duration / T", "1", _P.DUTY_MIN, _P.DUTY_MAX
            )
            for limb in ("LH", "RH", "LF", "RF")
        ),
        *_pair_entries(
            "offset",
            "{0} touchdown offset from neutral point",
            "l_B",
            -_P.OFFSET_MAX,
            _P.OFFSET_MAX,
        ),
        *_pair_entries("height", "{1} height held in stance", "l'_{2}max", _P.HEIGHT_MIN, 1.0),
        *_pair_entries("hump", "{0} force shape w: 0 one hump, 1 two", "1", 0.0, 1.0),
    )
)


@dataclass(frozen=True)
class AsymmetricFootfallPattern(_PairedValues):
    """One stride of any gait: per-limb touchdown phases and duty factors, per-pair offsets,
    heights and force shapes (module docstring). Each attribute is an entry of
    :data:`ASYMMETRIC_ACTION`, which holds its range; a value outside it raises ``ValueError``
    naming the attribute, its range and unit. The defaults are :class:`FootfallPattern`'s.

    Attributes:
        hind_lag: HL, RH touchdown after LH [T], in [0, 1) (Table 1, Fig 9).
        pair_lag: PL, LF touchdown after LH [T], in [0, 1).
        fore_lag: FL, RF touchdown after LF [T], in [0, 1). HL = FL = 0.5 is a symmetrical
            gait (PL 0.25 a singlefoot walk, 0.5 a trot, 0 a pace); HL = FL = 0 a bound or
            pronk; HL and FL near 0 or 1 a gallop.
        duty_LH, duty_RH, duty_LF, duty_RF: stance duration / T of each limb, in
            [``FootfallPattern.DUTY_MIN``, ``FootfallPattern.DUTY_MAX``].
        offset_hind, offset_fore: touchdown offset from the neutral point [l_B], in
            +-``FootfallPattern.OFFSET_MAX``.
        height_hind, height_fore: hip and shoulder height held in stance / l'_max, in
            [``FootfallPattern.HEIGHT_MIN``, 1].
        hump_hind, hump_fore: hump weight w of the pair's stance forces, in [0, 1]: 0 the sin
            hump of runs, above 1/7 two humps, as in walks (:func:`stance_shape`).
    """

    hind_lag: float = 0.5
    pair_lag: float = 0.25
    fore_lag: float = 0.5
    duty_LH: float = 0.6
    duty_RH: float = 0.6
    duty_LF: float = 0.6
    duty_RF: float = 0.6
    offset_hind: float = 0.0
    offset_fore: float = 0.0
    height_hind: float = 0.85
    height_fore: float = 0.85
    hump_hind: float = 0.0
    hump_fore: float = 0.0

    def __post_init__(self):
        ASYMMETRIC_ACTION.check(self.__dict__)

    @classmethod
    def from_action(cls, action) -> AsymmetricFootfallPattern:
        """The pattern of an action in [-1, 1]^13 (:meth:`ActionLayout.values` of
        :data:`ASYMMETRIC_ACTION`): a = 0 is the middle of each range but for the Pair Lag,
        HL = FL = 0.5 and PL = 0.25 (``quadgym/Footfall-v0``'s a = 0, a singlefoot walk, with
        hump weights 0.5); a lag's a = +-1 is half a stride from its a = 0. A shape other than
        (13,) raises ``ValueError``."""
        return cls(**ASYMMETRIC_ACTION.values(action))

    @classmethod
    def from_symmetric(cls, pattern: FootfallPattern) -> AsymmetricFootfallPattern:
        """``pattern`` as an asymmetric pattern: HL = FL = 0.5, PL its fore phase, each pair's
        duty factor for both its limbs, one-hump forces."""
        return cls(
            hind_lag=0.5,
            pair_lag=pattern.fore_phase,
            fore_lag=0.5,
            duty_LH=pattern.duty_hind,
            duty_RH=pattern.duty_hind,
            duty_LF=pattern.duty_fore,
            duty_RF=pattern.duty_fore,
            offset_hind=pattern.offset_hind,
            offset_fore=pattern.offset_fore,
            height_hind=pattern.height_hind,
            height_fore=pattern.height_fore,
        )

    def action(self) -> np.ndarray:
        """(13,) the action whose pattern this is (inverse of :meth:`from_action`)."""
        return ASYMMETRIC_ACTION.action(self.__dict__)

    def touchdown_phases(self) -> np.ndarray:
        """(4,) touchdown phases of LH, RH, LF, RF in [0, 1) [T]: 0, HL, PL, PL + FL."""
        return np.array([0.0, self.hind_lag, self.pair_lag, (self.pair_lag + self.fore_lag) % 1.0])

    def duty_factors(self) -> np.ndarray:
        """(4,) duty factors of LH, RH, LF, RF."""
        return np.array([self.duty_LH, self.duty_RH, self.duty_LF, self.duty_RF])

    def hump_weights(self) -> np.ndarray:
        """(4,) hump weights w of the stance force shapes."""
        return self._per_limb("hump")


def _asymmetric(pattern: FootfallPattern | AsymmetricFootfallPattern) -> AsymmetricFootfallPattern:
    """Either pattern as an asymmetric one."""
    if isinstance(pattern, FootfallPattern):
        return AsymmetricFootfallPattern.from_symmetric(pattern)
    return pattern


def stance_shape(angle, hump):
    """s(tau) = (1 - w) sin(pi tau) + w 3 sin(pi tau) cos^2(pi tau) at ``angle`` = pi tau
    [rad], hump weight ``hump`` = w in [0, 1] (module docstring); w = 0 gives sin(pi tau)
    exactly. Mean 2 / pi over tau in [0, 1] for every w."""
    single = np.sin(angle)
    return single + hump * (3.0 * single * np.cos(angle) ** 2 - single)


def stance_amplitude(pair_mass, duty):
    """A_i = pi m'_pair / (4 beta_i) [m g]: the amplitude of s_i at which a limb of duty factor
    beta_i carries half its pair's share m'_pair of body weight over a stride (module
    docstring)."""
    return math.pi * pair_mass / (4.0 * duty)


def _feedforward(
    pattern: AsymmetricFootfallPattern, pair_mass: np.ndarray, time
) -> tuple[np.ndarray, np.ndarray]:
    """(stance flags, forces A_i s_i(tau) [m g]) of the four limbs at stride phase(s) ``time``
    [T] (a float, or an (n, 1) column for n phases), each limb's stance as scheduled by
    ``pattern``; ``pair_mass`` (4,) is each limb's pair's share of body weight."""
    duty = pattern.duty_factors()
    elapsed = (time - pattern.touchdown_phases()) % 1.0  # since the latest touchdown [T]
    stance = elapsed < duty
    shape = stance_shape(math.pi * elapsed / duty, pattern.hump_weights())
    return stance, np.where(stance, stance_amplitude(pair_mass, duty) * shape, 0.0)


def level_trunk(
    pattern: FootfallPattern | AsymmetricFootfallPattern, morphology: Morphology, speed: float
) -> np.ndarray:
    """(6,) trunk state (x', y', theta, x'dot, y'dot, theta dot) at x' = 0 with the hip and
    the shoulder at the pattern's held heights, moving level at ``speed`` [l_B / T]."""
    m = morphology
    hind = pattern.height_hind * m.hind_leg_length
    fore = pattern.height_fore * m.fore_leg_length
    theta = math.asin(max(-1.0, min(1.0, fore - hind)))
    y = m.hind_mass * hind + m.fore_mass * fore
    return np.array([0.0, y, theta, speed, 0.0, 0.0])


def feedforward_stride(
    pattern: FootfallPattern | AsymmetricFootfallPattern,
    morphology: Morphology,
    condition: Condition,
    samples: int = 401,
) -> Trajectory:
    """The stride a pattern describes, built without the env: the generator's feedforward.

    At ``samples`` uniform times t' in [0, 1] the trunk moves level at D' (x' = D' t') with the
    hip and shoulder at the pattern's heights (:func:`level_trunk`); each limb carries
    A_i s_i(tau) in its scheduled stances (touchdown phases and duty factors of the pattern,
    stances running across the stride end included) and 0 in swing; its foot is where the
    env's touchdown rule without feedback puts it, the neutral point plus the pattern's
    offset: D' beta_i / 2 + offset_i ahead of the hip or shoulder at touchdown. So footfalls,
    lags and duty factors are the pattern's exactly and each pair carries its share of body
    weight over the stride (leg lean neglected); the trunk's motion is not what Eq 6 makes of
    these forces, which is left to the optimiser when the stride is a guess.

    Raises:
        ValueError: if ``samples`` < 8.
    """
    if samples < 8:
        raise ValueError(f"samples must be >= 8, got {samples}")
    pattern = _asymmetric(pattern)
    d = condition.stride_length
    t = np.linspace(0.0, 1.0, samples)
    trunk = np.tile(level_trunk(pattern, morphology, d), (samples, 1))
    trunk[:, 0] = d * t
    limb = limb_constants(morphology)
    _, force = _feedforward(pattern, 2.0 * limb.standing_force, t[:, None])
    # the latest touchdown, at the neutral point: D' beta / 2 ahead of the hip or shoulder
    touchdown = t[:, None] - (t[:, None] - pattern.touchdown_phases()) % 1.0
    attach = d * touchdown + limb.offset * math.cos(trunk[0, 2])
    foot = attach + d * pattern.duty_factors() / 2.0 + pattern.offsets()
    return Trajectory(t, trunk, force, foot, morphology, condition)


@dataclass(frozen=True)
class GeneratorGains:
    """Feedback gains of :class:`ForceProfileGenerator` (see the module docstring).

    Attributes:
        height: k_y, relative force change per unit height error / l'_max.
        damping: k_v, relative force change per unit vertical velocity / l'_max [T].
        speed: k_x, force [m g] per unit relative speed error and unit lean.
        placement: k_p, touchdown offset per unit speed error [T].
        trim: k_s, change of the touchdown trim per stride per unit speed-ratio error [l_B].
    """

    height: float = 4.0
    damping: float = 0.5
    speed: float = 2.0
    placement: float = 0.1
    trim: float = 0.15

    def __post_init__(self):
        for f in fields(self):
            if not getattr(self, f.name) >= 0:
                raise ValueError(f"{f.name} gain must be >= 0, got {getattr(self, f.name)}")


class ForceProfileGenerator:
    """Schedules stances from footfall patterns and commands the env's legs (module docstring).

    Each stance uses the pattern in effect when it was scheduled, so a stance that runs into
    the next stride keeps its duty factor. :meth:`plan` sets the pattern of the stride that
    starts at ``stride_start``; :meth:`command` gives the forces and touchdown offsets of one
    env step, and :meth:`run` runs the env's steps under them (compiled, or step by step).

    Args:
        env: the unwrapped QuadrupedEnv it drives.
        gains: feedback gains.
    """

    def __init__(self, env, gains: GeneratorGains | None = None):
        self.env = env
        self.gains = GeneratorGains() if gains is None else gains
        m = env.morphology
        self._pair_mass = np.where(HIND, m.hind_mass, m.fore_mass)
        self._offset, self._max_length, _ = limb_constants(m)
        self.reset()

    #: Largest touchdown trim [l_B].
    TRIM_MAX = 0.3

    def reset(self) -> None:
        """Forget all stances and the trim; the next :meth:`plan` starts the schedule."""
        self.trim = 0.0  # [l_B]
        self._start = np.full(4, -np.inf)  # [T] scheduled touchdown of the current stance
        self._duty = np.ones(4)
        self._next = np.full(4, np.inf)  # [T] next scheduled touchdown
        self._next_duty = np.ones(4)
        self._hump = np.zeros(4)
        self._next_hump = np.zeros(4)
        self._soonest = math.inf  # [T] earliest of the next touchdowns
        self._amplitude = stance_amplitude(self._pair_mass, self._duty)  # [m g] A_i
        self._held = self._touchdown_offset = None  # the stride's held heights, offsets

    def plan(
        self,
        pattern: FootfallPattern | AsymmetricFootfallPattern,
        stride_start: float,
        speed_ratio: float | None = None,
    ) -> None:
        """Schedule each limb's touchdown at ``stride_start`` + its phase, with its duty and
        hump weight, and update the trim from the previous stride's mean speed / D'
        (``None``: no update).

        The first plan after :meth:`reset` also starts the stances that the pattern, had it
        run for the stride before, would have under way at ``stride_start`` (the reset
        state's feet are all planted; the others unload and lift off).
        """
        pattern = _asymmetric(pattern)
        if speed_ratio is not None:
            trim = self.trim - self.gains.trim * (1.0 - speed_ratio)
            self.trim = min(max(trim, -self.TRIM_MAX), self.TRIM_MAX)
        if self._held is None:
            self._start = stride_start + pattern.touchdown_phases() - 1.0
            self._duty = pattern.duty_factors()
            self._hump = pattern.hump_weights()
            self._amplitude = stance_amplitude(self._pair_mass, self._duty)
        self._held = pattern.heights() * self._max_length  # [l_B]
        self._touchdown_offset = pattern.offsets()  # [l_B]
        self._next = stride_start + pattern.touchdown_phases()
        self._next_duty = pattern.duty_factors()
        self._next_hump = pattern.hump_weights()
        self._soonest = float(self._next.min())

    def start_state(
        self, pattern: FootfallPattern | AsymmetricFootfallPattern, noise: np.ndarray
    ) -> dict:
        """Reset options of the env for a stride of ``pattern`` starting at t' = 0.

        The trunk moves level at D' with the hip and shoulder at the pattern's heights (plus
        ``noise``, (6,)); limbs that the pattern has in stance at t' = 0 are planted where a
        touchdown at the neutral point would have put them, the leg within reach, and carry
        the feedforward force A_i s_i(tau); the others are in swing.
        """
        pattern = _asymmetric(pattern)
        trunk = level_trunk(pattern, self.env.morphology, self.env.condition.stride_length) + noise
        offset = self._offset
        attach_x = trunk[0] + offset * math.cos(trunk[2])
        attach_y = trunk[1] + offset * math.sin(trunk[2])
        duty = pattern.duty_factors()
        elapsed = (-pattern.touchdown_phases()) % 1.0
        reach = 0.95 * np.sqrt(np.clip(self._max_length**2 - attach_y**2, 0.0, None))
        foot = attach_x + np.clip(trunk[3] * (duty / 2 - elapsed), -reach, reach)
        stance, force = _feedforward(pattern, self._pair_mass, 0.0)
        return {"trunk": trunk, "foot": foot, "force": force, "contact": stance}

    def _begin_stances(self, end: float) -> None:
        """Start the scheduled stances whose touchdown is at or before ``end`` [T]."""
        begin = self._next <= end + 1e-9
        self._start = np.where(begin, self._next, self._start)
        self._duty = np.where(begin, self._next_duty, self._duty)
        self._hump = np.where(begin, self._next_hump, self._hump)
        self._next = np.where(begin, np.inf, self._next)
        self._soonest = float(self._next.min())
        self._amplitude = stance_amplitude(self._pair_mass, self._duty)

    def run(self, steps: int, compiled: bool = True) -> tuple[np.ndarray, float, bool, dict]:
        """Up to ``steps`` env steps of the planned stances, stopping when the env terminates.

        Returns the last step's observation, the steps' summed work + force-rate cost per D'
        (the sum of the env's ``work`` + ``force_rate`` infos), whether the env terminated, and
        the last step's info: with ``compiled``, only ``x_position``, ``time`` and (when the
        step completed a stride) the stride figures. ``compiled`` runs the steps in one call
        of compiled code (:class:`~quadgym.envs._force_profile.StanceController` under
        :meth:`QuadrupedEnv.run_controller
        <quadgym.envs.quadruped_v0.QuadrupedEnv.run_controller>`), several times faster than
        step by step (``compiled=False``: :meth:`command`, ``QuadrupedEnv.action_for`` and
        ``QuadrupedEnv.step`` at each step), and the same to the bit: the env's state and
        history, this generator's state, the observation, the cost and those infos.

        Raises:
            ValueError: if ``steps`` < 1.
            RuntimeError: before the first :meth:`plan` after :meth:`reset`.
        """
        if steps < 1:
            raise ValueError(f"steps must be >= 1, got {steps}")
        if self._held is None:
            raise RuntimeError("plan a stride before running it")
        env = self.env
        if compiled:
            result = env.run_controller(StanceController(self), steps)
            self._soonest = float(self._next.min())
            return result
        cost = 0.0
        for _ in range(steps):
            force, offset = self.command(env.time, env.dt_normalised)
            obs, _, terminated, _, info = env.step(env.action_for(force, offset))
            cost += info["work"] + info["force_rate"]
            if terminated:
                break
        return obs, cost, terminated, info

    def command(self, time: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(forces [m g], touchdown offsets [l_B]) for the env step from ``time`` to
        ``time + dt`` [T]: forces are the targets at the step's end. The footfall envs run
        the same arithmetic compiled, a stride at a time (:meth:`run`)."""
        env, g = self.env, self.gains
        end = time + dt
        if self._soonest <= end + 1e-9:
            self._begin_stances(end)
        tau = (end - self._start) / self._duty
        unit_tau = np.minimum(np.maximum(tau, 0.0), 1.0)  # np.clip, without its wrapper
        shape = np.where(tau < 1.0, stance_shape(math.pi * unit_tau, self._hump), 0.0)

        _, _, theta, speed, climb_y, spin = env.trunk_state().tolist()
        height = env.attachment_y()
        climb = climb_y + self._offset * math.cos(theta) * spin
        lmax, d = self._max_length, env.condition.stride_length
        support = 1.0 + g.height * (self._held - height) / lmax - g.damping * climb / lmax
        lean = (env.attachment_x() - env.foot_positions()) / lmax
        lean = np.minimum(np.maximum(lean, -1.0), 1.0) * env.contacts()
        speed_error = (d - speed) / d
        force = (
            self._amplitude * np.maximum(support, 0.0) * shape
            + g.speed * shape * lean * speed_error
        )
        offset = (
            speed * self._duty / 2 + self._touchdown_offset + self.trim + g.placement * (speed - d)
        )
        return np.maximum(force, 0.0), offset
