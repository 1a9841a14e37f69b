"""The solve record: its JSON round trip, format-1 records, unknown versions, the choice of best."""

import json
import math
import shutil
from dataclasses import replace
from pathlib import Path

import pytest
from solve_records import gait_summary, solve_record

from quadgym.optim.record import (
    ENTRY_COLUMNS,
    FORMAT_VERSION,
    Entry,
    RecordFormatError,
    SolveRecord,
    best,
    flatten,
)
from quadgym.optim.store import ResultStore

#: A labrador store as the code before format versions wrote it (2 guesses, 1 polished).
FORMAT1 = Path(__file__).parent / "data" / "format1"


def test_a_record_survives_its_json_round_trip():
    record = solve_record(3, 0.25, gait=gait_summary(stiffness=(12.5, 3.0)), polished_from=0.26)
    data = json.loads(record.to_json())
    assert data["format_version"] == FORMAT_VERSION == 3
    assert data["cost_of_transport"] == record.cost_of_transport == 0.25
    assert data["validity"]["cost"]["cost_of_transport"] == 0.25
    assert data["polished_from"] == {"mesh_intervals": 24, "cost_of_transport": 0.26}
    assert "refined_from" not in data
    assert data["gait"]["contact_threshold"] == 0.01
    assert (data["iterations"], data["solver_seconds"]) == (100, 5.0)
    assert SolveRecord.from_json(record.to_json()) == record
    assert record.folder == "polished" and solve_record(0, 0.3).folder == "solves"
    assert record.polished and not solve_record(0, 0.3).polished


def test_the_relaxation_scale_round_trips_and_reads_as_1_where_absent():
    record = replace(solve_record(3, 0.25, polished_from=0.26), relaxation_scale=2.0)
    assert json.loads(record.to_json())["relaxation_scale"] == 2.0
    assert SolveRecord.from_json(record.to_json()) == record
    data = json.loads(record.to_json())
    del data["relaxation_scale"]
    assert SolveRecord.from_dict(data).relaxation_scale == 1.0


def test_the_stage_linear_solver_round_trips_and_reads_as_mumps_where_absent():
    record = solve_record(3, 0.25)
    qdldl = replace(record, stages=(replace(record.stages[0], linear_solver="qdldl"),))
    assert SolveRecord.from_json(qdldl.to_json()) == qdldl
    data = json.loads(qdldl.to_json())
    del data["stages"][0]["linear_solver"]
    assert SolveRecord.from_dict(data).stages[0].linear_solver == "mumps"


def test_non_finite_numbers_are_stored_as_null_and_read_back_as_nan():
    record = solve_record(1, math.nan, valid=False, gait=None)
    data = json.loads(record.to_json())
    assert data["cost_of_transport"] is None and data["gait"] is None
    again = SolveRecord.from_json(record.to_json())
    assert math.isnan(again.cost_of_transport) and not again.valid and again.gait is None


def test_a_format_1_record_is_converted_on_read():
    coarse = SolveRecord.read(FORMAT1 / "solves" / "guess_000000.json")
    stored = json.loads((FORMAT1 / "solves" / "guess_000000.json").read_text())
    assert "format_version" not in stored
    assert (coarse.seed, coarse.valid, coarse.guess, coarse.polished_from) == (
        0,
        True,
        "random",
        None,
    )
    assert (
        coarse.cost_of_transport == stored["cost_of_transport"] == pytest.approx(0.44176, abs=1e-5)
    )
    assert (coarse.mesh_intervals, coarse.collocation_degree) == (24, 3)
    assert coarse.iterations == stored["iterations"]
    assert coarse.gait.contact_threshold == 0.01 and coarse.gait.duty_factor["LH"] > 0.5
    assert coarse.cost.force_rate_share == pytest.approx(
        stored["validity"]["cost"]["force_rate_share"]
    )
    polished = SolveRecord.read(FORMAT1 / "refined" / "guess_000000.json")
    assert polished.guess is None and polished.folder == "polished"
    assert polished.polished_from.mesh_intervals == 24
    assert polished.polished_from.cost_of_transport == coarse.cost_of_transport
    assert polished.mesh_intervals == 48 and polished.gait.gait == "trot"
    # written again, it is a format-3 record with the same content
    assert SolveRecord.from_json(polished.to_json()) == polished


def test_a_format_2_record_reads_its_refined_from_as_polished_from():
    record = solve_record(3, 0.25, polished_from=0.26)
    data = json.loads(record.to_json())
    data["format_version"] = 2
    data["refined_from"] = data.pop("polished_from")
    assert SolveRecord.from_dict(data) == record
    data["refined_from"] = None
    assert SolveRecord.from_dict(data).polished_from is None


def test_a_record_of_an_unknown_format_version_is_refused_naming_file_and_versions(tmp_path):
    path = tmp_path / "guess_000000.json"
    path.write_text(json.dumps({**solve_record(0, 0.3).to_dict(), "format_version": 7}))
    with pytest.raises(RecordFormatError) as err:
        SolveRecord.read(path)
    assert isinstance(err.value, ValueError) and err.value.version == 7
    message = str(err.value)
    assert str(path) in message and "format version 7" in message and "1, 2, 3" in message


@pytest.mark.parametrize(
    "text",
    ['{"seed": 3, "valid": true, "cost_of_transport": 0.3}', "[1, 2]", "not json"],
    ids=["format-1 record lacking fields", "no object", "no JSON"],
)
def test_anything_else_is_no_solve_record(text, tmp_path):
    path = tmp_path / "guess_000003.json"
    path.write_text(text)
    with pytest.raises(ValueError, match=str(path)) as err:
        SolveRecord.read(path)
    assert not isinstance(err.value, RecordFormatError)


def test_the_store_writes_and_reads_records_of_every_supported_format(tmp_path):
    store = ResultStore(tmp_path / "run")
    for record in (solve_record(2, 0.3), solve_record(5, 0.2, valid=False)):
        store.write(record)
    assert store.records() == [solve_record(2, 0.3), solve_record(5, 0.2, valid=False)]
    assert store.record_path(5).exists() and not list(store.solves.glob(".*.tmp"))
    old = tmp_path / "old"
    shutil.copytree(FORMAT1, old)
    assert [r.seed for r in ResultStore(old).records()] == [0, 1]
    assert ResultStore(old).polished.records_by_seed()[0].mesh_intervals == 48


def test_the_entry_flattens_to_the_vocabularys_columns():
    record = solve_record(4, 0.25, gait="trot")
    entry = record.entry()
    row = entry.row()
    assert row == flatten(entry.as_dict())
    assert tuple(row) == ENTRY_COLUMNS
    assert row["duty_factor_RF"] == 0.63 and row["grf_humps_hind"] == 2
    assert row["stiffness_hind"] is None  # NaN: none
    assert Entry.from_dict(json.loads(json.dumps(entry.as_dict()))) == entry
    assert (row["cost_of_transport"], row["force_rate_share"]) == (0.25, pytest.approx(0.2))
    with pytest.raises(ValueError, match="no gait readout"):
        solve_record(5, 0.2, valid=False, gait=None).entry()


# -- the pseudo-global optimum ---------------------------------------------------------------
COARSE = [
    solve_record(0, 0.30),
    solve_record(1, 0.10, valid=False),
    solve_record(2, 0.25),
]


def test_best_is_the_valid_solve_of_lowest_cost():
    assert best(COARSE).seed == 2  # seed 1 is cheaper but invalid
    assert best(COARSE[::-1]) == best(COARSE)


def test_best_prefers_a_valid_polished_solve_even_if_a_coarse_one_is_cheaper():
    polished = [
        solve_record(0, 0.27, polished_from=0.30),
        solve_record(2, 0.28, polished_from=0.25),
    ]
    chosen = best(COARSE, polished)
    assert (chosen.seed, chosen.folder, chosen.cost_of_transport) == (0, "polished", 0.27)


def test_best_ignores_invalid_polished_solves():
    polished = [solve_record(2, 0.05, valid=False, polished_from=0.25)]
    assert best(COARSE, polished) is COARSE[2]


def test_best_is_none_when_no_solve_is_valid():
    invalid = [solve_record(s, 0.1, valid=False) for s in range(3)]
    assert best(invalid, [solve_record(0, 0.1, valid=False, polished_from=0.1)]) is None
    assert best([]) is None
