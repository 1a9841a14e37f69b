"""quadgym: energetically optimal gaits of a planar two-point-mass quadruped.

The model of Polet & Bertram (2019, PLoS Comput Biol 15(11): e1007444). This package holds
what the optimiser (``optim``), the environment and the training (``train``) share: morphology
and condition, the trajectory type, the cost of transport and the gait analysis.
"""

from quadgym.cost import CostOfTransport, cost_of_transport
from quadgym.morphology import PRESETS, Condition, Morphology, Preset, StrideRelation, preset
from quadgym.trajectory import LIMBS, Trajectory

__all__ = [
    "LIMBS",
    "PRESETS",
    "Condition",
    "CostOfTransport",
    "Morphology",
    "Preset",
    "StrideRelation",
    "Trajectory",
    "cost_of_transport",
    "preset",
]

try:  # register the Gymnasium envs when the `env` extra (gymnasium, mujoco) is installed
    import quadgym.envs  # noqa: F401
except ImportError:
    pass
