"""The named continuations and the settings' repr that results stores are keyed by."""

import argparse
from dataclasses import replace

import numpy as np
import pytest

from quadgym import preset
from quadgym.app import arguments
from quadgym.optim.guess import random_guess
from quadgym.optim.solve import (
    COARSE_REDISTRIBUTED_STAGES,
    COARSE_STAGES,
    CONTINUATIONS,
    FINE_RELAXED_STAGES,
    FINE_STAGES,
    SolverSettings,
    continuation,
    solve_stride,
)
from quadgym.optim.transcription import Bounds


def test_stored_settings_keep_their_repr():
    """A results store compares the settings' repr: the coarse-redistributed third stage must
    print as it did (this string is in such stores' run.json), and the others differently."""
    assert repr(COARSE_REDISTRIBUTED_STAGES[2]) == (
        "Stage(intervals=16, c2=0.001, c3=(1000.0, 100.0, 100.0), complementarity='penalty', "
        "relaxed=True, max_iter=500, redistributions=1, tol=None)"
    )
    reprs = {repr(SolverSettings(stages=stages)) for stages in CONTINUATIONS.values()}
    assert len(reprs) == len(CONTINUATIONS)
    assert SolverSettings().stages == FINE_RELAXED_STAGES
    assert "retry_with_mumps=False" in repr(FINE_RELAXED_STAGES[0])


def test_the_continuations_differ_in_their_meshes_and_the_redistribution_of_stage_3():
    assert [replace(s, redistributions=0) for s in COARSE_REDISTRIBUTED_STAGES] == list(
        COARSE_STAGES
    )
    assert [s.redistributions for s in COARSE_REDISTRIBUTED_STAGES] == [0, 0, 1, 0]
    assert [s.intervals for s in COARSE_STAGES] == [8, 8, 16, 24]
    assert [s.intervals for s in FINE_STAGES] == [24, 24, 24, 24]
    assert [replace(s, intervals=24) for s in COARSE_STAGES] == list(FINE_STAGES)


def test_fine_relaxed_differs_from_fine_in_its_first_stage_alone():
    """Stage 1 imposes the relaxed Eq 22-24 under weak penalties, c_2 = 0, and ends the run
    where it fails; stages 2-4 and every mesh are fine's."""
    first = FINE_RELAXED_STAGES[0]
    assert first.relaxed and first.c3 == (1.0, 0.1, 0.1) and first.c2 == 0.0
    assert not first.retry_with_mumps
    assert (
        replace(first, relaxed=False, c3=(0.0, 0.0, 0.0), retry_with_mumps=True) == (FINE_STAGES[0])
    )
    assert FINE_RELAXED_STAGES[1:] == FINE_STAGES[1:]


def test_continuations_are_found_by_name_and_unknown_ones_refused():
    assert continuation("coarse") == COARSE_STAGES
    assert continuation("coarse-redistributed") == COARSE_REDISTRIBUTED_STAGES
    assert continuation("fine-relaxed") == FINE_RELAXED_STAGES
    with pytest.raises(ValueError, match="continuation must be one of"):
        continuation("medium")


def test_each_continuation_solves_its_stages_in_order():
    """fine and coarse make one IPOPT call per stage, coarse-redistributed two in stage 3 (the
    second on the redistributed mesh); all end valid on a small mesh from the same guess."""
    p = preset("labrador")
    m, c = p.morphology, p.condition()
    legs = (m.hind_leg_length, m.fore_leg_length)
    guess = random_guess(np.random.default_rng(0), c.stride_length, legs, Bounds())
    calls = {}
    for name, stages in CONTINUATIONS.items():
        settings = replace(SolverSettings(), stages=stages).with_mesh((6, 6, 8, 14))
        solution = solve_stride(m, c, guess, settings)
        assert all(r.success for r in solution.reports), name
        calls[name] = [r.stage for r in solution.reports]
    assert calls == {
        "fine": [1, 2, 3, 4],
        "fine-relaxed": [1, 2, 3, 4],
        "coarse": [1, 2, 3, 4],
        "coarse-redistributed": [1, 2, 3, 3, 4],
    }


def test_the_command_line_chooses_the_continuation():
    parser = argparse.ArgumentParser()
    arguments.solver_arguments(parser)
    chosen = arguments.solver_options(parser.parse_args(["--continuation", "coarse"]))
    assert chosen["settings"].stages == COARSE_STAGES
    default = arguments.solver_options(parser.parse_args([]))["settings"]
    assert default.stages == FINE_RELAXED_STAGES
    meshed = arguments.solver_options(parser.parse_args(["--mesh", "6,6,8,12"]))["settings"]
    assert [s.intervals for s in meshed.stages] == [6, 6, 8, 12]
