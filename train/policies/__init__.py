"""Small trained PPO policies shipped with the package, one folder per Table 2 preset.

Each folder holds ``policy.zip`` (the stable-baselines3 model), ``vecnormalize.pkl`` (its
observation statistics), ``config.yml`` (the resolved training configuration with the git
revision that trained it) and ``evaluations.csv``. ``quadgym train`` retrains them. The
Malinois policy is speed-conditioned (``speed_range`` in its config: U'_H in [0.4, 1.2]).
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
    folder = POLICIES / preset
    if not (folder / "policy.zip").is_file():
        shipped = sorted(p.name for p in POLICIES.iterdir() if (p / "policy.zip").is_file())
        raise ValueError(f"no policy shipped for preset {preset!r}; shipped: {shipped}")
    return folder
