"""The named continuations and the settings' repr that results stores are keyed by."""

import argparse
from dataclasses import replace

import numpy as np

from quadgym import preset
from quadgym.app import arguments
from quadgym.optim.guess import random_guess
from quadgym.optim.solve import (
    CONTINUATIONS,
    PAPER_STAGES,
    PAPER_STAGES_V1,
    SolverSettings,
    solve_stride,
)
from quadgym.optim.transcription import Bounds


def test_v1_settings_keep_the_repr_that_stores_made_with_them_hold():
    """A results store compares the settings' repr: v1's third stage must print as it did
    (this string is in such stores' run.json), and v2's differently."""
    assert repr(PAPER_STAGES_V1[2]) == (
        "Stage(intervals=16, c2=0.001, c3=(1000.0, 100.0, 100.0), complementarity='penalty', "
        "relaxed=True, max_iter=500, redistributions=1, tol=None)"
    )
    assert repr(SolverSettings()) != repr(SolverSettings(stages=PAPER_STAGES_V1))


def test_the_continuations_differ_only_in_the_redistribution_of_stage_3():
    assert [replace(s, redistributions=0) for s in PAPER_STAGES_V1] == list(PAPER_STAGES)
    assert [s.redistributions for s in PAPER_STAGES_V1] == [0, 0, 1, 0]
    assert [s.redistributions for s in PAPER_STAGES] == [0, 0, 0, 0]


def test_each_continuation_solves_its_stages_in_order():
    """v2 makes one IPOPT call per stage, v1 two in stage 3 (the second on the redistributed
    mesh); both end valid on a small mesh from the same guess."""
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
    assert calls == {"v2": [1, 2, 3, 4], "v1": [1, 2, 3, 3, 4]}


def test_the_command_line_chooses_the_continuation():
    parser = argparse.ArgumentParser()
    arguments.solver_arguments(parser)
    flag = next(a for a in parser._actions if a.dest == "continuation")
    assert set(flag.choices) == set(CONTINUATIONS)
    chosen = arguments.solver_options(parser.parse_args(["--continuation", "v1"]))["settings"]
    assert chosen.stages == PAPER_STAGES_V1
    default = arguments.solver_options(parser.parse_args([]))["settings"]
    assert default.stages == PAPER_STAGES
