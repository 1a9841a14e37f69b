"""The default search: random guesses beside the templates' and the proposer's warm starts,
the agreement between methods, continuation from neighbouring speeds in sweeps, and kinks.
Tiny meshes (6, 6, 8, 12 intervals) keep each solve to about a second."""

import json
import math

import pytest

import quadgym
from quadgym.morphology import Condition, Morphology, preset
from quadgym.optim import multistart
from quadgym.optim.backends import Backend
from quadgym.optim.gait_search import AGREEMENT, search_gait
from quadgym.optim.solve import SolverSettings
from quadgym.optim.store import ResultStore
from quadgym.optim.sweep import NEIGHBOURS, SweepSpec, grid, kinks, run_sweep
from quadgym.optim.validate import Tolerances
from quadgym.train.portfolio import METHODS, portfolio_warm_starts

SMALL = SolverSettings().with_mesh((6, 6, 8, 12))
LOOSE = Tolerances(mesh_error=1e-2)


def small_search(out, **methods):
    """The Dalmatian's search on a small mesh, one worker, polishing on 12 intervals."""
    return quadgym.find_optimal_gait(
        "dalmatian",
        polish_intervals=12,
        out=out,
        jobs=1,
        settings=SMALL,
        tolerances=LOOSE,
        progress=False,
        **methods,
    )


@pytest.fixture(scope="module")
def search(tmp_path_factory):
    out = tmp_path_factory.mktemp("portfolio")
    return small_search(out, guesses=2, templates=2, proposals=1, polish=1)


def test_every_method_has_its_store_and_its_line_in_the_summary(search):
    summary = json.loads((search.out / "summary.json").read_text())
    assert list(summary["methods"]) == list(METHODS)
    assert summary["methods"]["random"]["solves"] == 2
    assert summary["methods"]["templates"]["solves"] == 2
    assert summary["methods"]["proposer"]["solves"] == 1
    for method in ("templates", "proposer"):
        assert (search.out / method / "summary.json").is_file()
        assert json.loads((search.out / method / "run.json").read_text())["method"] == method


def test_the_optimum_is_the_best_valid_solve_of_any_method_and_agreement_is_within_1pct(search):
    methods = search.summary.methods
    found = {m: e.cost_of_transport for m, e in methods.items() if e.cost_of_transport}
    best = search.summary.best
    assert best.cost_of_transport == pytest.approx(min(found.values()), rel=1e-12)
    assert best.method == min(found, key=found.get)
    limit = best.cost_of_transport * (1 + AGREEMENT)
    assert set(search.agreement) == {m for m, cot in found.items() if cot <= limit}
    assert best.method in search.agreement
    assert {m for m, e in methods.items() if e.agrees} == set(search.agreement)
    # the optimum's folder, relative to out, leads to its record and solution, whichever
    # method found it
    prefix = "" if best.method == "random" else f"{best.method}/"
    assert best.folder == prefix + search.best.folder
    assert search.best.seed == best.seed
    assert search.best.cost_of_transport == best.cost_of_transport
    assert search.trajectory().morphology == search.morphology
    assert "| within 1 % |" in search.methods_table()
    # summary.json reads back as the summary the search returned
    assert ResultStore(search.out).summary == search.summary


def test_random_alone_is_the_papers_method(tmp_path):
    found = small_search(tmp_path, guesses=1, methods=("random",), polish=0)
    assert list(found.summary.methods) == ["random"]
    assert not (tmp_path / "templates").exists()


def test_a_method_that_cannot_propose_says_why():
    # a body outside the general proposer's ranges (m'_F 0.55-0.70): no policy proposes
    body = Morphology(fore_mass=0.45, hind_leg_length=0.9, fore_leg_length=0.8)
    guesses, notes = portfolio_warm_starts(body, Condition(speed=0.5, stride_length=1.72))
    assert guesses["proposer"] == [] and "fore_mass" in notes["proposer"].replace(
        "m'_F", "fore_mass"
    )
    assert len(guesses["templates"]) == 6 and "templates" not in notes
    with pytest.raises(ValueError, match="methods must be among"):
        portfolio_warm_starts(body, Condition(speed=0.5, stride_length=1.72), ("annealing",))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            {"methods": ("annealing",)},
            r"methods must be among \['random', 'proposer', 'templates'\]",
        ),
        ({"methods": ()}, r"methods must be among .* \(at least one\), got \[\]"),
        ({"templates": 7}, r"templates must be an integer in \[0, 6\]"),
        ({"templates": -1}, r"templates must be an integer in \[0, 6\]"),
        ({"proposals": -1}, "proposals must be an integer >= 0, got -1"),
        ({"polish": -1}, "polish must be an integer >= 0, got -1"),
        ({"jobs": 0}, "jobs must be an integer >= 1, got 0"),
        ({"contact_threshold": 0.0}, r"contact_threshold \(m g\) must lie in"),
    ],
)
def test_the_portfolio_refuses_bad_arguments_before_proposing(
    tmp_path, monkeypatch, kwargs, message
):
    import quadgym.train.portfolio

    def forbidden(*args, **kwargs):
        raise AssertionError("warm starts were proposed")

    monkeypatch.setattr(quadgym.train.portfolio, "portfolio_warm_starts", forbidden)
    with pytest.raises(ValueError, match=message):
        quadgym.find_optimal_gait(out=tmp_path, progress=False, **kwargs)
    assert not any(tmp_path.iterdir())


def test_the_search_refuses_no_guesses_at_all(tmp_path):
    with pytest.raises(ValueError, match="guesses must be >= 1 when no method proposes"):
        search_gait("dalmatian", guesses=0, out=tmp_path, progress=False)
    with pytest.raises(ValueError, match="may not name the method 'random'"):
        search_gait("dalmatian", warm_starts={"random": []}, out=tmp_path, progress=False)


# -- sweeps ------------------------------------------------------------------------------------
def test_kinks_are_bumps_above_the_neighbours_line_within_one_gait_class():
    speeds = [0.3, 0.4, 0.5, 0.6, 0.7]
    costs = [0.20, 0.25, 0.30, 0.36, 0.40]  # 0.5 on the line, 0.6 is 0.35 on the line: +2.9 %
    assert kinks(speeds, costs, ["walk"] * 5) == [False, False, False, True, False]
    # a gait change beside it explains the bump
    assert kinks(speeds, costs, ["walk", "walk", "walk", "walk", "trot"]) == [False] * 5
    # within 1 % of the line is no kink; a missing neighbour is no evidence
    assert kinks(speeds, [0.20, 0.25, 0.30, 0.3534, 0.40], ["walk"] * 5)[3] is False
    assert kinks(speeds, [0.20, 0.25, math.nan, 0.36, 0.40], ["walk"] * 5) == [False] * 5


def test_a_sweep_solves_each_speed_from_its_neighbours_optima(tmp_path):
    spec = SweepSpec(
        grid(["malinois"], [0.5, 0.6]),
        guesses=3,
        polish=1,
        polish_intervals=12,
        settings=SMALL,
        tolerances=LOOSE,
        neighbours=True,
    )

    def templates(point):
        return portfolio_warm_starts(
            point.morphology, point.condition, ("random", "templates"), templates=1
        )

    rows = run_sweep(spec, tmp_path, jobs=1, progress=False, warm_starts=templates)
    summaries = [
        json.loads((tmp_path / "conditions" / p.key / "summary.json").read_text())
        for p in spec.points
    ]
    # before the neighbours' round a speed's optimum is its random multistart's or its
    # template's; a side whose speed had one gives a warm start
    had = [
        any(s["methods"][m]["cost_of_transport"] is not None for m in ("random", "templates"))
        for s in summaries
    ]
    assert all(set(s["methods"]) <= {"random", "templates", NEIGHBOURS} for s in summaries)
    assert any(had)  # the precondition: something to continue from
    for i, (point, row) in enumerate(zip(spec.points, rows, strict=True)):
        store = tmp_path / "conditions" / point.key / NEIGHBOURS
        seeds = {int(p.stem[6:]) for p in (store / "solves").glob("guess_*.json")}
        # the lower speed starts from the one above (seed 1), the upper from the one below (0)
        assert seeds == ({1} if i == 0 and had[1] else {0} if i == 1 and had[0] else set())
        assert NEIGHBOURS in summaries[i]["methods"] or not seeds
        assert summaries[i]["methods"]["templates"]["solves"] == 1
        assert row["kink"] is False and row["method"] in ("random", "templates", NEIGHBOURS)


# -- backends ----------------------------------------------------------------------------------
def test_a_backend_session_takes_every_pool_of_the_commands_that_solve_in_batches():
    calls = []

    def mapper(function, tasks, on_result):
        calls.append(list(tasks))
        for task in tasks:
            on_result(function(task))

    seen = []
    with multistart.mapped_by(mapper):
        multistart.pool_map(abs, [-1, -2], 2, seen.append)
    assert calls == [[-1, -2]] and seen == [1, 2]
    multistart.pool_map(abs, [-3], 1, seen.append)  # outside: its own pool again
    assert calls == [[-1, -2]] and seen == [1, 2, 3]
    with Backend("local", 2).session():  # the local backend leaves each pool its own
        multistart.pool_map(abs, [-4], 1, seen.append)
    assert seen[-1] == 4


def test_compare_over_speeds_proposes_with_the_general_proposer_outside_the_presets_policy():
    from quadgym.train.policies import GENERAL, POLICIES
    from quadgym.train.sweep_comparison import _policy_folders

    class Spec:
        policy = ()

    malinois = preset("malinois")
    points = {p.condition.speed: p for p in grid(["malinois"], [0.675, 2.175])}
    assert _policy_folders(Spec, points[0.675]) == (POLICIES / "malinois",)
    assert _policy_folders(Spec, points[2.175]) == (GENERAL,)
    assert malinois.morphology == points[2.175].morphology


def test_warm_starts_run_the_continuation_without_its_first_stage(search):
    from quadgym.optim.store import ResultStore

    for method in ("templates", "proposer"):
        for record in ResultStore(search.out / method).records():
            # three stages (2-4 of the continuation, numbered 1-3), a mesh refinement after them
            assert [s.stage for s in record.stages][:3] == [1, 2, 3], method
            assert record.stages[0].intervals == SMALL.stages[1].intervals


def test_the_search_interleaves_warm_starts_with_the_random_guesses():
    assert multistart.interleave([1, 2, 3, 4], ["a", "b"]) == [1, "a", 2, "b", 3, 4]
    assert multistart.interleave([], ["a"]) == ["a"]
    assert multistart.interleave([1], []) == [1]


def test_the_report_reads_every_methods_store_and_names_the_agreement(search, tmp_path):
    from quadgym.app.report.page import conditions_rows
    from quadgym.app.store_reader import load_store

    table = load_store(search.out)
    (run,) = table.conditions
    best = table.best(run.key)
    assert best.cost_of_transport == pytest.approx(search.best.cost_of_transport, rel=1e-12)
    methods = {o.folder.split("/")[0] for o in table.of(run.key) if "/" in o.folder}
    assert methods <= {"templates", "proposer"} and methods  # warm-start optima are read
    (row,) = conditions_rows(table)
    assert row["agreement"] == "+".join(search.agreement)
    assert row["best_method"] == search.summary.best.method and row["kink"] is False
