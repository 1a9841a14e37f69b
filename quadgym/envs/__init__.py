"""MuJoCo Gymnasium environments of the quadruped (need the ``env`` extra: mujoco, gymnasium).

Importing this package registers ``quadgym/Quadruped-v0`` (Labrador defaults; any
``preset=``, ``morphology=``, ``speed=`` ... keyword) and one id per Table 2 preset,
``quadgym/Quadruped-<Preset>-v0`` (e.g. ``quadgym/Quadruped-Labrador-v0``), and the same ids
of the symmetrical-gait variant (:mod:`quadgym.envs.symmetric`), ``quadgym/QuadrupedSymmetric-v0``
and ``quadgym/QuadrupedSymmetric-<Preset>-v0``, and of the footfall-pattern env
(:mod:`quadgym.envs.footfall_v0`, one step per stride), ``quadgym/Footfall-v0`` and
``quadgym/Footfall-<Preset>-v0``. Entry points are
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

#: Episode length of every family: 20 strides (50 env steps per stride by default, one env
#: step per stride for the footfall-pattern env).
STRIDES_PER_EPISODE = 20
#: Entry point and episode steps of each family: the full env, its symmetrical-gait wrapper,
#: and the footfall-pattern env.
_FAMILIES = {
    "Quadruped": ("quadgym.envs.quadruped_v0:QuadrupedEnv", 50 * STRIDES_PER_EPISODE),
    "QuadrupedSymmetric": ("quadgym.envs.symmetric:make_symmetric", 50 * STRIDES_PER_EPISODE),
    "Footfall": ("quadgym.envs.footfall_v0:FootfallEnv", STRIDES_PER_EPISODE),
}


def _env_id(family: str, name: str | None) -> str:
    case = "" if name is None else "-" + "".join(p.capitalize() for p in name.split("_"))
    return f"quadgym/{family}{case}-v0"


_SPECS = [
    (_env_id(family, name), entry, steps, {} if name is None else {"preset": name})
    for family, (entry, steps) in _FAMILIES.items()
    for name in (None, *PRESETS)
]
ENV_IDS = tuple(spec[0] for spec in _SPECS)


def register_envs() -> None:
    """Register the quadgym ids with Gymnasium (idempotent)."""
    for env_id, entry_point, steps, kwargs in _SPECS:
        if env_id not in registry:
            register(
                id=env_id,
                entry_point=entry_point,
                max_episode_steps=steps,
                kwargs=kwargs,
            )


register_envs()
