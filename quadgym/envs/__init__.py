"""MuJoCo Gymnasium environments of the quadruped (need the ``env`` extra: mujoco, gymnasium).

Importing this package registers ``quadgym/Quadruped-v0`` (Labrador defaults; any
``preset=``, ``morphology=``, ``speed=`` ... keyword) and one id per Table 2 preset,
``quadgym/Quadruped-<Preset>-v0`` (e.g. ``quadgym/Quadruped-Labrador-v0``), the task of
keeping a preset's optimal stride running (feedforward + residual action),
``quadgym/QuadrupedTracking-Dalmatian-v0`` and ``quadgym/QuadrupedTracking-Labrador-v0``, and
the same ids of the symmetrical-gait variant,
``quadgym/QuadrupedSymmetric-v0`` and ``quadgym/QuadrupedSymmetric-<Preset>-v0``, and of
the footfall-pattern env (one step per stride), ``quadgym/Footfall-v0`` and
``quadgym/Footfall-<Preset>-v0``, and of its variant for any gait (per-limb phases and duty
factors), ``quadgym/FootfallAsymmetric-v0`` and ``quadgym/FootfallAsymmetric-<Preset>-v0``,
and its variant on a body drawn per episode, ``quadgym/FootfallMorphology-v0`` (one id: each
reset draws the morphology). :data:`ENV_IDS` lists them all (``quadgym.ENV_IDS`` too). Entry
points are strings, so MuJoCo is imported only when an env is made. In fresh processes (e.g.
stable-baselines3's ``SubprocVecEnv``) use ``"quadgym:quadgym/Quadruped-Labrador-v0"``:
Gymnasium imports ``quadgym`` first, which registers the ids.

The figures of one env step: ``env.unwrapped.dt_normalised`` is its duration in stride
periods T in every family (1 / 50 by default in the per-step families, 1 in the
footfall-pattern families, whose step is one stride); ``env.unwrapped.dt`` is its duration in
seconds. Every ``info`` value is finite: a figure that is undefined at a step (e.g. a cost per
distance over a stride that did not advance) is absent from that step's ``info``, never NaN.

Rendering is headless: ``MUJOCO_GL`` defaults to ``egl`` (set it to ``glfw`` for a window, or
``osmesa`` where EGL is missing).

To change ..., open:

- the MuJoCo model (MJCF: trunk, tendon legs, actuators, integrator; tracking camera, sky,
  ground): ``mjcf.py``
- the per-step env (spaces, rewards, episode end; the manual): ``quadruped_v0.py``
- the per-step env as the task of tracking the preset's optimum (feedforward + residual
  action, reference phase and speed error observed, resets along the optimum's stride):
  ``quadruped_tracking_v0.py``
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
- the env ids, their registration, and the ids that name another now
  (:data:`RENAMED_IDS`, :func:`current_env_id`): ``__init__.py``
"""

import os
import sys

from gymnasium.envs.registration import register, registry

from quadgym.morphology import PRESETS

__all__ = ["ENV_IDS", "RENAMED_IDS", "TRACKING_PRESETS", "current_env_id", "register_envs"]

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
#: The per-step env as the task of tracking an optimum (feedforward + residual action): one id
#: per preset with a shipped reference stride (reference_strides.yml).
TRACKING_PRESETS = ("dalmatian", "labrador")
_SPECS += [
    (
        _env_id("QuadrupedTracking", name),
        "quadgym.envs.quadruped_tracking_v0:QuadrupedTrackingEnv",
        50 * STRIDES_PER_EPISODE,
        {"preset": name},
    )
    for name in TRACKING_PRESETS
]
#: Every id this package registers.
ENV_IDS = tuple(spec[0] for spec in _SPECS)
#: Ids that policies and RL Zoo runs may name, of tasks registered under another id: each
#: -> the id of the same task. Gymnasium reads ``-vN`` as a revision of one task, so the
#: tracking task has a family of its own.
RENAMED_IDS = {
    "quadgym/Quadruped-Dalmatian-v1": "quadgym/QuadrupedTracking-Dalmatian-v0",
    "quadgym/Quadruped-Labrador-v1": "quadgym/QuadrupedTracking-Labrador-v0",
}
#: (id, source) pairs whose notice :func:`current_env_id` has printed.
_NOTICED: set[tuple[str, str]] = set()


def current_env_id(env_id: str, source: str) -> str:
    """The registered id of the task that ``env_id``, read from ``source`` (e.g. a policy's
    config.yml), names: ``env_id`` itself, or for an id of :data:`RENAMED_IDS` its
    registered id, with a one-line notice on stderr (once per id and source) that names both
    ids and the file to edit."""
    registered = RENAMED_IDS.get(env_id)
    if registered is None:
        return env_id
    if (env_id, source) not in _NOTICED:
        _NOTICED.add((env_id, source))
        print(
            f"quadgym: {source} names {env_id}, registered as {registered}: read as "
            f"{registered} (write {registered} there to keep this quiet)",
            file=sys.stderr,
        )
    return registered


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
