"""Small trained PPO policies shipped with the package, one folder per Table 2 preset.

Each folder holds ``policy.zip`` (the stable-baselines3 model), ``vecnormalize.pkl`` (its
observation statistics), ``config.yml`` (the resolved training configuration with the git
revision that trained it) and ``evaluations.csv``. ``quadgym train`` retrains them. The
Malinois policy is speed-conditioned (``speed_range`` in its config: U'_H in [0.4, 1.2]).

``malinois-clone/`` is no PPO run: a policy of ``quadgym/FootfallAsymmetric-Malinois-v0``
(footfall patterns of any gait, U'_H 0.3-2.8) cloned from the pseudo-global optima of the
Malinois speed study at the 10 speeds 0.425, 0.675, ..., 2.675 (``quadgym clone --study
runs/malinois-study --speeds 0.425:2.675:0.25``, :mod:`quadgym.train.clone`; its
``demonstrations.csv`` lists them), so the 11 speeds 0.3, 0.55, ..., 2.8 of the comparison
over speeds are ones it never saw. ``quadgym compare --policy train/policies/malinois-clone``
uses it.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["POLICIES", "shipped_policy"]

#: The folder holding the shipped policies.
POLICIES = Path(__file__).parent


def shipped_policy(preset: str) -> Path:
    """The shipped policy folder of ``preset``.

    Raises:
        ValueError: if none is shipped for it (the message lists those that are).
    """
    from quadgym.morphology import PRESETS

    folder = POLICIES / preset
    if preset not in PRESETS or not (folder / "policy.zip").is_file():
        shipped = sorted(p.name for p in POLICIES.iterdir() if (p / "policy.zip").is_file())
        presets = [name for name in shipped if name in PRESETS]
        others = ", ".join(f"--policy {POLICIES / n}" for n in shipped if n not in PRESETS)
        raise ValueError(
            f"no policy shipped for preset {preset!r}; shipped: {presets}"
            + (f" (and, where they apply: {others})" if others else "")
        )
    return folder
