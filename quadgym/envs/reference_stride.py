"""The reference strides of
:class:`~quadgym.envs.quadruped_tracking_v0.QuadrupedTrackingEnv`: an optimiser optimum per
preset, as the env's per-step actions that replay it open loop and the states along the stride
that the env's reset draws from, shipped small as ``reference_strides.yml``.

Per preset and env step k = 0 .. 49 of one stride (``substeps_per_stride`` 50, ``frame_skip``
1): ``actions[k]`` is the QuadrupedEnv action of :class:`TouchdownReplay` (forces and touchdown
offsets that ask the leg rules for the optimum's), and ``trunk[k]``, ``foot[k]``, ``force[k]``,
``contact[k]`` the state at the step's start, x' = 0 (feet relative to it). ``start`` says
where the states come from:

- ``"orbit"``: the env's periodic orbit of that open-loop replay
  (:func:`~quadgym.envs.periodic.periodic_orbit`), stepped through one stride. The Labrador
  trot's orbit has Floquet moduli 3.3, 3.3, 1.9 and costs 0.442 per stride (its optimum
  0.4405), and the replay from it runs 18 strides before the trunk falls; the Dalmatian
  walk's has moduli 11.2, 11.2, 6.8, costs 0.1907 (0.1904) and runs 9 strides;
- ``"optimum"``: the optimum's own samples at t' = k / 50 (for an optimum without an orbit).

:func:`build_reference` makes an entry from a trajectory, :func:`write_references` the file
(``tests/test_quadruped_tracking.py`` rebuilds the shipped one from ``tests/data``), and
:func:`reference_stride` reads it.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from scipy.interpolate import interp1d

from quadgym.envs.open_loop import OpenLoop
from quadgym.trajectory import Trajectory

__all__ = [
    "REFERENCE_FILE",
    "REFERENCE_SOURCES",
    "ReferenceStride",
    "TouchdownReplay",
    "build_reference",
    "reference_stride",
    "write_references",
]

#: The shipped reference strides.
REFERENCE_FILE = Path(__file__).with_name("reference_strides.yml")
#: Preset -> (optimum in the repository's tests/data, start): what the shipped file holds.
REFERENCE_SOURCES = {
    "dalmatian": ("tests/data/dalmatian_singlefoot.npz", "orbit"),
    "labrador": ("tests/data/labrador_trot.npz", "orbit"),
}
#: Env steps per stride of the reference (the env's default discretisation).
STEPS = 50


class TouchdownReplay(OpenLoop):
    """:class:`~quadgym.envs.open_loop.OpenLoop` with each step's touchdown offset aimed at the
    foot the limb stands on at the step's end, not its start.

    The env plants a foot at the start of the step whose force command exceeds the contact
    threshold, and OpenLoop's command is the force at the step's end; so a stance that begins
    within a step is commanded in that step, while OpenLoop's offset (the trajectory's foot
    just after the step's start) is still the previous stance's. The foot then lands a stride
    behind, Eq 7 unloads the over-long leg, it lifts off and waits ``min_swing``: so the
    Dalmatian walk's OpenLoop replay falls within its first stride and has no periodic orbit,
    while with this offset it has one. Where no stance begins within a step both offsets are
    equal.
    """

    def action(self, step: int) -> np.ndarray:
        env = self.env
        start = (step * env.dt_normalised) % 1.0
        end = start + env.dt_normalised
        force = self._force(end % 1.0 if end > 1.0 else end)
        offset = self._next_foot(min(end, 1.0)) - self._attach(start)
        return env.action_for(force, offset)


@dataclass(frozen=True)
class ReferenceStride:
    """One preset's reference stride (see the module docstring); arrays have STEPS rows.

    Attributes:
        preset: Table 2 name; source: the optimum's file; start: ``"orbit"`` or ``"optimum"``.
        cost_of_transport: the optimum's J_tot (Eq 19).
        actions: (50, 8) QuadrupedEnv actions; trunk (50, 6); foot, force (50, 4); contact
            (50, 4) bool.
    """

    preset: str
    source: str
    start: str
    cost_of_transport: float
    actions: np.ndarray
    trunk: np.ndarray
    foot: np.ndarray
    force: np.ndarray
    contact: np.ndarray

    def options(self, k: int, noise: np.ndarray | None = None) -> dict:
        """Reset options of the state at step ``k``, with ``noise`` (6,) added to the trunk."""
        trunk = self.trunk[k] if noise is None else self.trunk[k] + noise
        return {
            "trunk": trunk,
            "foot": self.foot[k] + (trunk[0] - self.trunk[k][0]),
            "force": self.force[k],
            "contact": self.contact[k],
        }

    def as_dict(self) -> dict:
        return {
            "source": self.source,
            "start": self.start,
            "cost_of_transport": float(self.cost_of_transport),
            **{
                name: getattr(self, name).tolist()
                for name in ("actions", "trunk", "foot", "force", "contact")
            },
        }


def build_reference(env, trajectory: Trajectory, preset: str, source: str, start: str):
    """The :class:`ReferenceStride` of ``trajectory`` (one stride of an optimum) in ``env``
    (an unwrapped QuadrupedEnv at the trajectory's condition, 50 steps per stride)."""
    from quadgym.cost import cost_of_transport
    from quadgym.envs.periodic import periodic_orbit

    if round(1.0 / env.dt_normalised) != STEPS:
        raise ValueError(f"the reference needs {STEPS} env steps per stride")
    replay = TouchdownReplay(env, trajectory)
    actions = np.array([replay.action(k) for k in range(STEPS)], dtype=np.float64)
    rows = []
    if start == "orbit":
        env.reset(options=periodic_orbit(replay).options)
        for k in range(STEPS):
            rows.append((env.trunk_state(), env.foot_positions(), env.leg_forces(), env.contacts()))
            env.step(replay.action(k))
    elif start == "optimum":
        t = trajectory.time
        trunk = interp1d(t, trajectory.trunk, axis=0, assume_sorted=True)
        force = interp1d(t, trajectory.force, axis=0, assume_sorted=True)
        foot = interp1d(t, trajectory.foot, axis=0, kind="previous", assume_sorted=True)
        for k in range(STEPS):
            f = force(k / STEPS)
            contact = f > env.contact_threshold
            rows.append((trunk(k / STEPS), foot(k / STEPS), np.where(contact, f, 0.0), contact))
    else:
        raise ValueError(f"start must be 'orbit' or 'optimum', got {start!r}")
    trunk, foot, force, contact = (np.array(c) for c in zip(*rows, strict=True))
    foot = foot - trunk[:, :1]
    trunk[:, 0] = 0.0
    return ReferenceStride(
        preset,
        source,
        start,
        float(cost_of_transport(trajectory).total),
        actions,
        trunk,
        foot,
        force,
        contact.astype(bool),
    )


def write_references(references: list[ReferenceStride], path: Path = REFERENCE_FILE) -> None:
    """Write ``references`` as the YAML file :func:`reference_stride` reads."""
    header = "# Reference strides of quadgym/QuadrupedTracking-<Preset>-v0 (reference_stride.py)\n"
    body = yaml.safe_dump({r.preset: r.as_dict() for r in references}, sort_keys=False)
    Path(path).write_text(header + body)


@functools.cache
def _table(path: Path) -> dict:
    return yaml.safe_load(Path(path).read_text())


def reference_stride(preset: str, path: Path = REFERENCE_FILE) -> ReferenceStride:
    """The shipped reference stride of ``preset`` (a ValueError lists the presets it has)."""
    table = _table(Path(path))
    if preset not in table:
        raise ValueError(f"no reference stride for preset {preset!r}; have {sorted(table)}")
    e = table[preset]
    arrays = {k: np.array(e[k], dtype=float) for k in ("actions", "trunk", "foot", "force")}
    return ReferenceStride(
        preset,
        e["source"],
        e["start"],
        float(e["cost_of_transport"]),
        contact=np.array(e["contact"], dtype=bool),
        **arrays,
    )
