"""MuJoCo Gymnasium environments of the quadruped (need the ``env`` extra: mujoco, gymnasium).

Importing this package registers ``quadgym/Quadruped-v0`` (Labrador defaults; any
``preset=``, ``morphology=``, ``speed=`` ... keyword) and one id per Table 2 preset,
``quadgym/Quadruped-<Preset>-v0`` (e.g. ``quadgym/Quadruped-Labrador-v0``), its
stabilisation variant around an optimum, ``quadgym/Quadruped-Dalmatian-v1`` and
``quadgym/Quadruped-Labrador-v1``, and the same ids of the symmetrical-gait variant,
``quadgym/QuadrupedSymmetric-v0`` and ``quadgym/QuadrupedSymmetric-<Preset>-v0``, and of
the footfall-pattern env (one step per stride), ``quadgym/Footfall-v0`` and
``quadgym/Footfall-<Preset>-v0``, and of its variant for any gait (per-limb phases and duty
factors), ``quadgym/FootfallAsymmetric-v0`` and ``quadgym/FootfallAsymmetric-<Preset>-v0``,
and its variant on a body drawn per episode, ``quadgym/FootfallMorphology-v0`` (one id: each
reset draws the morphology). Entry points are strings, so MuJoCo is imported only when an env
is made. In fresh processes (e.g. stable-baselines3's ``SubprocVecEnv``) use
``"quadgym:quadgym/Quadruped-Labrador-v0"``: Gymnasium imports ``quadgym`` first, which
registers the ids.

Rendering is headless: ``MUJOCO_GL`` defaults to ``egl`` (set it to ``glfw`` for a window, or
``osmesa`` where EGL is missing).

To change ..., open:

- the MuJoCo model (MJCF: trunk, tendon legs, actuators, integrator; tracking camera, sky,
  ground): ``mjcf.py``
- the per-step env (spaces, rewards, episode end; the manual): ``quadruped_v0.py``
- the per-step env as a stabilisation task around the preset's optimum (feedforward +
  residual action, reference phase and speed error observed, resets along the optimum's
  stride): ``quadruped_v1.py``
- the optimum's reference strides it uses (open-loop actions and states per step, shipped as
  ``reference_strides.yml``) and how they are built: ``reference_stride.py``
- the leg rules (touchdown, force ramp, Eq 7, liftoff) and action sanitising: ``legs.py``
- the leg rules, cost quadratures and observation as compiled code, and the loop of env steps
  under a compiled controller: ``_leg_rules.pyx`` (its declarations for other compiled modules:
  ``_leg_rules.pxd``)
- what the envs observe (block names, sizes, units, bounds): ``observation.py``
- the default standing start and the checks of reset options: ``start_state.py``
- drawing an env (the renderer, swing legs): ``rendering.py``
- the symmetrical-gait wrapper (right limbs half a stride behind the left): ``symmetric.py``
- footfall patterns (symmetrical and of any gait), the force-profile generator that executes
  them, its stance force shapes, and the stride a pattern describes without the env:
  ``gait_generator.py``
- the generator's per-step commands as compiled code (the footfall envs' strides):
  ``_force_profile.pyx``
- what an action of the footfall envs means (entries, units, ranges) as data:
  ``action_layout.py``
- the footfall-pattern env (one action = one stride): ``footfall_v0.py``
- its variant for any gait (per-limb phases and duty factors): ``footfall_asymmetric_v0.py``
- that variant on a morphology and speed drawn per episode: ``footfall_morphology_v0.py``
- the gait templates (walk, trot, pace, bound, gallops) and their duty factor rule:
  ``gait_templates.py``
- the footfall pattern a stride trajectory shows (the inverse of the built stride):
  ``pattern_fit.py``
- a trajectory's actions replayed through the env's rules: ``open_loop.py``
- the env's periodic orbits of such replays and their Floquet multipliers: ``periodic.py``
- a trajectory's forces imposed on the bare MuJoCo model (a check of Eq 6): ``force_replay.py``
- videos of rollouts (MP4, GIF): ``video.py``
- the env ids and their registration: ``__init__.py``
"""

import os

from gymnasium.envs.registration import register, registry

from quadgym.morphology import PRESETS

__all__ = ["ENV_IDS", "register_envs"]

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is first imported

#: Episode length of every family: 20 strides (50 env steps per stride by default, one env
#: step per stride for the footfall-pattern envs).
STRIDES_PER_EPISODE = 20
#: Entry point and episode steps of each family: the full env, its symmetrical-gait wrapper,
#: the footfall-pattern env and its variant for any gait.
_FAMILIES = {
    "Quadruped": ("quadgym.envs.quadruped_v0:QuadrupedEnv", 50 * STRIDES_PER_EPISODE),
    "QuadrupedSymmetric": ("quadgym.envs.symmetric:make_symmetric", 50 * STRIDES_PER_EPISODE),
    "Footfall": ("quadgym.envs.footfall_v0:FootfallEnv", STRIDES_PER_EPISODE),
    "FootfallAsymmetric": (
        "quadgym.envs.footfall_asymmetric_v0:FootfallAsymmetricEnv",
        STRIDES_PER_EPISODE,
    ),
}


def _env_id(family: str, name: str | None) -> str:
    case = "" if name is None else "-" + "".join(p.capitalize() for p in name.split("_"))
    return f"quadgym/{family}{case}-v0"


_SPECS = [
    (_env_id(family, name), entry, steps, {} if name is None else {"preset": name})
    for family, (entry, steps) in _FAMILIES.items()
    for name in (None, *PRESETS)
]
#: Families whose reset draws the body: one id each, no per-preset ids.
_DRAWN_BODY_FAMILIES = {
    "FootfallMorphology": (
        "quadgym.envs.footfall_morphology_v0:FootfallMorphologyEnv",
        STRIDES_PER_EPISODE,
    ),
}
_SPECS += [
    (_env_id(family, None), entry, steps, {})
    for family, (entry, steps) in _DRAWN_BODY_FAMILIES.items()
]
#: The per-step env as a stabilisation task around an optimum (feedforward + residual action):
#: one id per preset with a shipped reference stride (reference_strides.yml).
V1_PRESETS = ("dalmatian", "labrador")
_SPECS += [
    (
        _env_id("Quadruped", name)[:-1] + "1",
        "quadgym.envs.quadruped_v1:QuadrupedV1Env",
        50 * STRIDES_PER_EPISODE,
        {"preset": name},
    )
    for name in V1_PRESETS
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
