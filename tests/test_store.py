"""The results store (atomic, kill-safe records) and the multistart summary built from it."""

import json
import math
import shutil
from dataclasses import replace
from pathlib import Path

import pytest
from solve_records import solve_record

from quadgym import Condition, Morphology, preset
from quadgym.optim.job import Job
from quadgym.optim.multistart import multistart
from quadgym.optim.record import Entry, finite
from quadgym.optim.store import (
    COMPARISON,
    CONDITIONS,
    LOOP,
    SINGLE_RUN,
    SPEED_COMPARISON,
    SWEEP,
    ResultStore,
    RunDescription,
    atomic_write,
    condition_folder,
    condition_key,
)
from quadgym.optim.summary import CostSpread, MethodSummary, Summary, gait_table, summarise

#: A labrador store as the code before format versions wrote it (2 guesses, 1 polished).
FORMAT1 = Path(__file__).parent / "data" / "format1"


def files_in(folder):
    return sorted(p.name for p in folder.iterdir())


# -- atomic_write ------------------------------------------------------------------------------
def test_atomic_write_creates_folder_and_leaves_no_temp_files(tmp_path):
    path = tmp_path / "deep" / "er" / "out.txt"
    atomic_write(path, lambda tmp: tmp.write_text("hello"))
    assert path.read_text() == "hello"
    assert files_in(path.parent) == ["out.txt"]


def test_atomic_write_replaces_old_content(tmp_path):
    path = tmp_path / "out.txt"
    path.write_text("old")
    atomic_write(path, lambda tmp: tmp.write_text("new"))
    assert path.read_text() == "new"
    assert files_in(tmp_path) == ["out.txt"]


def test_atomic_write_writes_beside_the_target(tmp_path):
    seen = []

    def write(tmp):
        seen.append(tmp)
        tmp.write_text("x")

    atomic_write(tmp_path / "out.txt", write)
    assert seen[0].parent == tmp_path  # same folder, so the rename is atomic
    assert seen[0].name.startswith(".out.txt.") and seen[0].name.endswith(".tmp")


def test_failing_write_keeps_the_old_file_and_leaves_no_partial_file(tmp_path):
    path = tmp_path / "out.txt"
    path.write_text("old")

    def write(tmp):
        tmp.write_text("partial")
        raise RuntimeError("killed mid-write")

    with pytest.raises(RuntimeError, match="killed mid-write"):
        atomic_write(path, write)
    assert path.read_text() == "old"
    assert files_in(tmp_path) == ["out.txt"]


def test_failing_first_write_leaves_nothing(tmp_path):
    def write(tmp):
        tmp.write_text("partial")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        atomic_write(tmp_path / "out.txt", write)
    assert files_in(tmp_path) == []


# -- records -----------------------------------------------------------------------------------
def test_write_and_read_records(tmp_path):
    store = ResultStore(tmp_path / "run")
    assert store.completed() == set()  # no folder yet
    assert store.records() == []
    for seed in (7, 0, 42):
        store.write(solve_record(seed, 0.3, valid=seed % 2 == 0))
    assert store.completed() == {0, 7, 42}
    assert [(r.seed, r.valid) for r in store.records()] == [(0, True), (7, False), (42, True)]
    assert store.record_path(42) == tmp_path / "run" / "solves" / "guess_000042.json"
    assert store.solution_path(42) == tmp_path / "run" / "solves" / "guess_000042.npz"
    assert files_in(store.solves) == ["guess_000000.json", "guess_000007.json", "guess_000042.json"]


def test_completed_ignores_solutions_and_temp_files(tmp_path):
    store = ResultStore(tmp_path)
    store.write(solve_record(3, 0.3))
    # A solve killed after its .npz but before its .json, and a temp file left by a kill.
    store.solution_path(5).write_bytes(b"npz")
    (store.solves / ".guess_000006.json.abc123.tmp").write_text("{")
    assert store.completed() == {3}
    assert store.records() == [solve_record(3, 0.3)]


def test_non_finite_numbers_are_stored_as_null(tmp_path):
    store = ResultStore(tmp_path)
    data = {
        "cost": math.nan,
        "parts": [1.5, math.inf, (-math.inf, 2)],
        "nested": {"x": math.nan},
        "ok": 0.25,
        "n": 3,
        "flag": True,
        "none": None,
    }
    store.write_json(store.record_path(1), data)
    text = store.record_path(1).read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text) == {
        "cost": None,
        "parts": [1.5, None, [None, 2]],
        "nested": {"x": None},
        "ok": 0.25,
        "n": 3,
        "flag": True,
        "none": None,
    }
    assert data["cost"] != data["cost"]  # the caller's dict is not modified


DALMATIAN = preset("dalmatian")


def _job(root, **changes):
    return Job(DALMATIAN.morphology, DALMATIAN.condition(**changes), 0, str(root))


def test_check_run_stores_the_first_run_and_accepts_it_again(tmp_path):
    store = ResultStore(tmp_path / "run")
    run = RunDescription.of(_job(store.root), method="loop", round=0)
    assert store.run is None
    store.check_run(run)
    stored = json.loads((tmp_path / "run" / "run.json").read_text())
    assert stored == run.to_dict()
    assert (stored["method"], stored["condition"]["speed"]) == ("loop", 0.39)
    assert store.run == run  # read back typed
    store.check_run(run)  # a resumed run
    ResultStore(tmp_path / "run").check_run(
        RunDescription.of(_job(store.root)).with_method(method="loop", round=0)
    )


def test_check_run_refuses_a_different_run(tmp_path):
    store = ResultStore(tmp_path)
    run = RunDescription.of(_job(tmp_path))
    store.check_run(run)
    other = RunDescription.of(_job(tmp_path, speed=1.15))
    assert store.differing(other) == ["condition"]
    with pytest.raises(ValueError, match=r"holds a different run \(differing in condition;"):
        store.check_run(other)
    assert json.loads((tmp_path / "run.json").read_text()) == run.to_dict()  # not overwritten


def test_a_run_json_written_before_formulations_reads_typed():
    run = ResultStore(FORMAT1).run
    assert run.morphology == preset("labrador").morphology
    assert run.condition == preset("labrador").condition()
    assert run.formulation is None and run.tolerances.cost_gap == 5e-3
    assert run.contact_threshold == 0.01 and run.method == {}


def test_a_broken_run_json_is_named(tmp_path):
    (tmp_path / "run.json").write_text('{"morphology": {"fore_mass": 2.0}}')
    with pytest.raises(ValueError, match=r"run.json: not a run description"):
        _ = ResultStore(tmp_path).run
    (tmp_path / "run.json").write_text("{")
    with pytest.raises(ValueError, match=r"run.json: unreadable"):
        _ = ResultStore(tmp_path).run


# -- kinds, condition stores and the polished folder -------------------------------------------
def test_the_kind_of_a_folder_is_told_by_its_files(tmp_path):
    assert ResultStore(tmp_path).kind is None
    assert ResultStore(FORMAT1).kind == SINGLE_RUN
    (tmp_path / "solves").mkdir()
    assert ResultStore(tmp_path).kind == SINGLE_RUN
    compare = tmp_path / "compare"
    ResultStore(compare / "random").check_run(RunDescription.of(_job(compare / "random")))
    assert ResultStore(compare).kind == COMPARISON
    assert [k for k, _ in ResultStore(compare).condition_stores()] == ["random", "warm"]
    speeds = tmp_path / "speeds"
    for key in ("dalmatian/U0.390_c1D3.0e-03/random", "dalmatian/U0.390_c1D3.0e-03/policy"):
        ResultStore(speeds / CONDITIONS / key).check_run(RunDescription.of(_job(tmp_path)))
    assert ResultStore(speeds).kind == SPEED_COMPARISON
    assert [k for k, _ in ResultStore(speeds).condition_stores()] == [
        "dalmatian/U0.390_c1D3.0e-03/policy",
        "dalmatian/U0.390_c1D3.0e-03/random",
    ]
    (tmp_path / "loop.json").write_text('{"training": []}')
    assert ResultStore(tmp_path).kind == LOOP and ResultStore(tmp_path).spec() == {"training": []}
    sweep = tmp_path / "sweep"
    (sweep / CONDITIONS / "b").mkdir(parents=True)
    (sweep / "sweep.json").write_text('{"conditions": [{"key": "a"}, {"key": "b"}]}')
    assert ResultStore(sweep).kind == SWEEP
    assert [(k, s.root) for k, s in ResultStore(sweep).condition_stores()] == [
        ("b", sweep / CONDITIONS / "b")  # a: not run yet
    ]
    with pytest.raises(ValueError, match="no quadgym sweep or loop folder"):
        ResultStore(compare).spec()


def test_polished_solves_go_to_polished_and_an_earlier_refined_folder_is_read(tmp_path):
    store = ResultStore(tmp_path / "new")
    assert store.polished.solves == tmp_path / "new" / "polished"
    polished = solve_record(0, 0.28, polished_from=0.3)
    store.write(solve_record(0, 0.3))
    store.polished.write(polished)
    assert store.best() == polished and store.store_of(polished).solves.name == "polished"
    old = tmp_path / "old"
    shutil.copytree(FORMAT1, old)
    assert ResultStore(old).polished.solves == old / "refined"
    assert ResultStore(old).best().mesh_intervals == 48
    assert ResultStore(old).store_of(ResultStore(old).best()).solves == old / "refined"


# -- condition keys ----------------------------------------------------------------------------
def test_one_condition_key_for_sweeps_and_loops():
    malinois = preset("malinois")
    assert condition_key(malinois.morphology, malinois.condition(0.3), "malinois") == (
        "malinois/U0.300_c1D3.0e-03"
    )
    body = Morphology(0.6, 1.01, 0.92)
    walk = malinois.condition(1.0)
    assert condition_key(body, walk) == "mF0.600_lH1.010_lF0.920/U1.000_c1D3.0e-03"
    assert condition_key(body, walk, "malinois") == (
        "malinois_mF0.600_lH1.010_lF0.920_lB1.000/U1.000_c1D3.0e-03"
    )
    odd = Condition(1.0, 2.5, force_rate_coefficient_override=1e-3)
    assert condition_key(Morphology(0.612345, 0.9, 0.8, 0.5), odd) == (
        "mF0.612345_lH0.900_lF0.800_lB0.500/U1.000_D2.500_c11.0e-03"
    )
    with pytest.raises(ValueError, match="preset must be one of"):
        condition_key(body, walk, "beagle")


def test_a_condition_folder_of_a_loop_written_with_the_earlier_keys_is_found(tmp_path):
    body, walk = Morphology(0.6, 1.01, 0.92), preset("malinois").condition(1.0)
    assert condition_folder(tmp_path, body, walk) == tmp_path / "mF0.600_lH1.010_lF0.920" / (
        "U1.000_c1D3.0e-03"
    )
    earlier = tmp_path / "mF0.6000_lH1.0100_lF0.9200_U1.0000_c1D3.0e-03"
    earlier.mkdir()
    assert condition_folder(tmp_path, body, walk) == earlier
    assert condition_folder(tmp_path, body, walk, "malinois").parent.name.startswith("malinois_")


def test_a_store_of_another_nlp_formulation_is_not_resumed(tmp_path):
    """A store written before the NLP's formulation version was part of run.json (the
    formulation without the hand-over term of deviation 13) holds solves of another problem."""
    dog = preset("dalmatian")
    job = Job(dog.morphology, dog.condition(), 0, str(tmp_path))
    earlier = replace(RunDescription.of(job), formulation=None)
    assert "formulation" not in earlier.to_dict()
    ResultStore(tmp_path).check_run(earlier)
    with pytest.raises(ValueError, match=r"differing in formulation;.*another NLP formulation"):
        multistart(job, 1)
    assert ResultStore(tmp_path).records() == []


# -- summary -----------------------------------------------------------------------------------
RECORDS = [
    solve_record(0, 0.30, gait="walk", seconds=10.0, iterations=100),
    solve_record(
        1,
        0.10,
        valid=False,
        gait="trot",
        reasons=["mesh_error 2e-3 > 1e-3", "reach 5e-3 > 1e-3"],
        seconds=50.0,
    ),
    solve_record(2, 0.25, gait="trot", seconds=20.0, iterations=300),
    solve_record(3, 0.05, valid=False, reasons=["solver: failed"], seconds=40.0, iterations=900),
    solve_record(4, 0.28, gait="walk", seconds=30.0, iterations=200),
]


def test_summarise_picks_the_cheapest_valid_record():
    s = summarise(RECORDS)
    # Seeds 3 (0.05) and 1 (0.10) are cheaper but invalid; the best valid one is seed 2.
    assert s.best.seed == 2
    assert s.best.cost_of_transport == 0.25
    assert s.best.work == pytest.approx(0.2)
    assert s.best.force_rate == pytest.approx(0.05)
    assert s.best.gait == "trot"
    assert s.best.pair_lag == 0.25
    assert s.best.duty_factor["RF"] == 0.63
    assert s.best.contact_threshold == 0.01
    assert s.guesses == 5
    assert s.valid_guesses == 3
    assert s.valid_cost_of_transport == CostSpread(0.25, 0.28, 0.30)
    assert s.valid_gaits == {"walk": 2, "trot": 1}
    assert s.invalid_reasons == {"mesh_error": 1, "reach": 1, "solver": 1}
    assert s.median_seconds_per_guess == 30.0
    assert s.median_iterations == 200.0


def test_summarise_does_not_depend_on_record_order():
    assert summarise(RECORDS[::-1]).best == summarise(RECORDS).best


def test_summarise_without_valid_records():
    s = summarise([r for r in RECORDS if not r.valid])
    assert s.best is None
    assert (s.guesses, s.valid_guesses) == (2, 0)
    assert s.valid_cost_of_transport is None
    assert s.valid_gaits == {}
    assert s.median_seconds_per_guess == 45.0


def test_summarise_no_records():
    s = summarise([])
    assert (s.guesses, s.valid_guesses, s.best) == (0, 0, None)
    assert s.median_seconds_per_guess is None and s.median_iterations is None


def test_summary_of_stored_records_with_nan_cost(tmp_path):
    # An invalid solve whose J_tot is NaN is stored with null and does not break the summary.
    store = ResultStore(tmp_path)
    for r in (solve_record(0, 0.3), solve_record(1, math.nan, valid=False)):
        store.write(r)
    s = summarise(store.records())
    assert s.best.seed == 0
    assert (s.guesses, s.valid_guesses) == (2, 1)
    store.write_json(tmp_path / "summary.json", s.to_dict())
    assert json.loads((tmp_path / "summary.json").read_text()) == s.to_dict()
    assert store.summary == s


def test_the_summary_survives_its_json_round_trip_with_the_current_keys():
    summary = summarise(RECORDS, [solve_record(4, 0.29, polished_from=0.28)])
    data = json.loads(json.dumps(summary.to_dict()))
    assert list(data) == [
        "guesses",
        "valid_guesses",
        "polished",
        "valid_polished",
        "best",
        "best_multistart",
        "valid_cost_of_transport",
        "valid_gaits",
        "invalid_reasons",
        "median_seconds_per_guess",
        "median_iterations",
    ]
    assert data["best"]["folder"] == "polished"
    assert data["valid_cost_of_transport"] == {"min": 0.25, "median": 0.28, "max": 0.30}
    assert Summary.from_dict(data) == summary


def test_a_summary_written_with_refined_counts_and_older_entries_reads(tmp_path):
    """summary.json as stores wrote it when polished re-solves were "refined" and before the
    entry had overlength and relaxation_scale."""
    data = json.loads(
        json.dumps(summarise(RECORDS, [solve_record(4, 0.29, polished_from=0.28)]).to_dict())
    )
    data["refined"], data["valid_refined"] = data.pop("polished"), data.pop("valid_polished")
    data["best"]["folder"] = "refined"
    del data["best"]["overlength"], data["best"]["relaxation_scale"]
    (tmp_path / "summary.json").write_text(json.dumps(data))
    summary = ResultStore(tmp_path).summary
    assert (summary.polished, summary.valid_polished) == (1, 1)
    assert summary.best.folder == "polished" and summary.best.polished
    assert (summary.best.overlength, summary.best.relaxation_scale) == (None, 1.0)
    (tmp_path / "summary.json").write_text('{"guesses": 2}')
    with pytest.raises(ValueError, match="summary.json: not a summary"):
        _ = ResultStore(tmp_path).summary


def test_a_search_summary_keeps_its_methods_and_finds_the_best_below_its_method(tmp_path):
    """summary.json of a search over several methods (as ``quadgym solve`` writes it, and as it
    was written when polished re-solves were in ``refined/``): its methods, agreement and the
    best's method and folder relative to the search's folder."""
    polished = solve_record(3, 0.27, polished_from=0.28)
    ResultStore(tmp_path / "templates").polished.write(polished)
    random = summarise(RECORDS)
    best = replace(polished.entry(), method="templates", folder="templates/polished")
    lines = {
        "random": MethodSummary(3, 2, 0.28, "walk", agrees=True, excess=0.28 / 0.27 - 1),
        "templates": MethodSummary(1, 1, 0.27, "walk", agrees=True, excess=0.0),
        "proposer": MethodSummary(note="not installed: torch"),
    }
    search = replace(random, best=best, agreement=("random", "templates"), methods=lines)
    data = json.loads(json.dumps(finite(search.to_dict())))
    assert list(data)[-2:] == ["agreement", "methods"]
    assert data["best"]["method"] == "templates" and data["best"]["folder"] == best.folder
    assert data["methods"]["proposer"] == {
        "solves": 0,
        "valid": 0,
        "cost_of_transport": None,
        "gait": None,
        "note": "not installed: torch",
        "agrees": False,
        "excess": None,
    }
    assert Summary.from_dict(data) == search
    assert "methods" not in random.to_dict() and "method" not in data["best_multistart"]
    store = ResultStore(tmp_path)
    assert store.store_of(best).solves == tmp_path / "templates" / "polished"
    assert store.record_of(best) == polished
    # written when the folder was refined/: read as polished, found in refined/
    data["best"]["folder"] = "templates/refined"
    (tmp_path / "templates" / "polished").rename(tmp_path / "templates" / "refined")
    earlier = Entry.from_dict(data["best"])
    assert earlier.folder == "templates/polished" and earlier.polished
    assert store.store_of(earlier).solves == tmp_path / "templates" / "refined"
    assert store.record_of(earlier) == polished


def test_gait_table_with_a_best_gait():
    table = gait_table(summarise(RECORDS))
    lines = table.splitlines()
    assert lines[:2] == ["| quantity | value |", "| --- | --- |"]
    assert all(line.startswith("| ") and line.endswith(" |") for line in lines)
    assert "| guesses / valid_guesses | 5 / 3 |" in lines
    assert "| cost_of_transport (J_tot, Eq 19) | 0.2500 |" in lines
    assert "| mesh_intervals | 24 |" in lines
    assert "| force_rate_share | 0.200 |" in lines
    assert "| gait | trot |" in lines
    assert "| hind_lag / pair_lag / fore_lag | 0.500 / 0.250 / 0.500 |" in lines
    duty = "duty_factor_LH / duty_factor_RH / duty_factor_LF / duty_factor_RF"
    assert f"| {duty} | 0.600 / 0.610 / 0.620 / 0.630 |" in lines
    assert "| grf_humps_fore / grf_humps_hind | 2 / 2 |" in lines
    assert "| stiffness_fore / stiffness_hind | 12.500 / n/a |" in lines
    assert "| contact_threshold [m g] | 0.01 |" in lines
    assert "| seed / folder | 2 / solves |" in lines


def test_gait_table_without_a_valid_solution():
    table = gait_table(summarise([r for r in RECORDS if not r.valid]))
    assert table == "No valid solution among 2 guesses."


def test_polished_solves_take_precedence_for_the_best():
    polished = [
        solve_record(4, 0.29, gait="singlefoot", intervals=48, polished_from=0.28),
        solve_record(2, 0.18, valid=False, polished_from=0.25),
    ]
    summary = summarise(RECORDS, polished)
    best = summary.best
    assert (best.seed, best.folder, best.mesh_intervals) == (4, "polished", 48)
    assert summary.best_multistart == summarise(RECORDS).best
    assert summary.best_multistart.folder == "solves"
    assert (summary.polished, summary.valid_polished) == (2, 1)
