"""The main job through the library API: the same stored result as ``quadgym solve``."""

import json
from dataclasses import replace

import pytest

import quadgym
from quadgym.app.cli import main
from quadgym.optim.solve import SolverSettings
from quadgym.optim.validate import Tolerances

SMALL = [
    "--mesh",
    "6,6,8,12",
    "--mesh-tolerance",
    "1e-2",
    "--polish",
    "1",
    "--polish-intervals",
    "12",
]


def test_the_library_call_finds_what_quadgym_solve_finds(tmp_path):
    search = quadgym.find_optimal_gait(
        "dalmatian",
        guesses=3,
        polish=1,
        polish_intervals=12,
        out=tmp_path / "api",
        jobs=1,
        settings=SolverSettings().with_mesh((6, 6, 8, 12)),
        tolerances=Tolerances(mesh_error=1e-2),
        progress=False,
    )
    cli = tmp_path / "cli"
    status = main(
        ["solve", "--preset", "dalmatian", "--guesses", "3", "--jobs", "1", *SMALL]
        + ["--no-progress", "--out", str(cli)]
    )
    summary = json.loads((cli / "summary.json").read_text())
    assert status == 0 and search.best is not None
    entry = search.summary.best  # the optimum over every method, and where it lies
    assert replace(search.best.entry(), method=entry.method, folder=entry.folder) == entry
    assert search.best.seed == summary["best"]["seed"]
    assert search.best.cost_of_transport == pytest.approx(
        summary["best"]["cost_of_transport"], rel=1e-9
    )
    assert search.table().startswith("| quantity | value |")
    assert search.trajectory().morphology == search.morphology
    paths = search.save_figures(tmp_path / "figures")
    assert sorted(p.name for p in paths) == [
        "force_length.png",
        "gait_diagram.png",
        "grf.png",
        "stick_figures.png",
    ]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"guesses": 0}, "guesses must be an integer >= 1, got 0"),
        ({"polish": -1}, "polish must be an integer >= 0, got -1"),
        ({"seed": 1.5}, "seed must be an integer >= 0, got 1.5"),
        ({"jobs": 0}, "jobs must be an integer >= 1, got 0"),
        ({"polish_intervals": 1}, "polish_intervals must be an integer >= 2, got 1"),
        ({"contact_threshold": 0.0}, r"contact_threshold \(m g\) must lie in \(0.0, 10.0\)"),
        ({"morphology": quadgym.preset("labrador").morphology}, "condition is required"),
        ({"morphology": "greyhound"}, "greyhound"),
    ],
)
def test_bad_arguments_are_refused_before_solving(tmp_path, kwargs, message):
    with pytest.raises(ValueError, match=message):
        quadgym.find_optimal_gait(**{"out": tmp_path, "progress": False, **kwargs})
    assert not (tmp_path / "solves").exists()
