"""``quadgym report`` on hand-built stores: the table, the figures, the paper values, old stores.

No optimiser runs: records are written by hand with known costs and gait readouts, and the
figures that need strides get hand-made trajectories saved as ordinary solution files.
"""

import csv
import json
from dataclasses import asdict

import numpy as np
import pytest

from quadgym import paper_values
from quadgym.app.cli import main
from quadgym.app.report import load_store, write_report
from quadgym.gait import analyse_gait
from quadgym.morphology import PRESETS
from quadgym.optim.collocated_stride import CollocatedStride
from quadgym.optim.solution_file import save_solution
from quadgym.trajectory import HIND, Trajectory

SINGLEFOOT = (0.0, 0.5, 0.25, 0.75)
TROT = (0.0, 0.5, 0.5, 0.0)


def stride(name, touchdowns, duty, speed=None, c1d=3e-3):
    """One stride of preset ``name``: each limb's force a double hump (walk, duty > 0.5) or a
    half sine (run) from its touchdown, the trunk level at constant speed."""
    p = PRESETS[name]
    m, cond = p.morphology, p.condition(speed, force_rate_coefficient_dalmatian=c1d)
    t = np.linspace(0.0, 1.0, 401)
    progress = ((t[:, None] - np.asarray(touchdowns)) % 1.0) / duty
    s = np.clip(progress, 0.0, 1.0)
    shape = np.sin(np.pi * s) + (0.3 * np.sin(3 * np.pi * s) if duty > 0.5 else 0.0)
    force = np.where(progress < 1.0, 0.6 * shape, 0.0)
    offset = np.where(HIND, -m.hip_offset, m.shoulder_offset)
    mid = np.asarray(touchdowns) + duty / 2
    d = cond.stride_length
    foot = offset + d * (mid + np.round(t[:, None] - mid))
    trunk = np.zeros((t.size, 6))
    trunk[:, 0], trunk[:, 1], trunk[:, 3] = d * t, 0.8 * m.hind_leg_length, d
    return Trajectory(t, trunk, force, foot, m, cond)


def gait(name, hl, pl, fl, duty=(0.6, 0.6, 0.6, 0.6), humps=(2, 2), swapped=False, mech="walk"):
    """A gait readout as ``GaitSummary.as_dict`` writes it."""
    limbs = ("LH", "RH", "LF", "RF")
    return {
        "threshold": 0.01,
        "gait": name,
        "mechanics": mech,
        "hind_lag": hl,
        "pair_lag": pl,
        "fore_lag": fl,
        "forelimbs_swapped": swapped,
        "touchdown": dict.fromkeys(limbs, 0.0),
        "liftoff": dict.fromkeys(limbs, 0.5),
        "duty_factor": dict(zip(limbs, duty, strict=True)),
        "grf_humps": {"fore": humps[0], "hind": humps[1]},
        "stiffness": {"fore": 5.0, "hind": 5.0},
    }


def record(seed, cost, gait_dict, valid=True, share=0.24, intervals=24):
    return {
        "seed": seed,
        "valid": valid,
        "cost_of_transport": cost,
        "validity": {
            "valid": valid,
            "reasons": [] if valid else ["mesh_error 1e-2 > 1e-3"],
            "cost": {
                "work": cost * (1 - share),
                "force_rate": cost * share,
                "total": cost,
                "force_rate_share": share,
            },
        },
        "gait": gait_dict,
        "stages": [],
        "iterations": 100,
        "seconds": 1.0,
        "nlp": {"intervals": intervals, "degree": 3},
    }


def write_solve(folder, sub, seed, rec, trajectory=None):
    """Write a record (and, with ``trajectory``, its solution file) into ``folder/sub``."""
    (folder / sub).mkdir(parents=True, exist_ok=True)
    if trajectory is not None:
        dummy = CollocatedStride(
            np.full(2, 0.5), 3, np.zeros((16, 7)), np.zeros((21, 6)), np.zeros(4)
        )
        meta = {
            "morphology": asdict(trajectory.morphology),
            "condition": asdict(trajectory.condition),
            **rec,
        }
        save_solution(folder / sub / f"guess_{seed:06d}.npz", dummy, trajectory, meta)
    (folder / sub / f"guess_{seed:06d}.json").write_text(json.dumps(rec))


def run_json(name, speed=None, c1d=3e-3):
    p = PRESETS[name]
    cond = p.condition(speed, force_rate_coefficient_dalmatian=c1d)
    return {"morphology": asdict(p.morphology), "condition": asdict(cond), "settings": "x"}


#: The fake c'_1D sweep: c'_1D -> (J_tot of seeds 0, 1; refined J_tot of seed 0, share).
C1D_SWEEP = {
    3e-5: (0.15, 0.17, 0.14, 0.11),
    3e-3: (0.20, 0.25, 0.19, 0.25),
    1e-2: (0.26, 0.3, 0.25, 0.35),
}
#: The fake Malinois speed sweep: U'_H -> [(J_tot, gait readout), ...] (valid optima).
SPEEDS = {
    0.4: [
        (0.21, gait("singlefoot", 0.5, 0.25, 0.5)),
        (0.22, gait("singlefoot", 0.5, 0.25, 0.5, swapped=True)),
        (0.30, gait("asymmetric", 0.2, 0.4, 0.7)),
    ],
    1.0: [
        (0.40, gait("trot", 0.5, 0.5, 0.5, (0.45,) * 4, (1, 1), mech="run")),
        (0.41, gait("trot", 0.5, 0.52, 0.5, (0.45,) * 4, (1, 1), mech="run")),
    ],
    2.8: [
        (0.55, gait("trot", 0.48, 0.55, 0.52, (0.3,) * 4, (1, 1), mech="run")),
        (0.57, gait("asymmetric", 0.3, 0.6, 0.7, (0.3,) * 4, (1, 1), mech="run")),
        (0.60, gait("incomplete: RH never lifts off", None, None, None, (0.3,) * 4, (1, 0))),
    ],
}


#: A condition listed in sweep.json whose folder does not exist yet.
NOT_RUN = "malinois/U1.500_c1D3.0e-03"


def build_sweep(root):
    """A sweep store: a Dalmatian c'_1D sweep, a Malinois speed sweep, two more Table 2 cases."""
    conditions = []

    def add(key, name, speed=None, c1d=3e-3):
        folder = root / "conditions" / key
        run = run_json(name, speed, c1d)
        folder.mkdir(parents=True)
        (folder / "run.json").write_text(json.dumps(run))
        conditions.append({"key": key, "preset": name, **run})
        return folder

    for c1d, (j0, j1, refined, share) in C1D_SWEEP.items():
        folder = add(f"dalmatian/U0.390_c1D{c1d:.1e}", "dalmatian", c1d=c1d)
        tr = stride("dalmatian", SINGLEFOOT, 0.6 + 10 * c1d, c1d=c1d)
        walk = analyse_gait(tr).as_dict()
        write_solve(folder, "solves", 0, record(0, j0, walk, share=share), tr)
        write_solve(folder, "solves", 1, record(1, j1, gait("trot", 0.5, 0.5, 0.5)), None)
        write_solve(folder, "solves", 2, record(2, 0.1, walk, valid=False))  # invalid: not a row
        write_solve(folder, "refined", 0, record(0, refined, walk, share=share, intervals=48), tr)
    for speed, optima in SPEEDS.items():
        folder = add(f"malinois/U{speed:.3f}_c1D3.0e-03", "malinois", speed)
        for seed, (cost, g) in enumerate(optima):
            write_solve(folder, "solves", seed, record(seed, cost, g))
    for name, touchdowns, duty in (("ridgeback_mix", SINGLEFOOT, 0.67), ("labrador", TROT, 0.45)):
        folder = add(f"{name}/U{PRESETS[name].speed:.3f}_c1D3.0e-03", name)
        tr = stride(name, touchdowns, duty)
        write_solve(folder, "solves", 0, record(0, 0.3, analyse_gait(tr).as_dict()), tr)
    conditions.append({"key": NOT_RUN, "preset": "malinois", **run_json("malinois", 1.5)})
    (root / "sweep.json").write_text(json.dumps({"conditions": conditions}))
    return root


def build_old_run(folder):
    """A single-run store as an older version wrote it: no refined/, no solution files, records
    without mechanics, forelimbs_swapped, nlp and force_rate_share."""
    (folder / "run.json").parent.mkdir(parents=True)
    (folder / "run.json").write_text(json.dumps(run_json("dalmatian")))
    for seed, (cost, pl) in enumerate(((0.2, 0.24), (0.22, 0.3), (0.25, 0.12))):
        rec = record(seed, cost, gait("singlefoot", 0.5, pl, 0.5))
        for key in ("mechanics", "forelimbs_swapped"):
            del rec["gait"][key]
        del rec["nlp"], rec["validity"]["cost"]["force_rate_share"]
        write_solve(folder, "solves", seed, rec)
    write_solve(folder, "solves", 3, {"seed": 3, "valid": True, "cost_of_transport": 0.3})
    return folder


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    return build_sweep(tmp_path_factory.mktemp("sweep"))


@pytest.fixture(scope="module")
def sweep_report(sweep, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    return write_report(load_store(sweep), out)


# -- the table ---------------------------------------------------------------------------------
def test_table_has_every_valid_optimum_refined_first(sweep):
    table = load_store(sweep)
    assert table.kind == "sweep"
    assert [c.key for c in table.conditions][-1] == NOT_RUN
    dal = table.of("dalmatian/U0.390_c1D3.0e-03")
    assert [(o.seed, o.folder) for o in dal] == [(0, "refined"), (1, "solves")]  # 2 invalid
    best = table.best("dalmatian/U0.390_c1D3.0e-03")
    assert (best.seed, best.cost, best.mesh_intervals) == (0, 0.19, 48)
    assert dal[1].relative_cost == pytest.approx(0.25 / 0.19)
    assert dal[1].cost_above_best == pytest.approx(0.25 - 0.19)
    assert best.force_rate_share == pytest.approx(0.25) and best.c1d == 3e-3
    malinois = table.of("malinois/U0.400_c1D3.0e-03")
    assert [o.relative_cost for o in malinois] == pytest.approx([1.0, 0.22 / 0.21, 0.30 / 0.21])
    assert [o.gait for o in malinois] == ["singlefoot", "singlefoot", "asymmetric"]
    assert malinois[1].raw_pair_lag == pytest.approx(0.75)  # swapped back: PL + FL
    assert malinois[1].duty_mean == pytest.approx(0.6)
    assert len(table.optima) == 3 * 2 + 3 + 2 + 3 + 2
    counts = {c.key: (c.guesses, c.valid, c.refined) for c in table.conditions}
    assert counts["dalmatian/U0.390_c1D3.0e-05"] == (3, 2, 1)
    assert counts[NOT_RUN] == (0, 0, 0)
    assert any(f"{NOT_RUN}: no folder" in note for note in table.notes)


def test_groups_for_the_figures(sweep):
    table = load_store(sweep)
    assert [c.c1d for c in table.force_rate_sweep()] == [3e-5, 3e-3, 1e-2]
    assert [c.speed for c in table.speed_sweep()] == [0.4, 1.0, 2.8]
    assert [c.preset for c in table.table2_cases()] == ["ridgeback_mix", "dalmatian", "labrador"]


# -- the report --------------------------------------------------------------------------------
FIGURES = (
    "fig3_grf_vs_force_rate.png",
    "fig4_force_rate_sweep.png",
    "fig5_ridgeback_mix.png",
    "fig5_dalmatian.png",
    "fig5_labrador.png",
    "fig8_speed_sweep.png",
    "fig9_lag_space.png",
    "fig10_cost_vs_speed.png",
)


def test_every_figure_is_drawn_when_the_data_exist(sweep_report):
    out = sweep_report.parent
    for name in FIGURES:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    text = sweep_report.read_text()
    for name in FIGURES:
        assert f"]({name})" in text
    assert "None: every figure was drawn." in text


def test_report_puts_the_papers_values_beside_the_measured_ones(sweep_report):
    out, text = sweep_report.parent, sweep_report.read_text()
    with open(out / "fig4_force_rate_sweep.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r["paper [%]"]) for r in rows] == pytest.approx([12, 24, 33])
    assert [float(r["force-rate share [%]"]) for r in rows] == pytest.approx([11, 25, 35])
    assert {r["Table 2 DFh"] for r in rows} == {"0.61"}
    assert "| 3e-05 | 0.14 | 11 | 12 |" in text
    with open(out / "fig5_table2_cases.csv") as fh:
        cases = {r["case"]: r for r in csv.DictReader(fh)}
    assert cases["labrador"]["Table 2 PL"] == "0.5" and cases["labrador"]["paper gait"] == "trot"
    assert cases["ridgeback_mix"]["Table 2 gait"] == "Walk in lateral couplets lateral sequence"
    with open(out / "fig10_cost_vs_speed.csv") as fh:
        cost = list(csv.DictReader(fh))
    assert [r["paper min"] for r in cost] == ["", "", "0.56"]
    assert [float(r["J_tot min"]) for r in cost] == pytest.approx([0.21, 0.40, 0.55])
    assert "between U'_H = 0.4 (singlefoot) and 1 (trot)" in text
    assert "between U'_H = 0.65 and 0.7" in text
    # every cited value says where the paper states it
    assert 'paragraph "The cost of the force rate penalty ..."' in text
    assert '0.56 (model): Results, paragraph "The difference in cost' in text


def test_figures_without_data_are_skipped_with_a_reason(tmp_path):
    folder = build_old_run(tmp_path / "old")
    table = load_store(folder)
    assert table.kind == "single run" and table.conditions[0].preset == "dalmatian"
    assert [o.seed for o in table.optima] == [0, 1, 2, 3]
    o = table.optima[3]
    assert o.gait is None and o.force_rate_share is None and o.relative_cost == pytest.approx(1.5)
    assert table.optima[0].force_rate_share == pytest.approx(0.24)  # force_rate / total
    assert table.optima[0].raw_pair_lag is None and table.optima[0].mesh_intervals is None
    report = write_report(table, tmp_path / "out")
    text = report.read_text()
    assert (tmp_path / "out" / "fig9_lag_space.png").exists()  # needs no stride
    assert "[0.5, 0.24, 0.5] transformed" in text  # no forelimbs_swapped: lags as stored
    for name in FIGURES:
        if name != "fig9_lag_space.png":
            assert not (tmp_path / "out" / name).exists(), name
    assert "Fig 3: needs valid optima at two c'_1D values or more" in text
    assert "Fig 5: no solution file (.npz)" in text
    assert "Fig 8: needs valid optima at two speeds or more" in text
    assert "Fig 10: needs valid optima at two speeds or more" in text
    assert "no refined/ folder" in text and "without a gait readout" in text


def test_cli_report(sweep, tmp_path, capsys):
    assert main(["report", str(sweep), "--out", str(tmp_path / "r")]) == 0
    assert (tmp_path / "r" / "report.md").exists()
    assert str(tmp_path / "r" / "report.md") in capsys.readouterr().out


@pytest.mark.parametrize("make", [lambda p: p / "missing", lambda p: p])
def test_cli_report_names_a_bad_store(make, tmp_path, capsys):
    bad = make(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["report", str(bad), "--out", str(tmp_path / "r")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("quadgym report: error: store ") and str(bad) in err
    assert not (tmp_path / "r").exists()


def test_paper_values_only_for_the_papers_cases(tmp_path):
    """A speed sweep of the Dalmatian (fixed D') is not the paper's Malinois case of Fig 8-10."""
    root = tmp_path / "sweep"
    entries = []
    for speed, cost, name in ((0.39, 0.2, "singlefoot"), (0.6, 0.3, "singlefoot")):
        key = f"dalmatian/U{speed:.3f}_c1D3.0e-03"
        run = run_json("dalmatian", speed)
        (root / "conditions" / key).mkdir(parents=True)
        (root / "conditions" / key / "run.json").write_text(json.dumps(run))
        write_solve(
            root / "conditions" / key, "solves", 0, record(0, cost, gait(name, 0.5, 0.25, 0.5))
        )
        entries.append({"key": key, "preset": "dalmatian", **run})
    (root / "sweep.json").write_text(json.dumps({"conditions": entries}))
    report = write_report(load_store(root), tmp_path / "out")
    text = report.read_text()
    assert (tmp_path / "out" / "fig8_speed_sweep.png").exists()
    assert "Not the paper's case (the Belgian Malinois" in text
    with open(tmp_path / "out" / "fig8_speed_sweep.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["paper gait"] for r in rows] == ["", ""]
    with open(tmp_path / "out" / "fig10_cost_vs_speed.csv") as fh:
        assert [r["paper min"] for r in csv.DictReader(fh)] == ["", ""]


def test_paper_values_say_where_the_paper_states_them():
    stated = [
        *paper_values.DALMATIAN_MODEL.values(),
        *paper_values.FORCE_RATE_SHARE.values(),
        *paper_values.SPEED_SWEEP.values(),
        *paper_values.COST_OF_TRANSPORT.values(),
        *paper_values.FIG9_CLUSTERS.values(),
        *(v for case in paper_values.FIG5_MODEL.values() for v in case.values()),
    ]
    for s in stated:
        assert s.where and s.quote and s.kind in ("model", "empirical")
    assert paper_values.force_rate_share_at(3e-3).value == 0.24
    assert paper_values.force_rate_share_at(1e-3) is None
    assert set(paper_values.speed_statements(0.4)) == {"gait", "pair_lag", "duty_factor"}
    assert paper_values.speed_statements(1.0)["gait"].value == "trot"
    assert paper_values.speed_statements(2.8)["cost_of_transport"].value == 0.56
    assert paper_values.SPEED_SWEEP["walk_trot_transition"].text() == "0.65-0.7"
