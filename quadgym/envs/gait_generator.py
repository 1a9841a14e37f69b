"""Footfall patterns and the force-profile generator that executes them in a QuadrupedEnv.

A :class:`FootfallPattern` is one stride of a symmetrical gait in the optimiser's convention
(left hind touches down at t' = 0; the right limbs repeat the left ones half a stride later):
duty factors, the left fore's touchdown phase, touchdown offsets and stance heights.
:class:`ForceProfileGenerator` turns it into the per-step force commands and touchdown offsets
of :class:`~quadgym.envs.quadruped_v0.QuadrupedEnv`, with feedback that keeps the trunk
periodic. All quantities are in the paper's normalised units: lengths [l_B], time [T],
forces [m g].

The generator, per limb i in scheduled stance (touchdown at t_i, duty factor beta_i,
tau = (t' - t_i) / beta_i in [0, 1)), commands at each env step's end

    F'_i = max(0, A_i (1 + k_y (h_i l'_max - y'_i) / l'_max - k_v y'dot_i / l'_max) s(tau)
               + k_x s(tau) c_i (D' - x'dot) / D'),                 s(tau) = sin(pi tau),

with y'_i, y'dot_i the height and vertical velocity of the limb's shoulder/hip,
c_i = (x'_attach - x'_foot) / l'_max the leg's fore-aft lean, and A_i = pi m'_pair / (4 beta_i)
the amplitude at which the pair's two sin-shaped stances carry the pair's share m'_pair of body
weight over a stride (the vertical impulse m'_pair [m g T], leg lean neglected). The first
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
then apply (Eq 7, reach, ``min_swing``). The gains were tuned by hand on scripted walks and
trots (Dalmatian and Labrador presets) to hold them for 15 strides and more at the target
speed; without the trim the steady speed depends on the offsets (measured: Labrador trot, an
offset of -0.05 l_B changes it by about 12 %). A continuous integral of the speed error
destabilised the trots (measured), hence the per-stride one.
"""

from __future__ import annotations

import math
from dataclasses import astuple, dataclass, fields

import numpy as np

from quadgym.envs.legs import action_array, limb_constants
from quadgym.trajectory import HIND

__all__ = ["FootfallPattern", "ForceProfileGenerator", "GeneratorGains"]


def _range(name: str, value: float, low: float, high: float) -> None:
    if not low <= value <= high:
        raise ValueError(f"{name} must be in [{low}, {high}], got {value}")


@dataclass(frozen=True)
class FootfallPattern:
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

    def as_array(self) -> np.ndarray:
        """The attributes in order, as floats."""
        return np.array(astuple(self), dtype=np.float64)

    def touchdown_phases(self) -> np.ndarray:
        """(4,) touchdown phases of LH, RH, LF, RF in [0, 1) [T]."""
        f = self.fore_phase
        return np.array([0.0, 0.5, f, (f + 0.5) % 1.0])

    def duty_factors(self) -> np.ndarray:
        """(4,) duty factors of LH, RH, LF, RF."""
        return np.array([self.duty_hind] * 2 + [self.duty_fore] * 2)

    def offsets(self) -> np.ndarray:
        """(4,) touchdown offsets [l_B]."""
        return np.array([self.offset_hind] * 2 + [self.offset_fore] * 2)

    def heights(self) -> np.ndarray:
        """(4,) held heights / l'_max."""
        return np.array([self.height_hind] * 2 + [self.height_fore] * 2)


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
    env step.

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
        self._pattern = None

    def plan(
        self, pattern: FootfallPattern, stride_start: float, speed_ratio: float | None = None
    ) -> None:
        """Schedule each limb's touchdown at ``stride_start`` + its phase, with its duty, and
        update the trim from the previous stride's mean speed / D' (``None``: no update).

        The first plan after :meth:`reset` also starts the stances that the pattern, had it
        run for the stride before, would have under way at ``stride_start`` (the reset
        state's feet are all planted; the others unload and lift off).
        """
        if speed_ratio is not None:
            trim = self.trim - self.gains.trim * (1.0 - speed_ratio)
            self.trim = min(max(trim, -self.TRIM_MAX), self.TRIM_MAX)
        if self._pattern is None:
            self._start = stride_start + pattern.touchdown_phases() - 1.0
            self._duty = pattern.duty_factors()
        self._pattern = pattern
        self._next = stride_start + pattern.touchdown_phases()
        self._next_duty = pattern.duty_factors()

    def start_state(self, pattern: FootfallPattern, noise: np.ndarray) -> dict:
        """Reset options of the env for a stride of ``pattern`` starting at t' = 0.

        The trunk moves level at D' with the hip and shoulder at the pattern's heights (plus
        ``noise``, (6,)); limbs that the pattern has in stance at t' = 0 are planted where a
        touchdown at the neutral point would have put them, the leg within reach, and carry
        the feedforward force A_i s(tau); the others are in swing.
        """
        m, d = self.env.morphology, self.env.condition.stride_length
        hind, fore = (
            pattern.height_hind * m.hind_leg_length,
            pattern.height_fore * m.fore_leg_length,
        )
        theta = math.asin(max(-1.0, min(1.0, fore - hind)))
        y = m.hind_mass * hind + m.fore_mass * fore
        trunk = np.array([0.0, y, theta, d, 0.0, 0.0]) + noise
        offset = self._offset
        attach_x = trunk[0] + offset * math.cos(trunk[2])
        attach_y = trunk[1] + offset * math.sin(trunk[2])
        duty = pattern.duty_factors()
        elapsed = (-pattern.touchdown_phases()) % 1.0
        stance = elapsed < duty
        reach = 0.95 * np.sqrt(np.clip(self._max_length**2 - attach_y**2, 0.0, None))
        foot = attach_x + np.clip(trunk[3] * (duty / 2 - elapsed), -reach, reach)
        amplitude = math.pi * self._pair_mass / (4.0 * duty)
        force = np.where(stance, amplitude * np.sin(math.pi * elapsed / duty), 0.0)
        return {"trunk": trunk, "foot": foot, "force": force, "contact": stance}

    def command(self, time: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(forces [m g], touchdown offsets [l_B]) for the env step from ``time`` to
        ``time + dt`` [T]: forces are the targets at the step's end."""
        env, g, p = self.env, self.gains, self._pattern
        end = time + dt
        begin = self._next <= end + 1e-9
        self._start = np.where(begin, self._next, self._start)
        self._duty = np.where(begin, self._next_duty, self._duty)
        self._next = np.where(begin, np.inf, self._next)
        tau = (end - self._start) / self._duty
        shape = np.where(tau < 1.0, np.sin(math.pi * np.clip(tau, 0.0, 1.0)), 0.0)

        trunk = env.trunk_state()
        height = env.attachment_y()
        climb = trunk[4] + self._offset * math.cos(trunk[2]) * trunk[5]
        lmax, d = self._max_length, env.condition.stride_length
        support = 1.0 + g.height * (p.heights() * lmax - height) / lmax - g.damping * climb / lmax
        amplitude = math.pi * self._pair_mass / (4.0 * self._duty)
        lean = (
            np.clip((env.attachment_x() - env.foot_positions()) / lmax, -1.0, 1.0) * env.contacts()
        )
        speed_error = (d - trunk[3]) / d
        force = amplitude * np.maximum(support, 0.0) * shape + g.speed * shape * lean * speed_error
        offset = trunk[3] * self._duty / 2 + p.offsets() + self.trim + g.placement * (trunk[3] - d)
        return np.maximum(force, 0.0), offset
