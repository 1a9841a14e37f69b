"""Which shipped policy proposes by default (quadgym.train.policies.default_policy): a preset's
own where it was trained at the condition, the general proposer for any other dog."""

from dataclasses import replace

import pytest

pytest.importorskip("stable_baselines3")

from quadgym.morphology import PRESETS, Condition, Morphology  # noqa: E402
from quadgym.train.policies import GENERAL, POLICIES, default_policy  # noqa: E402


@pytest.mark.parametrize("name", ["dalmatian", "labrador", "malinois"])
def test_a_preset_at_its_measured_condition_gets_its_own_policy(name):
    case = PRESETS[name]
    assert default_policy(case.morphology, case.condition()) == POLICIES / name
    assert default_policy(case.morphology) == POLICIES / name


def test_the_speed_conditioned_preset_policy_applies_inside_its_speed_range_only():
    case = PRESETS["malinois"]  # trained over U'_H 0.4-1.2 on the preset's D'(U'_H)
    assert default_policy(case.morphology, case.condition(0.8)) == POLICIES / "malinois"
    assert default_policy(case.morphology, case.condition(2.0)) == GENERAL
    other_stride = replace(case.condition(0.8), stride_length=2.0)
    assert default_policy(case.morphology, other_stride) == GENERAL


@pytest.mark.parametrize(
    ("morphology", "condition"),
    [
        (PRESETS["ridgeback_mix"].morphology, PRESETS["ridgeback_mix"].condition()),  # none shipped
        (PRESETS["dalmatian"].morphology, Condition(0.6, 1.21)),  # another speed
        (replace(PRESETS["labrador"].morphology, fore_mass=0.6), Condition(1.15, 2.0)),
        (Morphology(0.6, 0.9, 0.8), Condition(0.5, 1.72)),
    ],
)
def test_any_other_dog_or_condition_gets_the_general_proposer(morphology, condition):
    assert default_policy(morphology, condition) == GENERAL
