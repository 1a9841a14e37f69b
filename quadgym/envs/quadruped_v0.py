"""``quadgym/Quadruped-v0``: the Polet & Bertram (2019) quadruped, force-controlled, in MuJoCo."""

from __future__ import annotations

import math

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from scipy.interpolate import interp1d

from quadgym.envs._leg_rules import HISTORY_COLUMNS, LegRules
from quadgym.envs.mjcf import GRAVITY, make_xml
from quadgym.envs.observation import QUADRUPED_OBSERVATION
from quadgym.morphology import Condition, Morphology
from quadgym.morphology import preset as _lookup_preset
from quadgym.trajectory import HIND, Trajectory

__all__ = ["QuadrupedEnv", "replay"]

#: What NaN entries of an action are replaced by: no force, no touchdown offset.
_NEUTRAL_ACTION = np.array([-1.0] * 4 + [0.0] * 4)


class QuadrupedEnv(gym.Env):
    """The planar two-point-mass quadruped of Polet & Bertram (2019) with force-controlled legs.

    ## Description
    A rigid trunk with point masses m'_F at the shoulder and m'_H = 1 - m'_F at the hip, l_B
    apart, moves in the sagittal plane (fore-aft x, vertical y, pitch theta) on four massless,
    axial, push-only legs: left/right hind at the hip, left/right fore at the shoulder (paper,
    Fig 1, Eq 2-7). The task is the paper's: travel at mean speed U'_H (Eq 28) with stride
    length D', i.e. stride period T = D / U, at the lowest work + force-rate cost of transport
    (Eq 17-19). The MuJoCo model (see :mod:`quadgym.envs.mjcf`) is in physical units; everything
    the agent sees is in the paper's normalised units: lengths [l_B], time [T], forces [m g].

    Each leg is a spatial tendon from its shoulder/hip to a foot anchor (a mocap body) that the
    env places on the ground at touchdown, with a motor actuator on the tendon. A planted foot
    cannot slip (the anchor is fixed until liftoff); contacts are disabled, so no other force
    acts on the trunk than gravity and the four axial leg forces. ``model`` and ``data`` are
    the MuJoCo model and state; :meth:`step` takes ``data`` as computed at its state, so code
    that changes ``data`` by hand must call ``mujoco.mj_forward(env.model, env.data)`` before
    the next step.

    ## Action space
    ``Box(-1, 1, (8,), float32)``; commands are held for one env step (``frame_skip`` MuJoCo
    steps).

    | Num | Action                                              | Maps to                      |
    |-----|-----------------------------------------------------|------------------------------|
    | 0-3 | axial force command of LH, RH, LF, RF               | see below [m g]              |
    | 4-7 | touchdown offset of LH, RH, LF, RF                  | a * max_touchdown_offset[l_B]|

    Leg rules, per limb and env step (dt' = ``frame_skip`` / ``substeps_per_stride`` [T]):

    1. Touchdown: a foot in swing touches down at the start of the step when its command is
       > ``contact_threshold``, it has been in swing for at least ``min_swing`` [T] and its
       shoulder/hip is lower than l'_max; the anchor is placed
       at (x'_attach + offset, 0), the offset clipped to the leg's reach
       +-sqrt(l'_max^2 - y'_attach^2), and stays there until liftoff.
    2. Force: the axial force F' is continuous and ramps linearly over the step from its value
       at the step's start to its target: the command for a planted foot whose command is
       > ``contact_threshold``, else 0 (a swing leg's force is 0). So F'dot is finite and
       penalised. MuJoCo integrates this exactly (the actuator's control is the force rate).
    3. Eq 7: if a loaded leg would end the step longer than its standing length l'_max, the
       step is re-run with that leg's target 0; so F' = 0 wherever l' > l'_max at the step
       boundaries (as the optimiser enforces Eq 7 at its collocation points). The force then
       falls to 0 within one step, which the force-rate term charges as (dF')^2 / dt': a
       penalty that grows as the step shrinks, so a policy learns to unload before full
       extension.
    4. Liftoff: a planted foot whose force is 0 at the end of a step lifts off.

    The rules, the cost quadratures and the observation run compiled
    (:class:`quadgym.envs._leg_rules.LegRules`, Cython, on views of ``data``); each MuJoCo step
    is ``mj_step``'s to the bit.

    ``min_swing`` is not part of the paper's model, whose massless legs swing in no time: it
    keeps a policy from re-planting a foot every step (PPO does exactly that without it,
    measured). The optimiser's optima swing for 0.3-0.5 T, so the default 0.15 T excludes none.

    The force command is F'_cmd = clip(F'_stand + a F'_max, 0, F'_max), with F'_stand the leg's
    share of body weight when standing on all four (m'_H / 2 hind, m'_F / 2 fore): a = 0 holds
    the standing share, and a <= -F'_stand / F'_max (about -0.1) releases the leg (it unloads
    over the step and lifts off, or stays in swing). :meth:`action_for` gives the action that
    asks for given forces and offsets.

    Bad actions: NaN entries are replaced by the neutral value (-1 for a force, i.e. zero
    force; 0 for an offset), +-inf and out-of-range values are clipped to [-1, 1]. A wrong shape
    raises ``ValueError``.

    ## Observation space
    ``Box(low, high, (32,), float64)``, the x position excluded. Its structure as data is
    :data:`quadgym.envs.observation.QUADRUPED_OBSERVATION`; ``observation_structure`` (block
    name -> size, as in Gymnasium's v5 MuJoCo envs) names the blocks. Blocks of four are per
    limb: LH, RH, LF, RF. D' is also the target mean speed in l_B / T (one stride per T).
    Observations are clipped to the bounds below (states that reach them are terminal or
    implausible).

    | Num   | Name              | Observation                            | Unit    | Bound      |
    |-------|-------------------|----------------------------------------|---------|------------|
    | 0     | height            | COM height y'                          | l_B     | [0, 3]     |
    | 1     | pitch             | pitch theta (shoulder up > 0)          | rad     | +-pi       |
    | 2     | x_velocity        | fore-aft velocity x'dot                | l_B / T | +-10 D'    |
    | 3     | y_velocity        | vertical velocity y'dot                | l_B / T | +-10 D'    |
    | 4     | pitch_rate        | pitch rate theta dot                   | rad / T | +-20 pi    |
    | 5-8   | leg_length        | leg length / l'_max (0 in swing)       | 1       | [0, 2]     |
    | 9-12  | leg_length_rate   | leg length rate l'dot (0 in swing)     | l_B / T | +-10 D'    |
    | 13-16 | foot_offset       | foot x' - shoulder/hip x' (0 in swing) | l_B     | +-2        |
    | 17-20 | force             | axial leg force F'                     | m g     | [0, F'max] |
    | 21-24 | contact           | contact flag (1 planted, 0 swing)      | 1       | [0, 1]     |
    | 25-26 | phase_clock       | sin(2 pi t'), cos(2 pi t')             | 1       | +-1        |
    | 27    | target_x_velocity | target mean fore-aft speed D'          | l_B / T | [0, 10]    |
    | 28-31 | swing_readiness   | time in swing / min_swing (0 planted)  | 1       | [0, 1]     |

    ## Rewards
    Per env step k, from t'_k to t'_k+1 = t'_k + dt' [T], with F' and l'dot at both ends:

    - ``reward_cost = -cost_weight * (W_k + c'_1 R_k) / D'``, the step's increment of the cost
      of transport J_tot (Eq 17-19), by the quadratures of the shared functions
      :func:`quadgym.cost.trapezoid_abs` (W_k = dt'/2 sum_limbs |F' l'dot|_k + |F' l'dot|_k+1)
      and :func:`quadgym.cost.linear_force_rate` (R_k = sum_limbs (F'_k+1 - F'_k)^2 / dt',
      exact for the linear ramp), evaluated in scalar arithmetic for speed (equal to
      round-off). These are the quadratures that :func:`quadgym.cost.cost_of_transport`
      applies to :meth:`trajectory`, so the env's per-stride figures equal the shared cost
      function on the recorded rollout.
    - ``reward_speed = -speed_weight * ((x'dot_step - D') / D')^2 dt'``, with x'dot_step the
      step's mean fore-aft speed.
    - ``reward_alive = healthy_reward * dt'`` while not terminated, else 0.
    - ``reward_touchdown = -touchdown_cost * (touchdowns in the step)``: not part of the
      paper's cost (its massless legs touch down for free); a training prior against
      re-planting feet, 0 by default.

    ``reward = reward_cost + reward_speed + reward_alive + reward_touchdown``. The first three
    scale with dt', so their sums over a stride are per-stride figures independent of the step
    length.

    ``info`` holds each ``reward_<term>``, ``force`` (4, m g), ``contact`` (4, bool),
    ``x_position`` [l_B], ``x_velocity`` [l_B/T], ``time`` [T], ``work`` and ``force_rate``
    (the step's cost parts, per D') and, on the step that completes a stride (t' reaches an
    integer), ``stride_cost_of_transport`` (that stride's work + force-rate cost divided by the
    distance actually travelled, as :func:`quadgym.cost.cost_of_transport` does),
    ``stride_work``, ``stride_force_rate`` and ``stride_distance``.

    ## Starting state
    All four feet planted below their shoulder/hip, hip at 0.95 l'_Hmax and shoulder at
    0.95 l'_Fmax above ground, fore-aft speed D' [l_B/T], each leg carrying half its pair's
    static share (m'_H / 2 hind, m'_F / 2 fore). Uniform noise of +-``reset_noise_scale`` is
    added to each of the six trunk states (normalised units).

    ``reset(options=...)`` starts from a given state instead (no noise): ``"trunk"`` (6,) as
    :meth:`trunk_state`, ``"foot"`` (4,) fore-aft foot positions [l_B], ``"force"`` (4,) axial
    forces [m g] and optionally ``"contact"`` (4,) planted flags (default: force > 0); e.g. the
    first sample of an optimiser solution. Forces of feet in swing must be 0.

    ## Episode end
    ``terminated`` when the shoulder or hip reaches the ground (Eq 9), |theta| exceeds
    ``max_pitch``, or the state is not finite. Truncation: ``max_episode_steps`` at registration.

    ## Arguments
    ``preset`` (Table 2 name, supplies defaults), ``morphology``, ``speed`` (U'_H),
    ``stride_length`` (D'), ``force_rate_coefficient`` (c'_1; ``None``: the paper's scaling
    c'_1D T_hat_D / T_hat), ``cost_weight``, ``speed_weight``, ``healthy_reward``,
    ``touchdown_cost``,
    ``frame_skip`` (MuJoCo steps per env step), ``substeps_per_stride`` (MuJoCo RK4 timestep =
    T / this; default 50 with ``frame_skip`` 1, i.e. 50 env steps per stride), ``max_force``
    (F'_max, m g), ``max_touchdown_offset`` (l_B), ``max_pitch`` (rad), ``contact_threshold``
    (m g), ``min_swing`` (T), ``reset_noise_scale``, ``mass`` (kg, physical scale only),
    ``render_mode`` (``None`` or ``"rgb_array"``), ``width``, ``height``.

    ## Version history
    - v0: first version.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        preset: str = "labrador",
        morphology: Morphology | None = None,
        speed: float | None = None,
        stride_length: float | None = None,
        force_rate_coefficient: float | None = None,
        cost_weight: float = 1.0,
        speed_weight: float = 1.0,
        healthy_reward: float = 1.0,
        touchdown_cost: float = 0.0,
        frame_skip: int = 1,
        substeps_per_stride: int = 50,
        max_force: float = 3.0,
        max_touchdown_offset: float = 0.5,
        max_pitch: float = 0.8,
        contact_threshold: float = 0.01,
        min_swing: float = 0.15,
        reset_noise_scale: float = 0.01,
        mass: float = 1.0,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 320,
    ):
        case = _lookup_preset(preset)
        self.morphology = case.morphology if morphology is None else morphology
        u = case.speed if speed is None else speed
        d = case.stride(u) if stride_length is None else stride_length
        self.condition = Condition(
            speed=u, stride_length=d, force_rate_coefficient_override=force_rate_coefficient
        )
        if int(frame_skip) < 1:
            raise ValueError(f"frame_skip must be >= 1, got {frame_skip}")
        for name, value in (
            ("max_touchdown_offset", max_touchdown_offset),
            ("max_pitch", max_pitch),
            ("contact_threshold", contact_threshold),
        ):
            if not value > 0:
                raise ValueError(f"{name} must be > 0, got {value}")
        if not 0.0 <= min_swing < 0.5:
            raise ValueError(f"min_swing must be in [0, 0.5) strides, got {min_swing}")
        if not reset_noise_scale >= 0:
            raise ValueError(f"reset_noise_scale must be >= 0, got {reset_noise_scale}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.cost_weight = float(cost_weight)
        self.speed_weight = float(speed_weight)
        self.healthy_reward = float(healthy_reward)
        self.touchdown_cost = float(touchdown_cost)
        self.frame_skip = int(frame_skip)
        self.substeps_per_stride = int(substeps_per_stride)
        self.max_force = float(max_force)
        self.max_touchdown_offset = float(max_touchdown_offset)
        self.max_pitch = float(max_pitch)
        self.contact_threshold = float(contact_threshold)
        self.min_swing = float(min_swing)
        self.reset_noise_scale = float(reset_noise_scale)
        self.mass = float(mass)
        self.render_mode = render_mode
        self.width, self.height = int(width), int(height)

        self.model = mujoco.MjModel.from_xml_string(
            make_xml(self.morphology, self.condition, mass, max_force, substeps_per_stride)
        )
        self.data = mujoco.MjData(self.model)
        self._period = self.condition.period_seconds(self.morphology, GRAVITY)
        self._lb = self.morphology.body_length
        self._weight = self.mass * GRAVITY
        self._c1 = self.condition.force_rate_coefficient(self.morphology)
        self.dt_normalised = self.frame_skip / self.substeps_per_stride  # [T]
        self._max_length = np.where(
            HIND, self.morphology.hind_leg_length, self.morphology.fore_leg_length
        )
        m = self.morphology
        self._standing_force = np.where(HIND, m.hind_mass / 2, m.fore_mass / 2)  # [m g]
        self._offset = np.where(HIND, -self.morphology.hip_offset, self.morphology.shoulder_offset)
        self.metadata = {**self.metadata, "render_fps": max(1, round(1.0 / self.dt))}
        self.action_space = spaces.Box(-1.0, 1.0, (8,), np.float32)
        self.observation_structure = QUADRUPED_OBSERVATION.sizes()
        self._obs_low, self._obs_high = QUADRUPED_OBSERVATION.bounds(
            stride_length=self.condition.stride_length, max_force=self.max_force
        )
        self.observation_space = spaces.Box(self._obs_low, self._obs_high, dtype=np.float64)
        self._legs = LegRules(
            self.model,
            self.data,
            body_length=self._lb,
            period=self._period,
            weight=self._weight,
            dt=self.dt_normalised,
            frame_skip=self.frame_skip,
            force_rate_coefficient=self._c1,
            stride_length=self.condition.stride_length,
            max_force=self.max_force,
            max_touchdown_offset=self.max_touchdown_offset,
            max_pitch=self.max_pitch,
            contact_threshold=self.contact_threshold,
            min_swing=self.min_swing,
            offset=self._offset,
            max_length=self._max_length,
            standing_force=self._standing_force,
            obs_low=self._obs_low,
            obs_high=self._obs_high,
        )
        self._renderer = None
        self._reset_state(self._standing())

    # -- units and kinematics ------------------------------------------------------------------
    @property
    def dt(self) -> float:
        """Duration of one env step [s]."""
        return self.model.opt.timestep * self.frame_skip

    @property
    def time(self) -> float:
        """Time since reset [T]."""
        return self._legs.time

    def trunk_state(self) -> np.ndarray:
        """(6,) normalised trunk state (x', y', theta, x'dot, y'dot, theta dot)."""
        return self._legs.trunk_state()

    def leg_forces(self) -> np.ndarray:
        """(4,) axial leg forces F' [m g] of LH, RH, LF, RF."""
        return self._legs.force

    def contacts(self) -> np.ndarray:
        """(4,) planted flags of LH, RH, LF, RF."""
        return self._legs.contact

    def foot_positions(self) -> np.ndarray:
        """(4,) fore-aft foot anchor positions [l_B] of LH, RH, LF, RF (a foot in swing keeps
        its last stance's)."""
        return self._legs.foot

    def _attachment_x(self) -> np.ndarray:
        """(4,) fore-aft shoulder/hip positions [l_B] (Eq 2-3)."""
        q = self.data.qpos
        return q[0] / self._lb + self._offset * math.cos(q[2])

    def _attachment_y(self) -> np.ndarray:
        """(4,) shoulder/hip heights [l_B] (Eq 2-3)."""
        q = self.data.qpos
        return q[1] / self._lb + self._offset * math.sin(q[2])

    # -- episode -------------------------------------------------------------------------------
    def _standing(self, noise: np.ndarray | None = None) -> dict:
        """The default starting state (see the class docstring) as reset options."""
        m = self.morphology
        h = 0.95
        theta = math.asin(max(-1.0, min(1.0, h * (m.fore_leg_length - m.hind_leg_length))))
        y = m.fore_mass * h * m.fore_leg_length + m.hind_mass * h * m.hind_leg_length
        trunk = np.array([0.0, y, theta, self.condition.stride_length, 0.0, 0.0])
        if noise is not None:
            trunk = trunk + noise
        attach_x = trunk[0] + self._offset * math.cos(theta)
        return {"trunk": trunk, "foot": attach_x, "force": self._standing_force}

    def _reset_state(self, options: dict):
        trunk = _option(options, "trunk", 6)
        force = _option(options, "force", 4)
        foot = _option(options, "foot", 4)
        contact = options.get("contact")
        contact = force > 0 if contact is None else np.array(contact, dtype=bool).reshape(-1)
        if contact.shape != (4,):
            raise ValueError(f"options['contact'] must be 4 flags, got {options['contact']!r}")
        if force.min() < 0 or force[~contact].any():
            raise ValueError("options['force'] must be >= 0, and 0 for feet in swing")
        self._legs.reset(trunk, force, foot, contact)
        self._stride_index = 0
        self._stride_work = self._stride_rate = 0.0
        self._stride_start_x = float(trunk[0])

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if options:
            self._reset_state(options)
        else:
            s = self.reset_noise_scale
            self._reset_state(self._standing(self.np_random.uniform(-s, s, size=6)))
        return self._get_obs(), self._get_info()

    def _sanitise(self, action) -> list[float]:
        """The action as 8 floats, NaN replaced by the neutral value and clipped to [-1, 1]."""
        if isinstance(action, np.ndarray) and action.shape == (8,) and action.dtype.char in "fd":
            values = action.tolist()  # float32 and float64 convert to float exactly
        else:
            a = np.asarray(action, dtype=np.float64).reshape(-1)
            if a.shape != (8,):
                raise ValueError(f"action must have 8 entries, got shape {np.shape(action)}")
            values = a.tolist()
        # a finite sum rules out NaN and +-inf, so that min and max then compare correctly
        if math.isfinite(sum(values)) and min(values) >= -1.0 and max(values) <= 1.0:
            return values
        a = np.array(values)
        nan = np.isnan(a)
        a[nan] = _NEUTRAL_ACTION[nan]
        return np.clip(a, -1.0, 1.0, out=a).tolist()

    def action_for(self, force, offset) -> np.ndarray:
        """The action asking for axial forces ``force`` [m g] and touchdown offsets ``offset``
        [l_B] (each (4,)), clipped to the action space."""
        a = np.concatenate(
            [
                (np.asarray(force, float) - self._standing_force) / self.max_force,
                np.asarray(offset, float) / self.max_touchdown_offset,
            ]
        )
        return np.clip(a, -1.0, 1.0).astype(np.float32)

    def step(self, action):
        legs = self._legs
        work, rate = legs.step(self._sanitise(action))  # rules 1-4, see the class docstring
        d, dt, terminated = self.condition.stride_length, self.dt_normalised, legs.terminated
        reward_cost = -self.cost_weight * (work + rate) / d
        reward_speed = -self.speed_weight * ((legs.x_velocity - d) / d) ** 2 * dt
        reward_alive = 0.0 if terminated else self.healthy_reward * dt
        reward_touchdown = -self.touchdown_cost * legs.touchdowns
        info = {
            "reward_cost": reward_cost,
            "reward_speed": reward_speed,
            "reward_alive": reward_alive,
            "reward_touchdown": reward_touchdown,
            **self._get_info(),
            "x_velocity": legs.x_velocity,
            "work": work / d,
            "force_rate": rate / d,
        }
        self._stride_work += work
        self._stride_rate += rate
        if legs.time + 1e-9 >= self._stride_index + 1:
            info.update(self._close_stride(legs.x_position))
        reward = reward_cost + reward_speed + reward_alive + reward_touchdown
        return legs.observe(), reward, terminated, False, info

    def _close_stride(self, x: float) -> dict:
        """Per-stride figures at the step that completes a stride; starts the next stride."""
        distance = x - self._stride_start_x
        figures = {
            "stride_distance": distance,
            "stride_work": self._stride_work / distance,
            "stride_force_rate": self._stride_rate / distance,
            "stride_cost_of_transport": (self._stride_work + self._stride_rate) / distance,
        }
        self._stride_index += 1
        self._stride_work = self._stride_rate = 0.0
        self._stride_start_x = x
        return figures

    def _get_obs(self) -> np.ndarray:
        return self._legs.observe()

    def _get_info(self) -> dict:
        return {
            "force": self._legs.force,
            "contact": self._legs.contact,
            "x_position": self._legs.x_position,
            "time": self._legs.time,
        }

    # -- rollout as a shared trajectory --------------------------------------------------------
    def trajectory(self) -> Trajectory:
        """The episode so far as a :class:`~quadgym.trajectory.Trajectory`, one sample per step.

        Forces are exactly piecewise linear between the samples, and each sample's foot is the
        one the limb acts through in the step that follows, so
        :func:`quadgym.cost.cost_of_transport` of it reproduces the env's cost terms.
        """
        h = self._legs.history()
        time, trunk, force, foot = (
            h[:, HISTORY_COLUMNS[c]] for c in ("time", "trunk", "force", "foot")
        )
        return Trajectory(time[:, 0], trunk, force, foot, self.morphology, self.condition)

    # -- rendering -----------------------------------------------------------------------------
    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode; returning None")
            return None
        if self._renderer is None:
            from gymnasium.envs.mujoco.mujoco_rendering import MujocoRenderer

            cam = {
                "trackbodyid": 1,
                "distance": 3.0 * self._lb,
                "elevation": -10.0,
                "azimuth": 90.0,
                "lookat": np.array([0.0, 0.0, 0.4 * self._lb]),
            }
            self._renderer = MujocoRenderer(
                self.model, self.data, cam, width=self.width, height=self.height
            )
        self._pose_swing_legs()
        return self._renderer.render(self.render_mode)

    def _pose_swing_legs(self) -> None:
        """Hang each swing leg's (force-free) anchor below its shoulder/hip, for drawing only.

        A swing leg carries no force and its tendon is not observed, so moving its anchor does
        not change the motion; planted anchors stay where they are.
        """
        swing = ~self._legs.contact
        if swing.any():
            hang = np.maximum(self._attachment_y() - 0.8 * self._max_length, 0.0)
            pos = self.data.mocap_pos
            pos[swing, 0] = self._attachment_x()[swing] * self._lb
            pos[swing, 2] = hang[swing] * self._lb
            mujoco.mj_forward(self.model, self.data)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _option(options: dict, key: str, size: int) -> np.ndarray:
    """``options[key]`` as a finite float array of shape (size,), or a ValueError."""
    if key not in options:
        raise ValueError(f"reset options need {key!r} (shape ({size},)), got {sorted(options)}")
    value = np.array(options[key], dtype=float).reshape(-1)
    if value.shape != (size,) or not np.isfinite(value).all():
        raise ValueError(f"options[{key!r}] must be {size} finite numbers, got {options[key]!r}")
    return value


def replay(
    trajectory: Trajectory, substeps_per_stride: int = 1000, mass: float = 1.0
) -> Trajectory:
    """Simulate ``trajectory``'s forces and feet open loop in MuJoCo from its first trunk state.

    On each MuJoCo step (RK4, dt' = 1 / ``substeps_per_stride``) the force ramps linearly
    between the trajectory's forces interpolated at the step's ends (the actuator's control is
    the force rate), and each foot is that of the trajectory's sample at or before the step's
    start. No feedback or stabilisation is applied; Eq 7 is not enforced (the forces are taken
    as given). The simulated states are interpolated linearly onto ``trajectory.time``.

    Returns:
        A Trajectory with the simulated trunk and the input forces and feet.
    """
    m, c = trajectory.morphology, trajectory.condition
    f_max = max(1.0, float(np.max(trajectory.force)) * 1.01)
    model = mujoco.MjModel.from_xml_string(make_xml(m, c, mass, f_max, substeps_per_stride))
    data = mujoco.MjData(model)
    period, lb, weight = c.period_seconds(m, GRAVITY), m.body_length, mass * GRAVITY
    t = trajectory.time
    x0 = trajectory.trunk[0]
    s = lb / period
    data.qpos[:] = [x0[0] * lb, x0[1] * lb, x0[2]]
    data.qvel[:] = [x0[3] * s, x0[4] * s, x0[5] / period]
    dt = 1.0 / substeps_per_stride
    n = int(math.ceil((t[-1] - t[0]) / dt - 1e-9))
    grid = np.minimum(t[0] + dt * np.arange(n + 1), t[-1])
    force = np.clip(interp1d(t, trajectory.force, axis=0, assume_sorted=True)(grid), 0.0, None)
    foot = interp1d(t, trajectory.foot, axis=0, kind="previous", assume_sorted=True)(grid)
    states = np.empty((n + 1, 6))
    states[0] = x0
    for k in range(n):
        data.mocap_pos[:, 0] = foot[k] * lb
        data.act[:] = force[k] * weight
        data.ctrl[:] = (force[k + 1] - force[k]) * weight / model.opt.timestep
        mujoco.mj_step(model, data)
        q, v = data.qpos, data.qvel
        states[k + 1] = [q[0] / lb, q[1] / lb, q[2], v[0] / s, v[1] / s, v[2] * period]
    sim = np.stack([np.interp(t, grid, states[:, j]) for j in range(6)], axis=1)
    return Trajectory(t, sim, trajectory.force, trajectory.foot, m, c, trajectory.force_rate)
