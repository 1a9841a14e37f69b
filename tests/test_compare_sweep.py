"""The warm-start comparison over speeds: a tiny end-to-end run (2 Malinois speeds, the preset's
policy applying at one, the general proposer at the other), its table, resume, a stored random
study read not re-solved, the continuation order, the 1 % count, bad input
(quadgym.train.sweep_comparison)."""

import csv
import json
import math
import shutil
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest
from guess_checks import assert_conventions
from solve_records import solve_record

from quadgym.morphology import Condition, preset
from quadgym.optim.guess import guess_from_trajectory
from quadgym.optim.job import run_job
from quadgym.optim.neighbour_starts import continuation_seeds, stretched
from quadgym.optim.solution_file import load_trajectory
from quadgym.optim.solve import SolverSettings
from quadgym.optim.sweep import SweepSpec, grid
from quadgym.optim.validate import Tolerances
from quadgym.train import sweep_comparison
from quadgym.train.sweep_comparison import compare_sweep
from quadgym.train.sweep_table import (
    METHOD_COLUMNS,
    METHODS,
    method_at_speed,
    next_to_polish,
    solve_totals,
)

TROT = Path(__file__).parent / "data" / "labrador_trot.npz"
#: Two speeds: the shipped Malinois policy (U'_H 0.4-1.2) applies at the first, the general
#: proposer at the second.
SPEEDS = (1.0, 1.5)
KEYS = ("malinois/U1.000_c1D3.0e-03", "malinois/U1.500_c1D3.0e-03")
SETTINGS = SolverSettings().with_mesh((4, 4, 6, 8))  # tiny meshes: seconds per solve
TOLERANCES = Tolerances(mesh_error=1e-2, cost_gap=5e-2)
SIZE = {"random": 2, "warm": 2, "polish": 1, "polish_intervals": 8}
OPTIONS = {**SIZE, "jobs": 1, "settings": SETTINGS, "tolerances": TOLERANCES, "progress": False}


def _files(out: Path) -> list[Path]:
    return sorted(out.glob("conditions/**/guess_*.json"))


def _equal_rows(rows, other, skip=("seconds",)):
    for row, again in zip(rows, other, strict=True):
        assert list(row) == list(again)
        for column, value in row.items():
            if any(word in column for word in skip):
                continue
            assert value == again[column] or (
                isinstance(value, float) and math.isnan(value) and math.isnan(again[column])
            ), column


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The comparison at 2 speeds, N = 2, K = 2, recording continuation's sources."""
    pytest.importorskip("stable_baselines3")
    out = tmp_path_factory.mktemp("sweep-comparison")
    calls = []
    real = sweep_comparison.continuation_guess

    def recording(solution, condition, *args, **kwargs):
        calls.append((Path(solution), condition.speed))
        return real(solution, condition, *args, **kwargs)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(sweep_comparison, "continuation_guess", recording)
        result = compare_sweep("malinois", SPEEDS, out=out, **OPTIONS)
    return out, result, calls


def _no_solving(patch):
    """Make any solve or re-solve fail the test."""

    def fail(task):
        raise AssertionError(f"solved {task}")

    patch.setattr("quadgym.optim.multistart.run_job", fail)
    patch.setattr("quadgym.optim.polish.run_polish", fail)


def test_the_table_has_a_row_per_speed_and_a_column_set_per_method(run):
    out, result, _ = run
    rows = list(csv.DictReader((out / "sweep_comparison.csv").open()))
    expected = ["speed", "stride_length", "reference_cost_of_transport"]
    expected += [f"{m}_{c}" for m in METHODS for c in METHOD_COLUMNS]
    assert list(rows[0]) == [*expected, "policy_cost_of_transport"]
    assert [float(r["speed"]) for r in rows] == list(SPEEDS)
    markdown = (out / "sweep_comparison.md").read_text().splitlines()
    assert markdown[0] == "| " + " | ".join(rows[0]) + " |" and len(markdown) >= 4
    assert (out / "sweep_comparison.png").stat().st_size > 10_000
    slow, fast = result.rows
    # the preset's policy proposes at U'_H 1.0, the general proposer at 1.5 (outside the
    # preset's policy's trained speeds): a policy applies at both
    assert slow["policy_guesses"] == fast["policy_guesses"] == 2
    assert math.isfinite(slow["policy_cost_of_transport"])
    assert result.notes == solve_totals(result.rows)  # the sums of solves, no method missing
    assert [line[2:] for line in markdown[-len(result.notes) :]] == result.notes
    for row in result.rows:
        assert row["random_guesses"] == 2 and row["random_k_guesses"] == 2
        assert row["continuation_guesses"] == 2 and row["templates_guesses"] == 2
        costs = [row[f"{m}_polished_cost_of_transport"] for m in METHODS]
        assert row["reference_cost_of_transport"] == np.nanmin(costs)  # the best of all
        for method in METHODS:  # reached: its polished best within 1 % of the reference
            if math.isfinite(row[f"{method}_guesses_to_reference"]):
                assert row[f"{method}_polished_cost_of_transport"] <= (
                    row["reference_cost_of_transport"] * 1.01
                )
                assert 1 <= row[f"{method}_guesses_to_reference"] <= row[f"{method}_guesses"]
                assert row[f"{method}_seconds_to_reference"] > 0
        assert any(row[f"{m}_guesses_to_reference"] >= 1 for m in METHODS)


def test_continuation_sweeps_up_from_the_speed_below_then_down_from_the_one_above(run):
    out, _, calls = run
    assert continuation_seeds(5, True) == [0, 2, 4] and continuation_seeds(5, False) == [1, 3]
    (up, to_fast), (down, to_slow) = calls  # one warm guess each way
    assert (to_fast, to_slow) == SPEEDS[::-1]
    assert up.relative_to(out / "conditions" / KEYS[0] / "continuation").parts[0] == "polished"
    assert down.relative_to(out / "conditions" / KEYS[1] / "continuation").parts[0] == "polished"
    guesses = {
        key: [
            json.loads(p.read_text())["guess"]
            for p in sorted((out / "conditions" / key / "continuation" / "solves").glob("*.json"))
        ]
        for key in KEYS
    }
    # the lowest speed starts the upward sweep, the highest the downward one, from random guesses
    assert guesses == {KEYS[0]: ["random", "given"], KEYS[1]: ["given", "random"]}


def test_a_rerun_solves_nothing(run, monkeypatch):
    out, result, _ = run
    before = _files(out)
    _no_solving(monkeypatch)
    again = compare_sweep("malinois", SPEEDS, out=out, **OPTIONS)
    assert _files(out) == before
    _equal_rows(result.rows, again.rows, skip=())


def _rerun_without(out: Path, fresh: Path, method: str, **kwargs):
    """The comparison in ``out`` copied to ``fresh`` without ``method``'s stores and run again
    there with ``kwargs``: (fresh, its result, the jobs it solved in order)."""
    shutil.copytree(out, fresh)
    for key in KEYS:
        shutil.rmtree(fresh / "conditions" / key / method)
    solved = []

    def recording(job):
        solved.append(job)
        return run_job(job)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("quadgym.optim.multistart.run_job", recording)
        result = compare_sweep("malinois", SPEEDS, out=fresh, **kwargs, **OPTIONS)
    return fresh, result, solved


def test_a_stored_random_study_is_read_and_only_its_missing_seeds_solved(run, tmp_path):
    out, result, _ = run
    study = tmp_path / "study"  # a quadgym sweep folder holding seed 0 of each speed
    spec = SweepSpec(
        grid(["malinois"], SPEEDS),
        guesses=1,
        settings=SETTINGS,
        polish=1,
        polish_intervals=SIZE["polish_intervals"],
        tolerances=TOLERANCES,
    )
    study.mkdir()
    (study / "sweep.json").write_text(json.dumps(spec.as_dict()))
    for key in KEYS:
        shutil.copytree(out / "conditions" / key / "random", study / "conditions" / key)
        for path in (study / "conditions" / key).glob("*/guess_000001.*"):
            path.unlink()
    # the other methods stored, the random side not
    fresh, again, jobs = _rerun_without(out, tmp_path / "comparison", "random", reference=study)
    assert again.reused == [1, 1]
    assert [(Path(j.store).parent.name, j.seed) for j in jobs] == [
        ("U1.000_c1D3.0e-03", 1),
        ("U1.500_c1D3.0e-03", 1),
    ]
    for key in KEYS:
        name = "solves/guess_000000.json"
        copied = fresh / "conditions" / key / "random" / name
        assert copied.read_bytes() == (study / "conditions" / key / name).read_bytes()
    _equal_rows(result.rows, again.rows)


def test_several_policies_propose_in_a_store_of_their_own(run, tmp_path):
    """With a second policy the policy store solves the first's proposals and then the
    second's mean pattern; a store of the first alone refuses to be resumed by both."""
    from quadgym.morphology import PRESETS
    from quadgym.train.compare import proposer_warm_starts
    from quadgym.train.policies import POLICIES

    out, _, _ = run
    both = [POLICIES / "malinois", POLICIES / "malinois-clone-asymmetric"]
    stored = tmp_path / "stored"
    shutil.copytree(out, stored)
    with pytest.MonkeyPatch.context() as patch, pytest.raises(ValueError, match="different run"):
        _no_solving(patch)
        compare_sweep("malinois", SPEEDS, out=stored, policy=both, **OPTIONS)
    fresh, again, jobs = _rerun_without(out, tmp_path / "fresh", "policy", policy=both)
    warm = [
        (Path(j.store).parent.name, j.seed, j.guess) for j in jobs if j.store.endswith("policy")
    ]
    assert [(speed, seed) for speed, seed, _ in warm] == [
        ("U1.000_c1D3.0e-03", 0),
        ("U1.000_c1D3.0e-03", 1),
    ]
    case = PRESETS["malinois"]
    expected = proposer_warm_starts(both, case.morphology, case.condition(SPEEDS[0]), 2)
    for (_, _, guess), proposal in zip(warm, expected.proposals, strict=True):
        np.testing.assert_array_equal(guess.states, proposal.guess.states)
    run_json = json.loads((fresh / "conditions" / KEYS[0] / "policy" / "run.json").read_text())
    assert run_json["policy"] == [str(p) for p in both]
    info = json.loads((fresh / "conditions" / KEYS[0] / "policy" / "policy.json").read_text())
    assert info["sources"] == [str(p) for p in both]
    assert again.rows[1]["policy_guesses"] == 0  # the first policy does not apply at 1.5


def test_a_study_of_other_settings_is_refused(run, tmp_path):
    from quadgym.train.reference_study import reuse_study

    out, _, _ = run
    study = tmp_path / "study"
    shutil.copytree(out / "conditions" / KEYS[0] / "random", study / "conditions" / KEYS[0])
    point = grid(["malinois"], SPEEDS[:1])[0]
    job = SweepSpec((point,), settings=SETTINGS, tolerances=Tolerances()).job(point, tmp_path)
    with pytest.raises(ValueError, match="not a quadgym sweep folder"):
        reuse_study(study, KEYS[0], job, range(2), 8)
    (study / "sweep.json").write_text("{}")
    with pytest.raises(ValueError, match="solved with another tolerances than this comparison"):
        reuse_study(study, KEYS[0], job, range(2), 8)
    earlier = json.loads((study / "conditions" / KEYS[0] / "run.json").read_text())
    earlier["tolerances"] = asdict(Tolerances())
    del earlier["formulation"]  # as written before the field existed
    (study / "conditions" / KEYS[0] / "run.json").write_text(json.dumps(earlier))
    with pytest.raises(ValueError, match="another formulation .*another NLP formulation"):
        reuse_study(study, KEYS[0], job, range(2), 8)
    assert reuse_study(study, "malinois/U9.000_c1D3.0e-03", job, range(2), 8) == 0


def test_the_count_also_checks_the_solves_polishing_takes_below_every_valid_one():
    reach = ["reach 1.25e-03 > 1e-03"]
    records = [
        solve_record(0, 0.50, seconds=1.0),
        solve_record(1, 0.47, valid=False, reasons=reach, seconds=2.0),  # below seed 0
        solve_record(2, 0.48, valid=False, reasons=["mesh_error 2e-03 > 1e-03"], seconds=3.0),
        solve_record(3, 0.46, valid=False, reasons=[*reach, "constraint 1e-02 > 1e-05"]),
        solve_record(4, 0.49, seconds=4.0),  # above seed 2, polishable: not a new best
    ]
    polished = {0: solve_record(0, 0.49, polished_from=0.5)}
    assert next_to_polish(records, polished, 0.47) == 1
    polished[1] = solve_record(1, 0.49, valid=False, reasons=reach, polished_from=0.47)
    assert next_to_polish(records, polished, 0.47) == 2  # seed 3 fails what no re-solve cures
    polished[2] = solve_record(2, 0.474, polished_from=0.48)
    cells = method_at_speed(records, polished, 0.47)
    assert (cells.guesses_to_reference, cells.seconds_to_reference) == (3.0, 6.0)
    polished[1] = solve_record(1, 0.4705, polished_from=0.47)
    cells = method_at_speed(records, polished, 0.4705)
    assert (cells.guesses_to_reference, cells.seconds_to_reference) == (2.0, 3.0)


def test_solves_count_until_the_best_so_far_polished_is_within_one_percent():
    records = [
        solve_record(0, 0.50, seconds=1.0),
        solve_record(1, 0.45, valid=False, reasons=["solver: Infeasible"], seconds=2.0),
        solve_record(2, 0.42, seconds=3.0),
        solve_record(3, 0.43, seconds=4.0),  # no better than seed 2: never polished
        solve_record(4, 0.40, seconds=5.0),
    ]
    polished = {s: solve_record(s, c, polished_from=0.5) for s, c in ((0, 0.49), (2, 0.41))}
    assert next_to_polish(records, {}, 0.404) == 0
    assert next_to_polish(records, {0: polished[0]}, 0.404) == 2
    assert next_to_polish(records, polished, 0.404) == 4  # 0.41 > 1.01 x 0.404
    assert next_to_polish(records, polished, 0.406) is None  # 0.41 <= 1.01 x 0.406
    cells = method_at_speed(records, polished, 0.406)
    assert (cells.guesses_to_reference, cells.seconds_to_reference) == (3.0, 6.0)
    assert cells.polished_cost_of_transport == 0.41 and cells.valid_guesses == 4
    polished[4] = solve_record(4, 0.404, polished_from=0.40)
    cells = method_at_speed(records, polished, 0.404)
    assert (cells.guesses_to_reference, cells.seconds_to_reference) == (5.0, 15.0)
    assert cells.polished_gait == "walk" and cells.polished_pair_lag == 0.25
    none = method_at_speed([solve_record(0, 0.5, valid=False)], {}, math.inf)
    assert none.polished_gait == "none" and math.isnan(none.guesses_to_reference)


def test_a_neighbour_stride_is_stretched_to_the_new_stride_length():
    trot = load_trajectory(TROT)
    condition = Condition(speed=1.5, stride_length=2 * trot.condition.stride_length)
    longer = stretched(trot, condition)
    assert longer.condition == condition and longer.distance == pytest.approx(2 * trot.distance)
    np.testing.assert_array_equal(longer.foot, 2 * trot.foot)
    np.testing.assert_array_equal(longer.force, trot.force)
    np.testing.assert_array_equal(longer.trunk[:, [1, 2, 4, 5]], trot.trunk[:, [1, 2, 4, 5]])
    assert_conventions(guess_from_trajectory(longer), condition.stride_length)


def test_the_templates_best_suited_to_a_speed_come_first():
    pytest.importorskip("mujoco")
    from quadgym.envs.gait_templates import GAIT_TEMPLATES
    from quadgym.train.templates import suited_templates

    case = preset("malinois")
    slow, fast = (suited_templates(case.morphology, case.condition(u)) for u in (0.3, 2.8))
    assert slow[0] == "singlefoot_walk" and fast[:3] == ["trot", "transverse_gallop", "bound"]
    assert sorted(slow) == sorted(fast) == sorted(GAIT_TEMPLATES)
    assert slow[-2:] == fast[-2:] == ["pace", "rotary_gallop"]  # relabelled twins last


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"speeds": [0.3, -1.0]}, r"speeds \(U'_H\) must lie in \(0.0, 10.0\], got -1.0"),
        ({"speeds": [0.3, 0.3]}, "speeds must be distinct"),
        ({"speeds": []}, "speeds must hold at least one"),
        ({"random": 2, "warm": 3}, r"warm must lie in \[1, random\] = \[1, 2\]"),
        ({"polish": 0}, "polish must be an integer >= 1, got 0"),
        ({"reference": "nowhere"}, "reference nowhere is not a quadgym sweep folder"),
        (
            {"policy": ["a", "b"], "random": 2, "warm": 1},
            r"warm \(K\) must be at least the number of policies, 2, got 1",
        ),
    ],
)
def test_bad_input_names_the_parameter_and_its_range(tmp_path, kwargs, message):
    with pytest.raises(ValueError, match=message):
        compare_sweep(**{"out": tmp_path, "progress": False, **kwargs})
    assert not any(tmp_path.iterdir())  # refused before anything is solved


def test_the_command_refuses_one_condition_flags_with_speeds(capsys):
    from quadgym.app.cli import main

    for extra, flag in ((["--speed", "1.0"], "--speed"), (["--stride", "2"], "--stride")):
        with pytest.raises(SystemExit):
            main(["compare", "--preset", "malinois", "--speeds", "0.3:2.8:0.25", *extra])
        assert f"{flag} applies to one condition" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["compare", "--preset", "malinois", "--reference", "runs/x"])
    assert "--reference needs --speeds" in capsys.readouterr().err


def test_the_files_are_written_when_no_method_has_a_valid_solve(tmp_path):
    from quadgym.train.sweep_table import MethodAtSpeed, sweep_rows, write_sweep_comparison

    empty = {m: MethodAtSpeed(guesses=1, polished_gait="none") for m in METHODS[:2]}
    rows = sweep_rows([1.0, 1.5], [2.4, 3.08], [math.inf, math.inf], [empty, {}], [math.nan] * 2)
    write_sweep_comparison(tmp_path, rows, ["policy not available at U'_H = 1.5: no policy"])
    assert math.isnan(rows[0]["reference_cost_of_transport"])
    assert rows[1]["random_polished_gait"] == "not available"
    table = (tmp_path / "sweep_comparison.md").read_text()
    dash = "\u2013"  # a missing value
    assert f"\n| 1 | 2.4 | {dash} | 1 | 0 | {dash} | none | {' | '.join([dash] * 5)} |" in table
    assert table.endswith("- policy not available at U'_H = 1.5: no policy\n")
    assert (tmp_path / "sweep_comparison.png").stat().st_size > 10_000


def test_the_notes_sum_solves_to_within_one_percent_and_bound_the_speeds_missed():
    from quadgym.train.sweep_table import MethodAtSpeed, sweep_rows

    def cells(count, guesses):
        return MethodAtSpeed(guesses=guesses, guesses_to_reference=count)

    nan = math.nan
    results = [
        {"random": cells(7, 100), "policy": cells(1, 5), "templates": cells(nan, 5)},
        {"random": cells(nan, 100), "policy": cells(2, 5), "templates": cells(1, 5)},
    ]
    rows = sweep_rows([1.0, 1.5], [2.4, 3.08], [0.4, 0.45], results, [nan, nan])
    notes = solve_totals(rows)
    assert notes == [
        "random: within 1 % at 1 of 2 speeds in 7 solves; at least 108 to reach every speed "
        "(each speed missed counted as its solves + 1)",
        "policy: within 1 % at 2 of 2 speeds in 3 solves",
        "templates: within 1 % at 1 of 2 speeds in 1 solve; at least 7 to reach every speed "
        "(each speed missed counted as its solves + 1)",
        "random multistart needed at least 36.0x the solves of policy to come within 1 % at "
        "every speed",
    ]
    results[1]["random"] = cells(5, 100)
    rows = sweep_rows([1.0, 1.5], [2.4, 3.08], [0.4, 0.45], results, [nan, nan])
    assert solve_totals(rows)[-1] == (
        "random multistart needed 4.0x the solves of policy to come within 1 % at every speed"
    )
