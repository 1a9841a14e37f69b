"""The results store (atomic, kill-safe records) and the multistart summary built from it."""

import json
import math

import pytest
from solve_records import solve_record

from quadgym import preset
from quadgym.optim.job import Job
from quadgym.optim.multistart import multistart, run_description
from quadgym.optim.store import ResultStore, atomic_write
from quadgym.optim.summary import gait_table, summarise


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


def test_check_run_stores_the_first_run_and_accepts_it_again(tmp_path):
    store = ResultStore(tmp_path / "run")
    run = {"condition": {"speed": 0.39, "stride_length": 1.21}, "contact_threshold": 0.01}
    store.check_run(run)
    assert json.loads((tmp_path / "run" / "run.json").read_text()) == run
    store.check_run(run)  # a resumed run
    ResultStore(tmp_path / "run").check_run(dict(run))


def test_check_run_refuses_a_different_run(tmp_path):
    store = ResultStore(tmp_path)
    run = {"condition": {"speed": 0.39, "stride_length": 1.21}, "contact_threshold": 0.01}
    store.check_run(run)
    other = {**run, "condition": {"speed": 1.15, "stride_length": 2.0}}
    with pytest.raises(ValueError, match=r"holds a different run \(differing in condition;"):
        store.check_run(other)
    assert json.loads((tmp_path / "run.json").read_text()) == run  # not overwritten


def test_a_store_of_another_nlp_formulation_is_not_resumed(tmp_path):
    """A store written before the NLP's formulation version was part of run.json (the
    formulation without the hand-over term of deviation 13) holds solves of another problem."""
    dog = preset("dalmatian")
    job = Job(dog.morphology, dog.condition(), 0, str(tmp_path))
    earlier = run_description(job)
    del earlier["formulation"]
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
    assert s["best"]["seed"] == 2
    assert s["best"]["cost_of_transport"] == 0.25
    assert s["best"]["work"] == pytest.approx(0.2)
    assert s["best"]["force_rate"] == pytest.approx(0.05)
    assert s["best"]["gait"] == "trot"
    assert s["best"]["pair_lag"] == 0.25
    assert s["best"]["duty_factor"]["RF"] == 0.63
    assert s["best"]["contact_threshold"] == 0.01
    assert s["guesses"] == 5
    assert s["valid_guesses"] == 3
    assert s["valid_cost_of_transport"] == {"min": 0.25, "median": 0.28, "max": 0.30}
    assert s["valid_gaits"] == {"walk": 2, "trot": 1}
    assert s["invalid_reasons"] == {"mesh_error": 1, "reach": 1, "solver": 1}
    assert s["median_seconds_per_guess"] == 30.0
    assert s["median_iterations"] == 200.0


def test_summarise_does_not_depend_on_record_order():
    assert summarise(RECORDS[::-1])["best"] == summarise(RECORDS)["best"]


def test_summarise_without_valid_records():
    s = summarise([r for r in RECORDS if not r.valid])
    assert s["best"] is None
    assert (s["guesses"], s["valid_guesses"]) == (2, 0)
    assert s["valid_cost_of_transport"] is None
    assert s["valid_gaits"] == {}
    assert s["median_seconds_per_guess"] == 45.0


def test_summarise_no_records():
    s = summarise([])
    assert (s["guesses"], s["valid_guesses"], s["best"]) == (0, 0, None)
    assert s["median_seconds_per_guess"] is None and s["median_iterations"] is None


def test_summary_of_stored_records_with_nan_cost(tmp_path):
    # An invalid solve whose J_tot is NaN is stored with null and does not break the summary.
    store = ResultStore(tmp_path)
    for r in (solve_record(0, 0.3), solve_record(1, math.nan, valid=False)):
        store.write(r)
    s = summarise(store.records())
    assert s["best"]["seed"] == 0
    assert (s["guesses"], s["valid_guesses"]) == (2, 1)
    store.write_json(tmp_path / "summary.json", s)
    assert json.loads((tmp_path / "summary.json").read_text()) == s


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


def test_refined_solves_take_precedence_for_the_best():
    refined = [
        solve_record(4, 0.29, gait="singlefoot", intervals=48, refined_from=0.28),
        solve_record(2, 0.18, valid=False, refined_from=0.25),
    ]
    summary = summarise(RECORDS, refined)
    best = summary["best"]
    assert (best["seed"], best["folder"], best["mesh_intervals"]) == (4, "refined", 48)
    assert summary["best_multistart"] == summarise(RECORDS)["best"]
    assert summary["best_multistart"]["folder"] == "solves"
    assert (summary["refined"], summary["valid_refined"]) == (2, 1)
