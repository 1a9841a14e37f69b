"""``quadgym sweep``: the store layout and CSV, resuming, the Ray backend against the local one,
and bad input. Tiny meshes (6, 6, 8, 10 intervals; polishing on 12) keep each solve to seconds.
"""

import csv
import json
import re
import shutil
from dataclasses import replace
from pathlib import Path

import pytest

import quadgym.optim.backends
import quadgym.optim.sweep
from quadgym.app.cli import main
from quadgym.morphology import Condition, preset
from quadgym.optim.backends import Backend
from quadgym.optim.job import Job
from quadgym.optim.record import SolveRecord
from quadgym.optim.solve import SolverSettings
from quadgym.optim.store import RunDescription
from quadgym.optim.sweep import SweepPoint, SweepSpec, grid, parse_speeds
from quadgym.optim.validate import Tolerances

SPEEDS = (0.5, 1.0)
KEYS = ["malinois/U0.500_c1D3.0e-03", "malinois/U1.000_c1D3.0e-03"]
TINY = [
    "--mesh",
    "6,6,8,10",
    "--mesh-tolerance",
    "1e-2",
    "--polish",
    "1",
    "--polish-intervals",
    "12",
]
#: Random guesses alone: the portfolio's other methods in sweeps are tested in test_portfolio.
ARGS = [
    "--preset",
    "malinois",
    "--speeds",
    "0.5,1.0",
    "--guesses",
    "2",
    "--methods",
    "random",
    "--no-neighbours",
    *TINY,
    "--no-progress",
]


def sweep(out: Path, *extra: str) -> int:
    return main(["sweep", *ARGS, "--jobs", "2", "--out", str(out), *extra])


def records(out: Path) -> dict[str, dict]:
    """Every stored record of a sweep in JSON types (NaN as None), keyed by its path, without
    the timing fields."""
    found = {}
    for path in sorted((out / "conditions").rglob("guess_*.json")):
        record = SolveRecord.read(path)
        stages = tuple(replace(stage, seconds=0.0) for stage in record.stages)
        found[str(path.relative_to(out))] = replace(record, seconds=0.0, stages=stages).to_dict()
    return found


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    """A finished 2-condition x 2-guess sweep on the local backend, and its exit code."""
    out = tmp_path_factory.mktemp("sweep") / "local"
    return out, sweep(out)


# -- the layout --------------------------------------------------------------------------------
def test_sweep_writes_one_solve_store_per_condition_and_a_csv_row_each(local):
    out, code = local
    spec = json.loads((out / "sweep.json").read_text())
    assert [c["key"] for c in spec["conditions"]] == KEYS
    assert spec["guesses"] == 2 and spec["mesh"] == [6, 6, 8, 10]
    with open(out / "sweep_summary.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["key"] for r in rows] == KEYS
    assert code == (0 if all(r["cost_of_transport"] for r in rows) else 1)
    assert tuple(rows[0]) == quadgym.optim.sweep.CSV_COLUMNS
    malinois = preset("malinois")
    for entry, row, speed in zip(spec["conditions"], rows, SPEEDS, strict=True):
        folder = out / "conditions" / entry["key"]
        condition = malinois.condition(speed)
        assert entry["preset"] == "malinois" and entry["condition"]["speed"] == speed
        assert entry["morphology"]["fore_mass"] == malinois.morphology.fore_mass
        # run.json is what `quadgym solve --out` writes for this problem and these flags
        job = Job(
            malinois.morphology,
            condition,
            seed=0,
            store=str(folder),
            settings=SolverSettings().with_mesh((6, 6, 8, 10)),
            tolerances=Tolerances(mesh_error=1e-2),
        )
        assert json.loads((folder / "run.json").read_text()) == RunDescription.of(job).to_dict()
        for seed in (0, 1):
            assert (folder / "solves" / f"guess_{seed:06d}.json").exists()
            assert (folder / "solves" / f"guess_{seed:06d}.npz").exists()
        summary = json.loads((folder / "summary.json").read_text())
        assert summary["guesses"] == 2 and int(row["guesses"]) == 2
        assert int(row["valid_guesses"]) == summary["valid_guesses"]
        assert float(row["speed"]) == speed
        assert float(row["stride_length"]) == condition.stride_length
        assert float(row["force_rate_coefficient_dalmatian"]) == 3e-3
        if summary["valid_guesses"]:
            assert len(list(folder.glob("polished/guess_*.json"))) == 1
            best = summary["best"]
            assert float(row["cost_of_transport"]) == best["cost_of_transport"]
            assert row["gait"] == best["gait"]
            assert float(row["pair_lag"]) == best["pair_lag"]
            assert float(row["duty_factor_LF"]) == best["duty_factor"]["LF"]
            assert float(row["force_rate_share"]) == best["force_rate_share"]
    assert not list(out.rglob(".*.tmp")), "temporary files left behind"


# -- the Ray backend ---------------------------------------------------------------------------
def test_ray_backend_stores_the_same_solves_as_the_local_one(local, tmp_path):
    pytest.importorskip("ray", reason='the ray backend needs Ray: pip install "quadgym[cluster]"')
    out = tmp_path / "ray"
    assert sweep(out, "--backend", "ray") == local[1]  # a local Ray instance with 2 CPUs
    ours, theirs = records(out), records(local[0])
    assert list(ours) == list(theirs)  # the same seeds per condition, polished alike
    for path, record in ours.items():
        other = theirs[path]
        assert record["valid"] == other["valid"], path
        assert record["cost_of_transport"] == pytest.approx(
            other["cost_of_transport"], rel=1e-9, abs=1e-12
        ), path
        assert record == other, path  # deterministic solves: the same record to the bit
    assert (out / "sweep_summary.csv").read_text() == (local[0] / "sweep_summary.csv").read_text()


# -- resuming ----------------------------------------------------------------------------------
@pytest.fixture
def no_solve(monkeypatch):
    """Make any solve or re-solve in this process an immediate test failure."""

    def forbidden(task):
        raise AssertionError("a solve started")

    monkeypatch.setattr(quadgym.optim.sweep, "run_job", forbidden)
    monkeypatch.setattr(quadgym.optim.sweep, "run_polish", forbidden)


@pytest.mark.usefixtures("no_solve")
def test_restart_of_a_finished_sweep_solves_nothing(local):
    out = local[0]
    before = {p: p.read_bytes() for p in (out / "conditions").rglob("guess_*")}
    assert sweep(out) == local[1]
    assert {p: p.read_bytes() for p in (out / "conditions").rglob("guess_*")} == before


def test_sweep_of_other_conditions_in_the_same_folder_is_refused(local, capsys):
    out = local[0]
    spec = (out / "sweep.json").read_text()
    err = refused(capsys, *ARGS, "--speeds", "0.5,0.8", "--out", str(out))
    assert "holds a different sweep" in err
    assert (out / "sweep.json").read_text() == spec
    assert not (out / "conditions" / "malinois" / "U0.800_c1D3.0e-03").exists()


def test_more_guesses_extend_a_sweep_solving_only_the_new_seeds(local, tmp_path, monkeypatch):
    out = tmp_path / "extended"
    shutil.copytree(local[0], out)
    asked = []

    def fake_solve(job):
        asked.append((Path(job.store).relative_to(out / "conditions").as_posix(), job.seed))
        return {"store": job.store, "record": {}}

    monkeypatch.setattr(quadgym.optim.sweep, "_solve", fake_solve)
    main(["sweep", *ARGS, "--guesses", "3", "--jobs", "1", "--out", str(out)])
    assert sorted(asked) == [(key, 2) for key in KEYS]
    assert json.loads((out / "sweep.json").read_text())["guesses"] == 3


# -- bad input ---------------------------------------------------------------------------------
def refused(capsys, *argv: str) -> str:
    """Run ``quadgym sweep ARGV`` expecting exit code 2; return what it wrote to stderr."""
    with pytest.raises(SystemExit) as exc:
        main(["sweep", *argv])
    assert exc.value.code == 2
    return capsys.readouterr().err


BAD_INPUT = [
    (["--guesses", "-1"], r"guesses must be an integer >= 1, got -1"),
    (["--polish", "-2"], r"polish must be an integer >= 0, got -2"),
    (["--polish-intervals", "1"], r"polish_intervals must be an integer >= 2, got 1"),
    (["--jobs", "0"], r"jobs must be an integer >= 1, got 0"),
    (["--speeds", ""], r"--speeds must list at least one value"),
    (["--speeds", ","], r"--speeds must list at least one value"),
    (["--speeds", "fast"], r"--speeds must be a comma-separated list of float values"),
    (["--speeds", "0.3:2.8"], r"--speeds must be a comma list or start:stop:step"),
    (["--speeds", "0.3:x:0.1"], r"--speeds must be a comma list or start:stop:step"),
    (["--speeds", "0.3:1:0"], r"--speeds must be a comma list or start:stop:step with step > 0"),
    (["--speeds", "1:0.3:0.1"], r"--speeds must be a comma list or start:stop:step"),
    (["--speeds", "-1"], r"speed \(U'_H\) must lie in \(0.0, 10.0\], got -1.0"),
    (["--speeds", "0.5,0.5"], r"the conditions of a sweep must differ"),
    (["--c1d", ""], r"--c1d must list at least one value"),
    (["--c1d", "-1"], r"force_rate_coefficient_dalmatian \(c'_1D\) must lie in \[0.0, 10.0\]"),
    (["--preset", "beagle"], r"preset must be one of \["),
    (["--preset", ","], r"--preset must list at least one value"),
    (["--fore-mass", "1.5"], r"fore_mass \(m'_F\) must lie in \(0.0, 1.0\), got 1.5"),
    (["--address", "head:6379"], r"an address needs the ray backend, got backend 'local'"),
    (["--mesh", "6,x"], r"mesh must be comma-separated integers"),
    (["--methods", "annealing"], r"methods must be among \['random', 'proposer', 'templates'\]"),
    (["--templates", "7"], r"templates must be an integer in \[0, 6\]"),
    (["--proposals", "-1"], r"proposals must be an integer >= 0, got -1"),
]


@pytest.mark.parametrize(("args", "message"), BAD_INPUT, ids=[" ".join(a) for a, _ in BAD_INPUT])
@pytest.mark.usefixtures("no_solve")
def test_bad_input_exits_2_naming_the_parameter(args, message, tmp_path, capsys):
    out = tmp_path / "out"
    err = refused(capsys, "--no-progress", "--jobs", "1", "--out", str(out), *args)
    assert err.startswith("quadgym sweep: error: ") and re.search(message, err), err
    assert not out.exists()  # nothing stored: the sweep never started


def test_unknown_backend_is_refused_by_name(tmp_path, capsys):
    err = refused(capsys, "--backend", "slurm", "--out", str(tmp_path / "out"))
    assert "argument --backend: invalid choice: 'slurm'" in err
    with pytest.raises(ValueError, match=r"backend must be one of \['local', 'ray'\], got 'slurm'"):
        Backend("slurm")
    assert not (tmp_path / "out").exists()


def test_ray_backend_without_ray_says_how_to_install_it(monkeypatch):
    monkeypatch.setattr(quadgym.optim.backends.importlib.util, "find_spec", lambda name: None)
    with pytest.raises(ValueError, match=r'pip install "quadgym\[cluster\]"'):
        Backend("ray")


# -- the spec ----------------------------------------------------------------------------------
def test_speed_range_includes_its_end_and_reads_as_written():
    speeds = parse_speeds("0.3:2.8:0.125")
    assert len(speeds) == 21 and speeds[0] == 0.3 and speeds[-1] == 2.8
    assert speeds[3] == 0.675
    assert parse_speeds("0.5, 1.0") == [0.5, 1.0]


def test_keys_are_stable_readable_and_distinct():
    points = grid(["malinois", "dalmatian"], [0.3, 0.3125], [3e-3, 1.25e-3])
    assert [p.key for p in points][:4] == [
        "malinois/U0.300_c1D3.0e-03",
        "malinois/U0.300_c1D1.25e-03",
        "malinois/U0.3125_c1D3.0e-03",
        "malinois/U0.3125_c1D1.25e-03",
    ]
    assert len({p.key for p in points}) == len(points) == 8
    (custom,) = grid(["malinois"], [0.3], morphology={"fore_mass": 0.6})
    assert custom.key == "malinois_mF0.600_lH1.010_lF0.920/U0.300_c1D3.0e-03"
    (measured,) = grid(["dalmatian"])  # default: the preset's own speed
    assert measured.key == "dalmatian/U0.390_c1D3.0e-03"
    m = preset("labrador").morphology
    other_stride = SweepPoint("labrador", m, Condition(1.15, 2.5))
    assert other_stride.key == "labrador/U1.150_D2.500_c1D3.0e-03"


def test_spec_validation_names_the_field():
    points = grid(["malinois"], [0.5])
    for field, value, message in (
        ("guesses", 0, r"guesses must be an integer >= 1, got 0"),
        ("first_seed", -1, r"first_seed must be an integer >= 0"),
        ("polish", -1, r"polish must be an integer >= 0"),
        ("polish_intervals", 1, r"polish_intervals must be an integer >= 2"),
        ("contact_threshold", 0.0, r"contact_threshold \(m g\) must lie in \(0.0, 10.0\)"),
    ):
        with pytest.raises(ValueError, match=message):
            SweepSpec(points, **{field: value})
    with pytest.raises(ValueError, match="at least one condition"):
        SweepSpec(())
    with pytest.raises(ValueError, match="speeds must hold at least one value"):
        grid(["malinois"], [])
    with pytest.raises(ValueError, match="jobs must be an integer >= 1"):
        Backend("local", jobs=0)
