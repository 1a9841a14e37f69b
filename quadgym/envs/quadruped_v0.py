"""``quadgym/Quadruped-v0``: the Polet & Bertram (2019) quadruped, force-controlled, in MuJoCo."""

from __future__ import annotations

import math

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from scipy.interpolate import interp1d

from quadgym.envs.model import GRAVITY, make_xml
from quadgym.morphology import Condition, Morphology
from quadgym.morphology import preset as _lookup_preset
from quadgym.trajectory import HIND, Trajectory

__all__ = ["QuadrupedEnv", "replay"]

_OBS_SIZE = 28


class QuadrupedEnv(gym.Env):
    """The planar two-point-mass quadruped of Polet & Bertram (2019) with force-controlled legs.

    ## Description
    A rigid trunk with point masses m'_F at the shoulder and m'_H = 1 - m'_F at the hip, l_B
    apart, moves in the sagittal plane (fore-aft x, vertical y, pitch theta) on four massless,
    axial, push-only legs: left/right hind at the hip, left/right fore at the shoulder (paper,
    Fig 1, Eq 2-7). The task is the paper's: travel at mean speed U'_H (Eq 28) with stride
    length D', i.e. stride period T = D / U, at the lowest work + force-rate cost of transport
    (Eq 17-19). The MuJoCo model (see :mod:`quadgym.envs.model`) is in physical units; everything
    the agent sees is in the paper's normalised units: lengths [l_B], time [T], forces [m g].

    Each leg is a spatial tendon from its shoulder/hip to a foot anchor (a mocap body) that the
    env places on the ground at touchdown, with a motor actuator on the tendon. A planted foot
    cannot slip (the anchor is fixed until liftoff); contacts are disabled, so no other force
    acts on the trunk than gravity and the four axial leg forces.

    ## Action space
    ``Box(-1, 1, (8,), float32)``; commands are held for one env step (``frame_skip`` MuJoCo
    steps).

    | Num | Action                                              | Maps to                      |
    |-----|-----------------------------------------------------|------------------------------|
    | 0-3 | axial force command of LH, RH, LF, RF               | F'_cmd = (a+1)/2 F'_max [m g]|
    | 4-7 | touchdown offset of LH, RH, LF, RF                  | a * max_touchdown_offset[l_B]|

    Leg rules, evaluated per limb at the start of every env step, in this order:

    1. Liftoff: a planted foot lifts off when its applied force F' and its new command are both
       <= ``contact_threshold``, or when its leg is longer than its standing length l'_max.
    2. Touchdown: a foot that was in swing at the start of the step touches down when its
       command is > ``contact_threshold`` and the foot point (x'_attach + offset, 0) is within
       l'_max of its shoulder/hip; the anchor is placed there and stays until liftoff. Otherwise
       it stays in swing (a foot lifted in step k can touch down in step k+1 at the earliest).
    3. Force: over the step the force ramps linearly from the applied force at the end of the
       previous step to the command (so F'dot is finite and penalised), and is applied only
       while the foot is planted and the leg is no longer than l'_max (Eq 7, checked at every
       MuJoCo step); otherwise it is 0. A swing leg's force is 0.

    Bad actions: NaN entries are replaced by the neutral value (-1 for a force, i.e. zero
    force; 0 for an offset), +-inf and out-of-range values are clipped to [-1, 1]. A wrong shape
    raises ``ValueError``.

    ## Observation space
    ``Box(-inf, inf, (28,), float64)``, the x position is excluded.

    | Num   | Observation                                              | Unit          |
    |-------|----------------------------------------------------------|---------------|
    | 0     | COM height y'                                            | l_B           |
    | 1     | pitch theta (shoulder up > 0)                            | rad           |
    | 2     | fore-aft velocity x'dot                                  | l_B / T       |
    | 3     | vertical velocity y'dot                                  | l_B / T       |
    | 4     | pitch rate theta dot                                     | rad / T       |
    | 5-8   | leg length / l'_max of LH, RH, LF, RF (0 in swing)       | 1             |
    | 9-12  | leg length rate l'dot (0 in swing)                       | l_B / T       |
    | 13-16 | foot x' minus shoulder/hip x' (0 in swing)               | l_B           |
    | 17-20 | applied axial force F'                                   | m g           |
    | 21-24 | contact flags (1 planted, 0 swing)                       | 1             |
    | 25-26 | phase clock sin(2 pi t'), cos(2 pi t')                   | 1             |
    | 27    | target mean fore-aft speed D' (one stride per T)         | l_B / T       |

    ## Rewards
    Per env step of duration dt' = frame_skip / substeps_per_stride [T]:

    - ``reward_cost = -cost_weight * (sum_limbs sum_substeps (|F' l'dot| + c'_1 F'dot^2) dt')
      / D'``: the step's increment of the cost of transport J_tot (Eq 19, the same integrand as
      :func:`quadgym.cost.cost_of_transport`, divided by the stride length D'). Over one
      stride its sum is -J_tot (with D' in place of the distance actually travelled).
    - ``reward_speed = -speed_weight * ((x'dot_step - D') / D')^2 dt'``, with x'dot_step the
      step's mean fore-aft speed.
    - ``reward_alive = healthy_reward * dt'`` while not terminated, else 0.

    ``reward = reward_cost + reward_speed + reward_alive``. All terms scale with dt', so their
    sums over a stride are per-stride figures independent of ``frame_skip``.

    ``info`` holds each ``reward_<term>``, ``force`` (4, m g), ``contact`` (4, bool),
    ``x_position`` [l_B], ``x_velocity`` [l_B/T], ``time`` [T], ``work`` and ``force_rate``
    (the step's cost parts, per D') and, on the step that completes a stride,
    ``stride_cost_of_transport`` (J_tot of that stride divided by the distance actually
    travelled, as :func:`quadgym.cost.cost_of_transport` does), ``stride_work``,
    ``stride_force_rate`` and ``stride_distance``.

    ## Starting state
    All four feet planted below their shoulder/hip, hip at 0.95 l'_Hmax and shoulder at
    0.95 l'_Fmax above ground, fore-aft speed D' [l_B/T], each leg carrying half its pair's
    static share (m'_H / 2 hind, m'_F / 2 fore). Uniform noise of +-``reset_noise_scale`` is
    added to each of the six trunk states (normalised units).

    ## Episode end
    ``terminated`` when the shoulder or hip reaches the ground (Eq 9), |theta| exceeds
    ``max_pitch``, or the state is not finite. Truncation: ``max_episode_steps`` at registration.

    ## Arguments
    ``preset`` (Table 2 name, supplies defaults), ``morphology``, ``speed`` (U'_H),
    ``stride_length`` (D'), ``force_rate_coefficient`` (c'_1; ``None``: the paper's scaling
    c'_1D T_hat_D / T_hat), ``cost_weight``, ``speed_weight``, ``healthy_reward``,
    ``frame_skip``, ``substeps_per_stride`` (MuJoCo timestep = T / this), ``max_force``
    (F'_max, m g), ``max_touchdown_offset`` (l_B), ``max_pitch`` (rad), ``contact_threshold``
    (m g), ``reset_noise_scale``, ``mass`` (kg, physical scale only), ``render_mode``
    (``None`` or ``"rgb_array"``), ``width``, ``height``.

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
        frame_skip: int = 20,
        substeps_per_stride: int = 1000,
        max_force: float = 3.0,
        max_touchdown_offset: float = 0.5,
        max_pitch: float = 0.8,
        contact_threshold: float = 0.01,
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
        if not reset_noise_scale >= 0:
            raise ValueError(f"reset_noise_scale must be >= 0, got {reset_noise_scale}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.cost_weight = float(cost_weight)
        self.speed_weight = float(speed_weight)
        self.healthy_reward = float(healthy_reward)
        self.frame_skip = int(frame_skip)
        self.substeps_per_stride = int(substeps_per_stride)
        self.max_force = float(max_force)
        self.max_touchdown_offset = float(max_touchdown_offset)
        self.max_pitch = float(max_pitch)
        self.contact_threshold = float(contact_threshold)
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
        self._sub_dt = 1.0 / self.substeps_per_stride  # [T]
        self.dt_normalised = self.frame_skip * self._sub_dt  # [T]
        self._max_length = np.where(
            HIND, self.morphology.hind_leg_length, self.morphology.fore_leg_length
        )
        self._offset = np.where(HIND, -self.morphology.hip_offset, self.morphology.shoulder_offset)
        self.metadata = {**self.metadata, "render_fps": max(1, round(1.0 / self.dt))}
        self.action_space = spaces.Box(-1.0, 1.0, (8,), np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (_OBS_SIZE,), np.float64)
        self._renderer = None
        self._reset_state()

    # -- units and kinematics ------------------------------------------------------------------
    @property
    def dt(self) -> float:
        """Duration of one env step [s]."""
        return self.model.opt.timestep * self.frame_skip

    def trunk_state(self) -> np.ndarray:
        """(6,) normalised trunk state (x', y', theta, x'dot, y'dot, theta dot)."""
        q, v = self.data.qpos, self.data.qvel
        s = self._period / self._lb
        return np.array(
            [q[0] / self._lb, q[1] / self._lb, q[2], v[0] * s, v[1] * s, v[2] * self._period]
        )

    def _attachment(self, trunk: np.ndarray) -> np.ndarray:
        """(4, 2) shoulder/hip positions [l_B]."""
        axis = np.array([math.cos(trunk[2]), math.sin(trunk[2])])
        return trunk[None, :2] + self._offset[:, None] * axis[None, :]

    def _leg_length(self) -> np.ndarray:
        return self.data.ten_length / self._lb

    def _leg_rate(self) -> np.ndarray:
        return self.data.ten_velocity * self._period / self._lb

    # -- episode -------------------------------------------------------------------------------
    def _reset_state(self, noise: np.ndarray | None = None):
        m = self.morphology
        h = 0.95
        theta = math.asin(max(-1.0, min(1.0, h * (m.fore_leg_length - m.hind_leg_length))))
        y = m.fore_mass * h * m.fore_leg_length + m.hind_mass * h * m.hind_leg_length
        trunk = np.array([0.0, y, theta, self.condition.stride_length, 0.0, 0.0])
        if noise is not None:
            trunk = trunk + noise
        self._set_trunk(trunk)
        self._contact = np.ones(4, dtype=bool)
        self._foot = self._attachment(trunk)[:, 0].copy()
        self._place_feet()
        self._force = np.where(HIND, m.hind_mass / 2, m.fore_mass / 2)
        self.data.ctrl[:] = self._force * self._weight
        mujoco.mj_forward(self.model, self.data)
        self._time = 0.0
        self._stride_index = 0
        self._stride_work = self._stride_rate = 0.0
        self._stride_start_x = trunk[0]
        self._history = [self._sample()]

    def _set_trunk(self, trunk: np.ndarray):
        mujoco.mj_resetData(self.model, self.data)
        s = self._lb / self._period
        self.data.qpos[:] = [trunk[0] * self._lb, trunk[1] * self._lb, trunk[2]]
        self.data.qvel[:] = [trunk[3] * s, trunk[4] * s, trunk[5] / self._period]

    def _place_feet(self):
        self.data.mocap_pos[:, 0] = self._foot * self._lb

    def _sample(self):
        return self._time, self.trunk_state(), self._force.copy(), self._foot.copy()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        s = self.reset_noise_scale
        self._reset_state(self.np_random.uniform(-s, s, size=6))
        return self._get_obs(), self._get_info()

    def _sanitise(self, action) -> np.ndarray:
        a = np.array(action, dtype=np.float64).reshape(-1)
        if a.shape != (8,):
            raise ValueError(f"action must have 8 entries, got shape {np.shape(action)}")
        neutral = np.array([-1.0] * 4 + [0.0] * 4)
        a = np.where(np.isnan(a), neutral, a)
        return np.clip(a, -1.0, 1.0)

    def step(self, action):
        a = self._sanitise(action)
        command = (a[:4] + 1.0) / 2.0 * self.max_force  # [m g]
        offset = a[4:] * self.max_touchdown_offset  # [l_B]
        x_before = self.data.qpos[0] / self._lb
        self._update_contacts(command, offset)

        f_start = self._force.copy()
        f_prev = f_start
        work = rate = 0.0
        dt = self._sub_dt
        for k in range(1, self.frame_skip + 1):
            ramp = f_start + (command - f_start) * (k / self.frame_skip)
            gate = self._contact & (self._leg_length() <= self._max_length)
            f = np.where(gate, ramp, 0.0)
            rate_before = self._leg_rate()
            self.data.ctrl[:] = f * self._weight
            mujoco.mj_step(self.model, self.data)
            l_dot = 0.5 * (rate_before + self._leg_rate())
            work += float(np.sum(np.abs(f * l_dot))) * dt
            rate += self._c1 * float(np.sum(((f - f_prev) / dt) ** 2)) * dt
            f_prev = f
        self._force = f_prev
        self._time += self.dt_normalised
        self._history.append(self._sample())

        d = self.condition.stride_length
        trunk = self.trunk_state()
        terminated = self._terminated(trunk)
        x_velocity = (trunk[0] - x_before) / self.dt_normalised
        reward_info = {
            "reward_cost": -self.cost_weight * (work + rate) / d,
            "reward_speed": -self.speed_weight * ((x_velocity - d) / d) ** 2 * self.dt_normalised,
            "reward_alive": 0.0 if terminated else self.healthy_reward * self.dt_normalised,
        }
        reward = sum(reward_info.values())
        info = {
            **reward_info,
            **self._get_info(),
            "x_velocity": x_velocity,
            "work": work / d,
            "force_rate": rate / d,
        }
        self._stride_work += work
        self._stride_rate += rate
        if math.floor(self._time + 1e-9) > self._stride_index:
            distance = trunk[0] - self._stride_start_x
            info["stride_distance"] = distance
            info["stride_work"] = self._stride_work / distance
            info["stride_force_rate"] = self._stride_rate / distance
            info["stride_cost_of_transport"] = (self._stride_work + self._stride_rate) / distance
            self._stride_index += 1
            self._stride_work = self._stride_rate = 0.0
            self._stride_start_x = trunk[0]
        return self._get_obs(), float(reward), terminated, False, info

    def _update_contacts(self, command: np.ndarray, offset: np.ndarray):
        thr = self.contact_threshold
        was_swing = ~self._contact
        lift = self._contact & (
            ((self._force <= thr) & (command <= thr)) | (self._leg_length() > self._max_length)
        )
        self._contact &= ~lift
        self._force = np.where(lift, 0.0, self._force)
        attach = self._attachment(self.trunk_state())
        reach = np.hypot(offset, attach[:, 1]) <= self._max_length
        down = was_swing & (command > thr) & reach
        self._foot = np.where(down, attach[:, 0] + offset, self._foot)
        self._contact |= down
        self._force = np.where(self._contact, self._force, 0.0)
        self._place_feet()
        mujoco.mj_forward(self.model, self.data)

    def _terminated(self, trunk: np.ndarray) -> bool:
        if not np.all(np.isfinite(trunk)):
            return True
        attach = self._attachment(trunk)
        return bool(np.min(attach[:, 1]) <= 0.0 or abs(trunk[2]) > self.max_pitch)

    def _get_obs(self) -> np.ndarray:
        trunk = self.trunk_state()
        c = self._contact
        length = np.where(c, self._leg_length() / self._max_length, 0.0)
        rate = np.where(c, self._leg_rate(), 0.0)
        foot = np.where(c, self._foot - self._attachment(trunk)[:, 0], 0.0)
        phase = 2 * math.pi * self._time
        return np.concatenate(
            [
                trunk[1:],
                length,
                rate,
                foot,
                self._force,
                c.astype(float),
                [math.sin(phase), math.cos(phase), self.condition.stride_length],
            ]
        )

    def _get_info(self) -> dict:
        return {
            "force": self._force.copy(),
            "contact": self._contact.copy(),
            "x_position": float(self.data.qpos[0] / self._lb),
            "time": self._time,
        }

    # -- rollout as a shared trajectory --------------------------------------------------------
    def trajectory(self) -> Trajectory:
        """The episode so far as a :class:`~quadgym.trajectory.Trajectory`, one sample per step.

        Forces are the values applied at the end of each step; sample coarsely spaced, so the
        shared cost function on it approximates the env's per-MuJoCo-step accumulation.
        """
        time, trunk, force, foot = (np.array(v) for v in zip(*self._history, strict=True))
        return Trajectory(time, trunk, force, foot, self.morphology, self.condition)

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
        return self._renderer.render(self.render_mode)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def replay(
    trajectory: Trajectory, substeps_per_stride: int = 1000, mass: float = 1.0
) -> Trajectory:
    """Simulate ``trajectory``'s forces and feet open loop in MuJoCo from its first trunk state.

    Each MuJoCo step (RK4, dt' = 1 / ``substeps_per_stride``) holds the force interpolated
    linearly at the step's midpoint and the foot of the previous sample (as
    :func:`quadgym.dynamics.integrate_trunk`). No feedback or stabilisation is applied; Eq 7 is
    not enforced (the forces are taken as given). The simulated states are interpolated
    linearly from the MuJoCo grid onto ``trajectory.time``.

    Returns:
        A Trajectory with the simulated trunk and the input forces and feet.
    """
    m, c = trajectory.morphology, trajectory.condition
    f_max = max(1.0, float(np.max(trajectory.force)) * 1.01)
    model = mujoco.MjModel.from_xml_string(make_xml(m, c, mass, f_max, substeps_per_stride))
    data = mujoco.MjData(model)
    period, lb, weight = c.period_seconds(m, GRAVITY), m.body_length, mass * GRAVITY
    t = trajectory.time
    force = interp1d(t, trajectory.force, axis=0, assume_sorted=True)
    foot = interp1d(t, trajectory.foot, axis=0, kind="previous", assume_sorted=True)
    x0 = trajectory.trunk[0]
    s = lb / period
    data.qpos[:] = [x0[0] * lb, x0[1] * lb, x0[2]]
    data.qvel[:] = [x0[3] * s, x0[4] * s, x0[5] / period]
    dt = 1.0 / substeps_per_stride
    n = int(math.ceil((t[-1] - t[0]) / dt - 1e-9))
    grid = t[0] + dt * np.arange(n + 1)
    states = np.empty((n + 1, 6))
    states[0] = x0
    for k in range(n):
        mid = min(grid[k] + dt / 2, t[-1])
        data.mocap_pos[:, 0] = foot(min(grid[k], t[-1])) * lb
        data.ctrl[:] = np.clip(force(mid), 0.0, None) * weight
        mujoco.mj_step(model, data)
        q, v = data.qpos, data.qvel
        states[k + 1] = [q[0] / lb, q[1] / lb, q[2], v[0] / s, v[1] / s, v[2] * period]
    sim = np.stack([np.interp(t, grid, states[:, j]) for j in range(6)], axis=1)
    return Trajectory(t, sim, trajectory.force, trajectory.foot, m, c, trajectory.force_rate)
