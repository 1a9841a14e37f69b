"""MuJoCo Gymnasium environments of the quadruped (need the ``env`` extra: mujoco, gymnasium).

Importing this package registers ``quadgym/Quadruped-v0`` (Labrador defaults; any
``preset=``, ``morphology=``, ``speed=`` ... keyword) and one id per Table 2 preset,
``quadgym/Quadruped-<Preset>-v0`` (e.g. ``quadgym/Quadruped-Labrador-v0``). Entry points are
strings, so MuJoCo is imported only when an env is made. In fresh processes (e.g.
stable-baselines3's ``SubprocVecEnv``) use ``"quadgym:quadgym/Quadruped-Labrador-v0"``: Gymnasium
imports ``quadgym`` first, which registers the ids.

Rendering is headless: ``MUJOCO_GL`` defaults to ``egl`` (set it to ``glfw`` for a window, or
``osmesa`` where EGL is missing; here EGL works and OSMesa's library is not installed).
"""

import os

from gymnasium.envs.registration import register, registry

from quadgym.morphology import PRESETS

__all__ = ["ENV_IDS", "register_envs"]

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is first imported

#: Steps per episode at the default frame_skip (20 MuJoCo steps of T/1000): 20 strides.
MAX_EPISODE_STEPS = 1000
_ENTRY_POINT = "quadgym.envs.quadruped_v0:QuadrupedEnv"


def _preset_id(name: str) -> str:
    return "quadgym/Quadruped-" + "".join(p.capitalize() for p in name.split("_")) + "-v0"


ENV_IDS = ("quadgym/Quadruped-v0", *(_preset_id(name) for name in PRESETS))


def register_envs() -> None:
    """Register the quadgym ids with Gymnasium (idempotent)."""
    specs = [("quadgym/Quadruped-v0", {})]
    specs += [(_preset_id(name), {"preset": name}) for name in PRESETS]
    for env_id, kwargs in specs:
        if env_id not in registry:
            register(
                id=env_id,
                entry_point=_ENTRY_POINT,
                max_episode_steps=MAX_EPISODE_STEPS,
                kwargs=kwargs,
            )


register_envs()
