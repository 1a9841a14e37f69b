"""Warm-start against random-multistart comparison: bookkeeping, files, a tiny real run."""

import csv
import json
import math
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
from solve_records import gait_summary, solve_record
from test_gait import make_stride

from quadgym.morphology import Condition, Morphology
from quadgym.optim.guess import guess_from_trajectory
from quadgym.optim.job import Job
from quadgym.optim.polish import POLISH_INTERVALS
from quadgym.optim.solution_file import load_trajectory
from quadgym.optim.solve import SolverSettings
from quadgym.optim.store import ResultStore
from quadgym.optim.summary import Summary
from quadgym.optim.validate import Tolerances
from quadgym.train.compare import COLUMNS, MethodResult, anytime, compare, give_way
from quadgym.train.evaluate import PolicyRollout
from quadgym.train.propose import Proposal, stride_windows

TROT = Path(__file__).parent / "data" / "labrador_trot.npz"


def _record(seed, cost, valid=True, seconds=2.0):
    return solve_record(seed, cost, valid=valid, seconds=seconds)


def test_anytime_is_the_running_best_valid_cost_in_seed_order():
    records = [_record(2, 0.5), _record(0, 0.7), _record(1, 0.4, valid=False), _record(3, 0.45)]
    best, seconds = anytime(records)
    np.testing.assert_array_equal(best, [0.7, 0.7, 0.5, 0.45])
    np.testing.assert_array_equal(seconds, [2.0, 4.0, 6.0, 8.0])
    assert math.isinf(anytime([_record(0, 0.3, valid=False)])[0][0])


def test_give_way_displaces_the_nearest_pattern_but_never_the_first():
    """Hand-made footfalls (touchdown phases of LH, RH, LF, RF)."""
    from types import SimpleNamespace

    def proposals(*touchdowns):
        return [SimpleNamespace(stride=make_stride(t)) for t in touchdowns]

    own = proposals(
        (0.0, 0.5, 0.25, 0.75),  # singlefoot: the policy's mean pattern at the condition
        (0.0, 0.5, 0.5, 0.0),  # trot
        (0.0, 0.3, 0.3, 0.6),  # asymmetric
        (0.0, 0.5, 0.3, 0.8),  # a singlefoot 0.05 later in the forelimbs
    )
    near_first = proposals((0.0, 0.5, 0.26, 0.76))
    assert give_way(own, near_first, 4) == [0, 1, 2]  # the first stays, though nearest
    assert give_way(own, near_first, 5) == [0, 1, 2, 3]  # room for every proposal
    assert give_way(own, near_first + proposals((0.0, 0.31, 0.3, 0.61)), 4) == [0, 1]
    assert give_way(own, near_first + proposals((0.0, 0.49, 0.5, 0.99)), 4) == [0, 2]
    stuck = make_stride((0.0, 0.5, 0.25, 0.75))
    stuck.force[:, 1] = 0.5  # RH never lifts off: no pattern to compare
    assert give_way(own, [SimpleNamespace(stride=stuck)], 4) == [0, 1, 2]  # the last goes


def test_stride_windows_start_at_left_hind_touchdowns():
    trot = load_trajectory(TROT)
    two = np.concatenate([trot.time[:-1], trot.time + 1.0])
    force = np.concatenate([trot.force[:-1], trot.force])
    t_on = trot.time[np.argmax(trot.force[:, 0] > 0.01)]
    from quadgym.trajectory import Trajectory

    rollout = Trajectory(
        two,
        np.concatenate([trot.trunk[:-1], trot.trunk + [trot.distance, 0, 0, 0, 0, 0]]),
        force,
        np.concatenate([trot.foot[:-1], trot.foot + trot.distance]),
        trot.morphology,
        trot.condition,
    )
    (start,) = stride_windows(rollout, skip=0.0)  # the second window runs past the end
    assert start == pytest.approx(t_on, abs=1e-2)
    assert stride_windows(rollout, skip=0.5) == []


def _trot_proposal_and_job(store, mesh, tolerances):
    """A proposal of the stored Labrador trot and a job at its condition on a small mesh."""
    trot = load_trajectory(TROT)
    summary = PolicyRollout(100, False, 2, 0.9, 1.0, "trot", (0.5,) * 4, (0.5, 0.5, 0.5))
    proposal = Proposal(guess_from_trajectory(trot), trot, summary, seed=0, start=0.0)
    job = Job(
        trot.morphology,
        trot.condition,
        seed=0,
        store=str(store),
        settings=SolverSettings().with_mesh(mesh),
        tolerances=tolerances,
    )
    return proposal, job


def test_compare_writes_the_table_and_the_anytime_plot(tmp_path):
    proposal, job = _trot_proposal_and_job(
        tmp_path / "x",
        (6, 6, 8, 10),
        Tolerances(mesh_error=1e-2, cost_gap=5e-2),  # coarse mesh
    )
    results = compare(
        job,
        [proposal],
        random=2,
        out=tmp_path,
        progress=False,
        policy_cot=0.9,
        polish=1,
        polish_intervals=12,
    )
    rows = list(csv.DictReader((tmp_path / "comparison.csv").open()))
    assert [r["method"] for r in rows] == ["random multistart (2)", "policy warm starts (1)"]
    assert int(rows[0]["guesses"]) == 2 and int(rows[1]["guesses"]) == 1
    assert list(rows[0]) == [f.name for f in fields(MethodResult)]
    assert (tmp_path / "anytime.png").stat().st_size > 10_000
    assert "| policy warm starts (1) |" in (tmp_path / "comparison.md").read_text()
    assert results[1].policy_cost_of_transport == 0.9
    # each method's best solve re-solved on a finer mesh, stored under polished/
    assert (tmp_path / "random" / "polished").is_dir() and (tmp_path / "warm" / "polished").is_dir()
    # each store's summary counts every solve and re-solve it holds, the count's too
    for name, guesses in (("random", 2), ("warm", 1)):
        summary = json.loads((tmp_path / name / "summary.json").read_text())
        assert summary["guesses"] == guesses
        assert summary["polished"] == len(ResultStore(tmp_path / name).polished.completed()) > 0
    legend = (tmp_path / "comparison.md").read_text().split("Columns:")[1]
    assert list(COLUMNS) == [f.name for f in fields(MethodResult)]
    for field in fields(MethodResult):
        assert f"- `{field.name}`: " in legend
    for r in results:
        if r.valid_guesses and math.isfinite(r.polished_cost_of_transport):
            assert r.polished_cost_of_transport == pytest.approx(r.cost_of_transport, rel=0.1)
    header = (tmp_path / "comparison.md").read_text().splitlines()[0]
    assert header == "| " + " | ".join(rows[0]) + " |"
    best = min(r.cost_of_transport for r in results if r.valid_guesses)
    for r in results:
        if r.valid_guesses and r.cost_of_transport <= best * 1.01:
            assert r.guesses_to_best >= 1 and r.seconds_to_best > 0
    # resuming solves nothing new
    again = compare(
        job,
        [proposal],
        random=2,
        out=tmp_path,
        progress=False,
        policy_cot=0.9,
        polish=1,
        polish_intervals=12,
    )
    assert [r.cost_of_transport for r in again] == [r.cost_of_transport for r in results]


def test_compare_and_evaluate_name_a_missing_policy(capsys, tmp_path):
    from quadgym.app.cli import main

    with pytest.raises(SystemExit):
        main(["evaluate", "--preset", "ridgeback_mix", "--out", str(tmp_path / "e")])
    err = capsys.readouterr().err
    assert "no policy shipped for preset 'ridgeback_mix'" in err
    assert "shipped: ['dalmatian', 'labrador', 'malinois']" in err
    args = ["compare", "--random", "1", "--warm", "1", "--policy", str(tmp_path / "none")]
    with pytest.raises(SystemExit):
        main([*args, "--out", str(tmp_path / "c"), "--no-progress"])
    assert "none is no policy folder: it lacks policy.zip" in capsys.readouterr().err
    shipped = str(Path(__file__).parents[1] / "train" / "policies" / "labrador")
    args = ["compare", "--random", "1", "--warm", "2", "--policy", shipped, str(tmp_path / "no")]
    with pytest.raises(SystemExit):  # a second policy is checked as the first
        main([*args, "--out", str(tmp_path / "c2"), "--no-progress"])
    assert "no is no policy folder: it lacks policy.zip" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["compare", "--random", "0"])
    assert "quadgym compare: error: random must be an integer >= 1" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["compare", "--polish-intervals", "1"])
    assert "polish_intervals must be an integer >= 2, got 1" in capsys.readouterr().err


def test_env_at_pins_a_speed_conditioned_env_to_the_condition():
    pytest.importorskip("mujoco")
    from quadgym.morphology import preset
    from quadgym.train.evaluate import env_at

    case = preset("malinois")
    kwargs = {"speed_range": [0.4, 1.2], "healthy_reward": 3.0}
    expected = case.condition(0.6, force_rate_coefficient_dalmatian=1e-2)
    env = env_at("quadgym/Footfall-Malinois-v0", kwargs, case.morphology, expected)
    for seed in (0, 1):
        obs, _ = env.reset(seed=seed)
        got = env.unwrapped.condition
        assert obs[-1] == 0.6 and got.stride_length == expected.stride_length
        assert got.force_rate_coefficient(case.morphology) == pytest.approx(
            expected.force_rate_coefficient(case.morphology), rel=1e-12
        )  # c'_1D 1e-2, not the default 3e-3
    fixed = env_at("quadgym/Footfall-Dalmatian-v0", {}, case.morphology, case.condition(0.6))
    assert fixed.reset(seed=0)[0].shape == (41,) and fixed.unwrapped.condition.speed == 0.6
    with pytest.raises(ValueError, match=r"outside the policy's trained speed_range \[0.4, 1.2\]"):
        env_at("quadgym/Footfall-Malinois-v0", kwargs, case.morphology, case.condition(1.5))


def test_compare_writes_its_outputs_when_no_solve_is_valid(tmp_path):
    proposal, job = _trot_proposal_and_job(
        tmp_path / "x",
        (4, 4, 4, 4),
        Tolerances(constraint=1e-300),  # nothing passes
    )
    results = compare(job, [proposal], random=1, out=tmp_path, progress=False, policy_cot=0.9)
    assert [r.valid_guesses for r in results] == [0, 0]
    assert (tmp_path / "anytime.png").stat().st_size > 1_000
    assert "| policy warm starts (1) |" in (tmp_path / "comparison.md").read_text()


def test_compare_warm_starts_runs_the_shipped_policy_through_the_library(tmp_path):
    pytest.importorskip("stable_baselines3")
    from quadgym.train.compare import compare_warm_starts

    comparison = compare_warm_starts(
        "labrador",
        random=1,
        warm=1,
        polish=0,
        out=tmp_path,
        jobs=1,
        settings=SolverSettings().with_mesh((6, 6, 8, 10)),
        tolerances=Tolerances(mesh_error=1e-2),
        progress=False,
    )
    assert [r.guesses for r in comparison.results] == [1, 1]
    assert comparison.policy.name == "labrador" and len(comparison.proposal_gaits) == 1
    assert math.isfinite(comparison.policy_cost_of_transport)
    assert comparison.table().startswith("| method |")
    assert (tmp_path / "anytime.png").is_file()


def test_the_count_to_the_reference_is_taken_on_the_polishing_mesh(tmp_path):
    """Solves until a method's running best, re-solved, is within 1 % of the lowest re-solve
    of either method: random reaches it at its 4th solve (its re-solve 0.395 against warm's
    0.392), warm at its 2nd; every running best is re-solved already, so nothing is solved."""
    from quadgym.train.compare import _counted

    methods = []
    for name, costs, refined in (
        ("random", [0.50, 0.45, 0.46, 0.40], {0: 0.49, 1: 0.44, 3: 0.395}),
        ("warm", [0.42, 0.39], {0: 0.40, 1: 0.392}),
    ):
        store = ResultStore(tmp_path / name)
        records = [solve_record(seed, cost, seconds=2.0) for seed, cost in enumerate(costs)]
        for record in records:
            store.write(record)
        for seed, cost in refined.items():
            ResultStore(tmp_path / name).polished.write(
                solve_record(seed, cost, intervals=48, polished_from=costs[seed])
            )
        methods.append(
            (
                Job(Morphology(0.6, 0.9, 0.8), Condition(0.5, 1.72), seed=0, store=str(store.root)),
                records,
            )
        )
    blank = MethodResult("m", 0, 0, math.nan, "none", *[math.nan] * 5)
    random, warm = _counted([blank, blank], methods, intervals=48, jobs=1)
    assert (random.guesses_to_reference, random.seconds_to_reference) == (4.0, 8.0)
    assert (warm.guesses_to_reference, warm.seconds_to_reference) == (2.0, 4.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"random": 0}, "random must be an integer >= 1, got 0"),
        ({"warm": 1.5}, "warm must be an integer >= 1, got 1.5"),
        ({"morphology": Morphology(0.6, 0.9, 0.8)}, "condition is required with a custom"),
        (
            {"morphology": Morphology(0.45, 0.9, 0.8), "condition": Condition(0.5, 1.72)},
            r"fore_mass m'_F = 0.45 is outside the policy's trained fore_mass_range",
        ),
        (
            {"policy": ["a", "b"], "warm": 1},
            r"warm \(K\) must be at least the number of policies, 2, got 1",
        ),
    ],
)
def test_compare_warm_starts_refuses_bad_arguments(tmp_path, kwargs, message):
    from quadgym.train.compare import compare_warm_starts

    with pytest.raises(ValueError, match=message):
        compare_warm_starts(**{"out": tmp_path, "progress": False, **kwargs})


def test_comparison_files_take_a_best_solve_without_lags(tmp_path):
    """A best solve whose gait readout has no lags (NaN) is written, not a crash."""
    from quadgym.train.compare import _summarise, _write

    lagless = solve_record(0, 0.5, gait=gait_summary(hind_lag=None, pair_lag=None, fore_lag=None))
    rows = [_summarise("random multistart (1)", [lagless], 0.5, math.nan)]
    rows.append(_summarise("policy warm starts (1)", [_record(0, 0.6)], 0.5, 0.7))
    _write(tmp_path, rows, [lagless], [_record(0, 0.6)])
    table = (tmp_path / "comparison.md").read_text().splitlines()
    assert table[2].startswith(
        "| random multistart (1) | 1 | 1 | 0.5 | walk | \u2013 | \u2013 | \u2013 | 1 |"
    )
    with (tmp_path / "comparison.csv").open() as fh:
        assert [r["pair_lag"] for r in csv.DictReader(fh)] == ["nan", "0.25"]


def _stand_in_comparison(out, valid, polished):
    """A :class:`Comparison` in ``out`` whose methods have ``valid`` valid solves and
    ``polished`` re-solves each, as the command reads it."""
    from quadgym.train.compare import Comparison

    results = []
    for name, v, n in zip(("random", "warm"), valid, polished, strict=True):
        (out / name).mkdir(parents=True)
        summary = Summary(guesses=3, valid_guesses=v, polished=n)
        (out / name / "summary.json").write_text(json.dumps(summary.to_dict()))
        results.append(MethodResult(f"{name} (3)", 3, v, math.nan, "none", *[math.nan] * 5))
    (out / "comparison.md").write_text("| method |\n")
    return Comparison(results, Path("policy"), math.nan, "none", [], out)


@pytest.mark.parametrize(
    ("valid", "code"), [((2, 0), 0), ((0, 0), 1)], ids=["one-method-finds-none", "none-finds"]
)
def test_the_compare_command_says_what_it_re_solved_and_why_it_fails(
    valid, code, monkeypatch, tmp_path, capsys
):
    """A method without a valid solve is a result (exit 0, named); no valid solve at all is
    no comparison (exit 1, saying so); the re-solves are counted from the stores."""
    import quadgym.train.compare
    from quadgym.app.cli import main

    calls = []

    def stand_in(morphology, condition, **kwargs):
        calls.append((morphology, condition, kwargs))
        return _stand_in_comparison(kwargs["out"], valid, (3, 2))

    monkeypatch.setattr(quadgym.train.compare, "compare_warm_starts", stand_in)
    argv = ["compare", "--polish", "1", "--out", str(tmp_path / "c"), "--no-progress"]
    assert main(argv) == code
    out, err = capsys.readouterr()
    assert out.startswith("dalmatian: ")  # the default preset, as solve's
    assert calls[0][2]["random"] == 8 and calls[0][2]["polish"] == 1
    mesh = f"{POLISH_INTERVALS}-interval mesh"
    assert f"re-solved on the {mesh}: random (3) 3, warm (3) 2 (--polish 1 best of each" in out
    assert "warm (3): no valid solve" in out
    if code:
        assert (
            err.startswith("quadgym compare: no method found a valid solve")
            and err.count("\n") == 1
        )
    else:
        assert err == ""
