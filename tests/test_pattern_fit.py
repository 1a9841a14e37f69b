"""The footfall pattern a stride shows (quadgym.envs.pattern_fit): the inverse of
feedforward_stride, and the readout of the stored optima."""

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("mujoco")

from quadgym.envs.gait_generator import (  # noqa: E402
    AsymmetricFootfallPattern,
    feedforward_stride,
)
from quadgym.envs.gait_templates import GAIT_TEMPLATES, gait_template  # noqa: E402
from quadgym.envs.pattern_fit import pattern_from_trajectory  # noqa: E402
from quadgym.gait import contact_intervals, duty_factors, longest_stance, phase_lags  # noqa: E402
from quadgym.morphology import PRESETS  # noqa: E402
from quadgym.optim.solution_file import load_trajectory  # noqa: E402
from quadgym.trajectory import Trajectory  # noqa: E402

DATA = Path(__file__).parent / "data"
#: (preset, U'_H; None: the preset's measured speed)
CASES = [("malinois", 0.5), ("malinois", 2.5), ("labrador", None)]

HAND_MADE = {
    "singlefoot walk, hump 0.7": AsymmetricFootfallPattern(
        0.5, 0.25, 0.5, 0.7, 0.7, 0.7, 0.7, 0.05, -0.05, 0.9, 0.85, 0.7, 0.7
    ),
    "trot, hump 0": AsymmetricFootfallPattern(
        0.5, 0.5, 0.5, 0.45, 0.45, 0.45, 0.45, 0.0, 0.0, 0.8, 0.75, 0.0, 0.0
    ),
    "rotary gallop, unequal duties": AsymmetricFootfallPattern(
        0.1, 0.55, 0.9, 0.35, 0.4, 0.3, 0.45, -0.1, 0.1, 0.85, 0.8, 0.2, 0.1
    ),
    "bound": AsymmetricFootfallPattern(
        0.05, 0.5, 0.05, 0.3, 0.3, 0.35, 0.35, 0.0, 0.0, 0.8, 0.8, 0.0, 0.0
    ),
}


def _case(preset, speed):
    p = PRESETS[preset]
    return p.morphology, p.condition(speed)


def _circular(a, b):
    d = (np.asarray(a) - np.asarray(b)) % 1.0
    return np.minimum(d, 1.0 - d)


def _patterns(morphology, condition):
    templates = {
        name: gait_template(name).pattern(morphology, condition) for name in GAIT_TEMPLATES
    }
    return {**HAND_MADE, **templates}


@pytest.mark.parametrize(("preset", "speed"), CASES)
def test_a_stride_built_from_a_pattern_reads_back_as_that_pattern(preset, speed):
    """Measured at 801 samples: lags 4e-7, duty factors 7e-5, offsets 1.6e-4, heights 2e-16,
    hump weights 1.8e-4 (the Malinois at U'_H 2.5, the walk template)."""
    morphology, condition = _case(preset, speed)
    for name, pattern in _patterns(morphology, condition).items():
        stride = feedforward_stride(pattern, morphology, condition, samples=801)
        read = pattern_from_trajectory(stride)
        assert (
            _circular(
                [read.hind_lag, read.pair_lag, read.fore_lag],
                [pattern.hind_lag, pattern.pair_lag, pattern.fore_lag],
            ).max()
            <= 1e-4
        ), name
        assert read.duty_factors() == pytest.approx(pattern.duty_factors(), abs=2e-4), name
        assert read.offsets() == pytest.approx(pattern.offsets(), abs=5e-4), name
        assert read.heights() == pytest.approx(pattern.heights(), abs=1e-6), name
        assert read.hump_weights() == pytest.approx(pattern.hump_weights(), abs=5e-4), name


@pytest.mark.parametrize(
    ("file", "walk"), [("labrador_trot.npz", False), ("dalmatian_singlefoot.npz", True)]
)
def test_an_optimum_reads_as_its_gait_analysis(file, walk):
    """Lags and duty factors as quadgym.gait reads them (raw lags; measured: at most 0.002 in
    lags, 0.007 in duty factors, the fitted stance starting before the threshold crossing);
    the walk's forces two-humped, the trot's one-humped (its fit, w -0.06 and -0.04, clipped
    to 0)."""
    stride = load_trajectory(DATA / file)
    read = pattern_from_trajectory(stride)
    intervals = contact_intervals(stride.time, stride.force, 0.01)
    lags = phase_lags([longest_stance(limb)[0] for limb in intervals], transform=False)
    assert (
        _circular(
            [read.hind_lag, read.pair_lag, read.fore_lag], [lags.hind, lags.pair, lags.fore]
        ).max()
        <= 0.01
    )
    assert read.duty_factors() == pytest.approx(duty_factors(intervals), abs=0.01)
    humps = read.hump_weights()
    assert (humps > 1 / 7).all() if walk else (humps < 1 / 7).all()


def test_values_outside_the_action_ranges_are_clipped():
    """Stances of duty 0.15 and feet 0.3 l_B further ahead: duty 0.25 and offset 0.2."""
    morphology, condition = _case("labrador", None)
    pattern = HAND_MADE["trot, hump 0"]
    stride = feedforward_stride(pattern, morphology, condition, samples=801)
    elapsed = (stride.time[:, None] - pattern.touchdown_phases()) % 1.0
    force = np.where(elapsed < 0.15, 0.5 * np.sin(math.pi * elapsed / 0.15), 0.0)
    foot = stride.foot + 0.3
    read = pattern_from_trajectory(
        Trajectory(stride.time, stride.trunk, force, foot, morphology, condition)
    )
    np.testing.assert_allclose(read.duty_factors(), 0.25)
    np.testing.assert_allclose(read.offsets(), 0.2)


@pytest.mark.parametrize(("limb", "name"), [(1, "RH"), (2, "LF")])
def test_a_limb_that_never_loads_raises_naming_it(limb, name):
    morphology, condition = _case("labrador", None)
    stride = gait_template("trot").stride(morphology, condition)
    stride.force[:, limb] = 0.005  # below the threshold throughout
    with pytest.raises(ValueError, match=name):
        pattern_from_trajectory(stride)


def test_a_limb_that_never_lifts_off_raises_naming_it():
    morphology, condition = _case("labrador", None)
    stride = gait_template("trot").stride(morphology, condition)
    stride.force[:, 3] = 0.5
    with pytest.raises(ValueError, match="RF never lifts off"):
        pattern_from_trajectory(stride)
