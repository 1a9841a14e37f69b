"""``quadgym report`` of several trunk variants' speed sweeps, on hand-built stores."""

import json
from dataclasses import asdict, replace

import pytest
from solve_records import gait_summary, solve_record

from quadgym.app.cli import main
from quadgym.app.report import load_store
from quadgym.app.report.trunk_comparison import (
    comparison_rows,
    trunk_label,
    write_trunk_comparison,
)
from quadgym.morphology import PRESETS, Trunk

TROT = gait_summary("trot", 0.5, 0.5, 0.5, mechanics="run")
GALLOP = gait_summary("rotary gallop", 0.1, 0.5, 0.9, mechanics="run")


def build(root, trunk, optima):
    """A Malinois speed sweep with ``trunk``: ``optima`` maps U'_H to [(J_tot, gait), ...]."""
    p = PRESETS["malinois"]
    body = replace(p.morphology, trunk=trunk)
    conditions = []
    for speed, found in optima.items():
        key = f"malinois_{trunk.label()}/U{speed:.3f}"
        run = {"morphology": body.as_dict(), "condition": asdict(p.condition(speed))}
        folder = root / "conditions" / key
        (folder / "solves").mkdir(parents=True)
        (folder / "run.json").write_text(json.dumps({**run, "settings": "x"}))
        for seed, (cost, gait) in enumerate(found):
            record = solve_record(seed, cost, gait=gait)
            (folder / "solves" / f"guess_{seed:06d}.json").write_text(record.to_json())
        conditions.append({"key": key, "preset": "malinois", **run})
    (root / "sweep.json").write_text(json.dumps({"conditions": conditions}))
    return root


@pytest.fixture
def stores(tmp_path):
    rigid = build(
        tmp_path / "rigid",
        Trunk(),
        {1.0: [(0.40, TROT), (0.45, GALLOP)], 2.8: [(0.56, TROT), (0.58, GALLOP)]},
    )
    sprung = build(
        tmp_path / "sprung",
        Trunk("elastic", stiffness=5.0),
        {1.0: [(0.36, TROT)], 2.8: [(0.52, TROT), (0.50, GALLOP)]},
    )
    return rigid, sprung


def test_rows_compare_the_best_symmetrical_and_asymmetrical_optimum_per_speed(stores):
    tables = [load_store(s) for s in stores]
    assert [trunk_label(t) for t in tables] == ["rigid", "elastic-k5"]
    rows = {(r["trunk"], r["speed"]): r for r in comparison_rows(tables)}
    fast = rows["elastic-k5", 2.8]
    assert fast["gait"] == "rotary gallop"
    assert fast["best_symmetrical"] == pytest.approx(0.52)
    assert fast["best_asymmetrical"] == pytest.approx(0.50)
    assert fast["asymmetrical_above_symmetrical"] == pytest.approx(0.50 / 0.52 - 1)
    slow = rows["elastic-k5", 1.0]
    assert slow["best_asymmetrical"] is None
    assert rows["rigid", 2.8]["asymmetrical_above_symmetrical"] == pytest.approx(0.58 / 0.56 - 1)


def test_the_command_writes_the_comparison_and_states_the_answer(stores, tmp_path, capsys):
    out = tmp_path / "comparison"
    assert main(["report", str(stores[0]), str(stores[1]), "--out", str(out)]) == 0
    page = (out / "trunks.md").read_text()
    assert "- rigid: the optimum is asymmetrical at no speed." in page
    assert (
        "- elastic-k5: the optimum is asymmetrical at 1 of 2 speeds: 2.8 (rotary gallop, " in page
    )
    assert "J_tot -10.7 % to -10.0 % against the rigid trunk's optimum at the 2 speeds" in page
    assert (out / "trunk_fig8c_lags.png").stat().st_size > 0
    assert (out / "trunk_cost_of_transport.png").stat().st_size > 0
    assert (stores[0] / "report" / "report.md").is_file()


def test_several_stores_need_an_out_folder_and_one_body(stores, tmp_path):
    with pytest.raises(SystemExit):
        main(["report", str(stores[0]), str(stores[1])])
    other = build(tmp_path / "other", Trunk("active"), {1.0: [(0.4, TROT)]})
    run = json.loads((other / "sweep.json").read_text())
    run["conditions"][0]["morphology"]["fore_mass"] = 0.5
    (other / "sweep.json").write_text(json.dumps(run))
    with pytest.raises(ValueError, match="more than one body"):
        write_trunk_comparison([load_store(s) for s in (*stores, other)], tmp_path / "x")


def test_stores_of_one_trunk_join_their_speeds(stores, tmp_path):
    more = build(tmp_path / "sprung-more", Trunk("elastic", stiffness=5.0), {1.5: [(0.45, TROT)]})
    again = build(tmp_path / "sprung-again", Trunk("elastic", stiffness=5.0), {1.0: [(0.37, TROT)]})
    tables = [load_store(s) for s in (*stores, more, again)]
    rows = [r for r in comparison_rows(tables) if r["trunk"] == "elastic-k5"]
    assert [r["speed"] for r in rows] == [1.0, 1.5, 2.8]
    assert rows[0]["cost_of_transport"] == pytest.approx(0.36)  # the lower of the two at 1.0


def test_an_optimum_is_replayed_and_its_spring_energy_read(tmp_path):
    """The trunk figures of a stored elastic optimum (a coarse solve): the independent
    integration and MuJoCo follow it, its spring returns what it stores."""
    from types import SimpleNamespace

    import numpy as np

    from quadgym.app.report.trunk_comparison import _trunk_figures
    from quadgym.optim.guess import random_guess
    from quadgym.optim.solution_file import save_solution
    from quadgym.optim.solve import SolverSettings, solve_stride
    from quadgym.optim.stride_trajectory import to_trajectory

    p = PRESETS["dalmatian"]
    m, c = replace(p.morphology, trunk=Trunk("elastic", stiffness=5.0)), p.condition()
    guess = random_guess(
        np.random.default_rng(4),  # valid on this coarse mesh
        c.stride_length,
        (m.hind_leg_length, m.fore_leg_length),
        SolverSettings().bounds,
        trunk=m.trunk,
    )
    solution = solve_stride(m, c, guess, SolverSettings().with_mesh((6, 6, 8, 16)))
    path = tmp_path / "guess_000002.npz"
    meta = {"morphology": m.as_dict(), "condition": asdict(c)}
    save_solution(path, solution.stride, to_trajectory(solution.stride, m, c), meta)
    figures = _trunk_figures(SimpleNamespace(solution=str(path), forelimbs_swapped=False))
    assert figures["integration_error"] < 5e-3 and figures["replay_error"] < 5e-3
    assert figures["spring_stored"] > 0
    assert figures["spring_returned"] == pytest.approx(figures["spring_stored"], rel=1e-2)
    assert 0.8 - 1e-6 <= figures["trunk_length_min"] < figures["trunk_length_max"] <= 1.2 + 1e-6
    assert figures["trunk_work"] == figures["trunk_force_rate"] == 0.0
