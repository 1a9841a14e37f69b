"""Model inputs: Table 2 presets, T_hat (Eq 1, deviation 2), the c'_1 scaling rule and the
validation of every parameter (errors name the parameter and its allowed range)."""

import math
import re

import pytest

from quadgym.morphology import (
    DALMATIAN_FORCE_RATE_COEFFICIENT,
    DALMATIAN_T_HAT,
    PRESETS,
    SPEED_STRIDE_RELATION,
    Condition,
    Morphology,
    StrideRelation,
    body_name,
    preset,
)

# Table 2 of the paper, bold entries: m'_F, l'_H, l'_F, l_B [m], U'_H, D'.
TABLE_2 = {
    "ridgeback_mix": (0.63, 0.91, 0.75, 0.63, 0.34, 1.3),
    "dalmatian": (0.61, 0.89, 0.79, 0.61, 0.39, 1.21),
    "labrador": (0.66, 0.86, 0.72, 0.52, 1.15, 2.0),
}
MALINOIS = (0.63, 1.01, 0.92, 0.48)  # D' = 1.04 + 1.36 U'_H, speed "variable"

VALID_MORPHOLOGY = {
    "fore_mass": 0.6,
    "hind_leg_length": 0.9,
    "fore_leg_length": 0.8,
    "body_length": 0.6,
}
VALID_CONDITION = {"speed": 0.5, "stride_length": 1.2}


def t_hat_by_hand(speed, stride, hind_leg):
    """T_hat = T sqrt(g / l_B) with T = D / U and U = U'_H sqrt(g l_H): D' / (U'_H sqrt(l'_H))."""
    return stride / (speed * math.sqrt(hind_leg))


# -- presets ---------------------------------------------------------------------------------
def test_presets_are_exactly_the_four_table_2_cases():
    assert set(PRESETS) == {*TABLE_2, "malinois"}


@pytest.mark.parametrize("name", sorted(TABLE_2))
def test_single_speed_presets_match_table_2(name):
    fore_mass, hind_leg, fore_leg, body, speed, stride = TABLE_2[name]
    p = preset(name)
    m = p.morphology
    assert (m.fore_mass, m.hind_leg_length, m.fore_leg_length, m.body_length) == (
        fore_mass,
        hind_leg,
        fore_leg,
        body,
    )
    assert p.speed == speed
    cond = p.condition()
    assert (cond.speed, cond.stride_length) == (speed, stride)
    # Single-speed cases have a fixed stride length, whatever the speed asked for.
    assert p.condition(speed=2 * speed).stride_length == stride


def test_malinois_morphology_matches_table_2():
    m = preset("malinois").morphology
    assert (m.fore_mass, m.hind_leg_length, m.fore_leg_length, m.body_length) == MALINOIS


@pytest.mark.parametrize("speed", [0.3, 0.39, 1.0, 1.15, 2.0])
def test_malinois_stride_length_is_linear_in_speed(speed):
    cond = preset("malinois").condition(speed=speed)
    assert cond.speed == speed
    assert cond.stride_length == pytest.approx(1.04 + 1.36 * speed, rel=1e-12)


def test_stride_relation():
    assert StrideRelation(1.3)(0.7) == 1.3
    assert StrideRelation(1.04, 1.36)(0.5) == pytest.approx(1.72)
    assert StrideRelation(1.04, 1.36).formula() == "1.04 + 1.36 U'_H"
    assert StrideRelation(1.21).formula() == "1.21"


def test_a_custom_body_strides_by_the_malinois_relation_of_table_2():
    assert SPEED_STRIDE_RELATION == StrideRelation(1.04, 1.36) == PRESETS["malinois"].stride


def test_a_body_is_named_by_its_preset_else_custom():
    for name, case in PRESETS.items():
        assert body_name(case.morphology) == name
    assert body_name(Morphology(*MALINOIS[:3])) == "malinois"  # l_B aside
    assert body_name(Morphology(0.58, 1.0, 0.9)) == "custom"
    assert body_name(Morphology(0.61, 0.89, 0.80)) == "custom"  # one leg differs


def test_condition_passes_keyword_arguments_through():
    cond = preset("dalmatian").condition(force_rate_coefficient_dalmatian=1e-2)
    assert cond.force_rate_coefficient_dalmatian == 1e-2


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_derived_mass_quantities(name):
    m = preset(name).morphology
    assert m.hind_mass == pytest.approx(1 - m.fore_mass)
    assert m.pitch_inertia == pytest.approx(m.fore_mass * (1 - m.fore_mass))  # I' = m'_F m'_H
    assert m.shoulder_offset == pytest.approx(1 - m.fore_mass)  # |r'_F| = m'_H (Eq 2)
    assert m.hip_offset == m.fore_mass  # |r'_H| = m'_F (Eq 3)
    # The COM lies between shoulder and hip, one body length apart.
    assert m.shoulder_offset + m.hip_offset == pytest.approx(1.0)


# -- T_hat and the c'_1 rule ---------------------------------------------------------------------
@pytest.mark.parametrize(("name", "expected"), [("dalmatian", 3.29), ("labrador", 1.88)])
def test_t_hat_of_table_2_cases(name, expected):
    p = preset(name)
    t_hat = p.condition().t_hat(p.morphology)
    assert t_hat == pytest.approx(expected, abs=0.005)
    fore_mass, hind_leg, fore_leg, body, speed, stride = TABLE_2[name]
    assert t_hat == pytest.approx(t_hat_by_hand(speed, stride, hind_leg), rel=1e-12)


def test_dalmatian_t_hat_constant():
    # Dalmatian: 1.21 / (0.39 sqrt(0.89)) = 1.21 / 0.367925 = 3.28871
    assert DALMATIAN_T_HAT == pytest.approx(3.28871, rel=1e-5)


def test_t_hat_does_not_depend_on_body_length_but_period_does():
    m1 = Morphology(0.6, 0.9, 0.8, body_length=0.5)
    m2 = Morphology(0.6, 0.9, 0.8, body_length=2.0)
    cond = Condition(speed=0.5, stride_length=1.2)
    assert cond.t_hat(m1) == cond.t_hat(m2)
    # T = T_hat sqrt(l_B / g): 4x the body length, twice the period.
    assert cond.period_seconds(m2) == pytest.approx(2 * cond.period_seconds(m1))
    assert cond.period_seconds(m1, g=9.81) == pytest.approx(
        t_hat_by_hand(0.5, 1.2, 0.9) * math.sqrt(0.5 / 9.81)
    )


def test_dalmatian_force_rate_coefficient_is_the_dalmatian_value():
    p = preset("dalmatian")
    c1 = p.condition().force_rate_coefficient(p.morphology)
    assert DALMATIAN_FORCE_RATE_COEFFICIENT == 3e-3
    assert c1 == pytest.approx(3e-3, rel=1e-15)


def test_dalmatian_force_rate_coefficient_is_exactly_3e_3():
    p = preset("dalmatian")
    assert p.condition().force_rate_coefficient(p.morphology) == 3e-3


def test_labrador_force_rate_coefficient_is_scaled_by_t_hat():
    p = preset("labrador")
    c1 = p.condition().force_rate_coefficient(p.morphology)
    # 3e-3 * 3.2887 / 1.8754 = 5.261e-3
    assert c1 == pytest.approx(5.26e-3, abs=5e-6)
    assert c1 == pytest.approx(
        3e-3 * t_hat_by_hand(0.39, 1.21, 0.89) / t_hat_by_hand(1.15, 2.0, 0.86), rel=1e-12
    )


@pytest.mark.parametrize("c1d", [0.0, 3e-5, 3e-3, 1e-2])
@pytest.mark.parametrize("name", sorted(PRESETS))
def test_force_rate_coefficient_scaling_rule(name, c1d):
    p = preset(name)
    cond = p.condition(force_rate_coefficient_dalmatian=c1d)
    expected = c1d * DALMATIAN_T_HAT / cond.t_hat(p.morphology)
    assert cond.force_rate_coefficient(p.morphology) == pytest.approx(expected, rel=1e-12)


def test_force_rate_coefficient_halves_when_t_hat_doubles():
    m = Morphology(0.6, 0.9, 0.8)
    slow = Condition(speed=0.5, stride_length=1.2)
    fast = Condition(speed=1.0, stride_length=1.2)  # half the period
    assert fast.force_rate_coefficient(m) == pytest.approx(2 * slow.force_rate_coefficient(m))


@pytest.mark.parametrize("override", [0.0, 1e-4, 0.02])
@pytest.mark.parametrize("name", ["dalmatian", "labrador"])
def test_override_is_used_as_is(name, override):
    p = preset(name)
    cond = p.condition(
        force_rate_coefficient_dalmatian=1e-2, force_rate_coefficient_override=override
    )
    assert cond.force_rate_coefficient(p.morphology) == override


# -- validation ------------------------------------------------------------------------------
NOT_FINITE = [math.nan, math.inf, -math.inf, True, False, "0.5", None]

MORPHOLOGY_RANGES = {
    "fore_mass": (r"fore_mass \(m'_F\)", r"(0.0, 1.0)", [0.0, 1.0, -0.1, 1.5, 1.0000001]),
    "hind_leg_length": (
        r"hind_leg_length \(l'_Hmax\)",
        r"(0.05, 5.0]",
        [0.0, -0.9, 0.05, 0.01, 5.01],
    ),
    "fore_leg_length": (
        r"fore_leg_length \(l'_Fmax\)",
        r"(0.05, 5.0]",
        [0.0, -0.8, 0.05, 0.049, 6.0],
    ),
    "body_length": (r"body_length \(l_B, m\)", r"(0.0, 10.0]", [0.0, -0.6, 10.5]),
}
CONDITION_RANGES = {
    "speed": (r"speed \(U'_H\)", r"(0.0, 10.0]", [0.0, -1.0, -1e-9, 10.01]),
    "stride_length": (r"stride_length \(D'\)", r"(0.0, 20.0]", [0.0, -1.21, 25.0]),
    "force_rate_coefficient_dalmatian": (
        r"force_rate_coefficient_dalmatian \(c'_1D\)",
        r"[0.0, 10.0]",
        [-1e-3, -1e-12, 11.0],
    ),
    "force_rate_coefficient_override": (
        r"force_rate_coefficient_override \(c'_1\)",
        r"[0.0, 10.0]",
        [-1e-3, 10.5],
    ),
}


def out_of_range_cases(ranges):
    return [
        pytest.param(field, value, name, allowed, id=f"{field}={value}")
        for field, (name, allowed, values) in ranges.items()
        for value in values
    ]


def not_finite_cases(ranges):
    return [
        pytest.param(field, value, name, id=f"{field}={value!r}")
        for field, (name, _, _) in ranges.items()
        for value in NOT_FINITE
    ]


@pytest.mark.parametrize(
    ("field", "value", "name", "allowed"), out_of_range_cases(MORPHOLOGY_RANGES)
)
def test_morphology_out_of_range(field, value, name, allowed):
    with pytest.raises(ValueError, match=rf"{name} must lie in {re.escape(allowed)}, got"):
        Morphology(**{**VALID_MORPHOLOGY, field: value})


@pytest.mark.parametrize(
    ("field", "value", "name", "allowed"), out_of_range_cases(CONDITION_RANGES)
)
def test_condition_out_of_range(field, value, name, allowed):
    with pytest.raises(ValueError, match=rf"{name} must lie in {re.escape(allowed)}, got"):
        Condition(**{**VALID_CONDITION, field: value})


@pytest.mark.parametrize(("field", "value", "name"), not_finite_cases(MORPHOLOGY_RANGES))
def test_morphology_not_a_finite_number(field, value, name):
    with pytest.raises(ValueError, match=rf"{name} must be a finite number in .*, got"):
        Morphology(**{**VALID_MORPHOLOGY, field: value})


@pytest.mark.parametrize(
    ("field", "value", "name"),
    [
        c
        for c in not_finite_cases(CONDITION_RANGES)
        if not (c.values[0] == "force_rate_coefficient_override" and c.values[1] is None)
    ],
)
def test_condition_not_a_finite_number(field, value, name):
    with pytest.raises(ValueError, match=rf"{name} must be a finite number in .*, got"):
        Condition(**{**VALID_CONDITION, field: value})


def test_not_finite_message_states_the_range():
    with pytest.raises(ValueError, match=re.escape("(0.0, 1.0)")):
        Morphology(**{**VALID_MORPHOLOGY, "fore_mass": math.nan})


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("fore_mass", 0.5),
        ("hind_leg_length", 5.0),
        ("fore_leg_length", 5.0),
        ("body_length", 10.0),
        ("fore_mass", 1e-9),
        ("hind_leg_length", 0.0501),
    ],
)
def test_morphology_boundary_values_accepted(field, value):
    assert getattr(Morphology(**{**VALID_MORPHOLOGY, field: value}), field) == value


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("speed", 10.0),
        ("stride_length", 20.0),
        ("speed", 1),
        ("force_rate_coefficient_dalmatian", 0.0),
        ("force_rate_coefficient_dalmatian", 10.0),
        ("force_rate_coefficient_override", 0.0),
    ],
)
def test_condition_boundary_values_accepted(field, value):
    assert getattr(Condition(**{**VALID_CONDITION, field: value}), field) == value


@pytest.mark.parametrize("speed", [0.0, -0.5, math.nan, math.inf])
@pytest.mark.parametrize("name", ["dalmatian", "malinois"])
def test_preset_condition_rejects_bad_speed(name, speed):
    with pytest.raises(ValueError, match=r"speed \(U'_H\) must"):
        preset(name).condition(speed=speed)


@pytest.mark.parametrize("name", ["", "Dalmatian", "beagle", "labrador "])
def test_unknown_preset_names_the_valid_ones(name):
    with pytest.raises(
        ValueError,
        match=r"preset must be one of \[.*'dalmatian'.*'labrador'"
        r".*'malinois'.*'ridgeback_mix'\], got",
    ):
        preset(name)


@pytest.mark.parametrize(("value", "shown"), [(0, "0"), (1.5, "1.5"), ("3", "'3'")])
def test_check_count_names_the_parameter_and_the_bound(value, shown):
    from quadgym.checks import check_count

    with pytest.raises(ValueError, match=f"guesses must be an integer >= 1, got {shown}"):
        check_count("guesses", value, 1)
    check_count("guesses", 1, 1)
