"""The loop of proposals, solves and cloning over morphologies (quadgym.train.loop): one tiny
round end to end, its table and next policy (cloned from training optima only), resume, the
env of a drawn body pinned to one condition, bad input."""

import csv
import json
import math
import shutil
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from solve_records import solve_record  # noqa: E402

from quadgym.app.cli import main  # noqa: E402
from quadgym.envs.footfall_asymmetric_v0 import FootfallAsymmetricEnv  # noqa: E402
from quadgym.envs.footfall_morphology_v0 import STRIDE_RELATION  # noqa: E402
from quadgym.morphology import PRESETS, Condition, Morphology  # noqa: E402
from quadgym.optim.record import best  # noqa: E402
from quadgym.optim.solve import SolverSettings  # noqa: E402
from quadgym.optim.store import ResultStore, RunDescription, condition_key  # noqa: E402
from quadgym.optim.validate import Tolerances  # noqa: E402
from quadgym.train.clone import (  # noqa: E402
    CloneSettings,
    clone,
    demonstration_from_record,
    demonstrations,
)
from quadgym.train.config import load_config  # noqa: E402
from quadgym.train.evaluate import env_at  # noqa: E402
from quadgym.train.loop import (  # noqa: E402
    BODY_RANGES,
    LoopRow,
    LoopSpec,
    relation_condition,
    run_loop,
    store_reference,
    training_morphologies,
    training_optima,
)

DATA = Path(__file__).parent / "data"
ENV = "quadgym/FootfallMorphology-v0"
TRAINING = (
    (Morphology(0.62, 0.90, 0.80), relation_condition(0.5)),
    (Morphology(0.66, 0.86, 0.75), relation_condition(1.2)),
)
HELDOUT = ((Morphology(0.63, 0.95, 0.85), relation_condition(0.8)),)
HELDOUT_KEY = condition_key(*HELDOUT[0])
#: Above any optimum there, so that the first valid polished proposal counts as reaching it.
REFERENCE = 1.0
TINY = {
    "rounds": 1,
    "warm": 1,
    "polish": 1,
    "polish_intervals": 8,
    "settings": SolverSettings().with_mesh((4, 4, 6, 8)),  # tiny meshes: seconds per solve
    "tolerances": Tolerances(mesh_error=1e-2, cost_gap=5e-2),
    "clone": CloneSettings(episodes=1, epochs=200, learning_rate=3e-3),
}


def _round0_policy(root: Path) -> Path:
    """A body-conditioned policy cloned from the two stored optima of tests/data, each moved
    onto the env's stride relation at its speed (its pattern unchanged)."""
    demos = []
    for name in ("dalmatian_singlefoot", "labrador_trot"):
        store = ResultStore(root / "study" / name)
        store.write(solve_record(3, 0.4, valid=True))
        shutil.copyfile(DATA / f"{name}.npz", store.solution_path(3))
        demo = demonstration_from_record(store.root, store.records()[0], name)
        assert demo.trajectory.morphology.fore_mass in (0.61, 0.66)  # at its own body
        moved = replace(demo.trajectory, condition=relation_condition(demo.speed))
        demos.append(replace(demo, trajectory=moved))
    config = replace(load_config("quadgym/FootfallAsymmetric-Malinois-v0", seed=0), env_id=ENV)
    clone(config, demos, root / "round0", CloneSettings(episodes=1, epochs=200))
    return root / "round0"


def _spec(**changes) -> LoopSpec:
    conditions = {"training": TRAINING, "heldout": HELDOUT, "references": {HELDOUT_KEY: REFERENCE}}
    return LoopSpec(**{**conditions, **TINY, **changes})


def _records(out: Path) -> dict[Path, float]:
    """Every stored solve and re-solve record, with its modification time."""
    return {p: p.stat().st_mtime_ns for p in sorted(out.glob("round_*/**/guess_*.json"))}


@pytest.fixture(scope="module")
def looped(tmp_path_factory):
    root = tmp_path_factory.mktemp("loop")
    policy = _round0_policy(root)
    start = time.perf_counter()
    result = run_loop(_spec(), root / "out", policy, progress=False)
    return root, policy, result, time.perf_counter() - start


def test_one_round_writes_its_table_figure_and_logs(looped):
    root, _, result, seconds = looped
    out = root / "out"
    print(f"one tiny round: {seconds:.1f} s")
    with (out / "loop.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 1 and list(rows[0]) == list(LoopRow.__dataclass_fields__)
    row = result.rows[0]
    assert (row.round, row.condition, row.guesses) == (0, HELDOUT_KEY, 1)
    assert row.stride_length == pytest.approx(STRIDE_RELATION(0.8))
    if row.valid_guesses:
        cost = row.polished_cost_of_transport
        assert row.relative_gap == pytest.approx((cost - REFERENCE) / REFERENCE)
        assert row.guesses_to_reference == 1  # the reference lies above it
    for name in ("loop.md", "loop.png", "loop.json"):
        assert (out / name).is_file()
    assert list((out / "tb").glob("events.out.tfevents.*"))
    for key in (*(condition_key(m, c) for m, c in TRAINING), HELDOUT_KEY):
        assert ResultStore(out / "round_0" / key).completed() == {0}
    assert result.policies == [root / "round0", out / "round_1" / "policy"]


def test_the_next_policy_is_cloned_from_training_optima_only(looped):
    from quadgym.train.ppo import load_policy

    root, _, result, _ = looped
    folder = root / "out" / "round_1" / "policy"
    with (folder / "demonstrations.csv").open() as fh:
        demos = {row["condition"]: float(row["cost_of_transport"]) for row in csv.DictReader(fh)}
    optima = {}
    for m, c in TRAINING:
        store = root / "out" / "round_0" / condition_key(m, c)
        top = best(ResultStore(store).records(), ResultStore(store).polished.records())
        if top is not None:
            optima[condition_key(m, c)] = top.cost_of_transport
    assert optima and demos == pytest.approx(optima)
    assert HELDOUT_KEY not in demos
    assert result.rows[0].demonstrations == len(optima)
    _, _, config = load_policy(folder)
    assert config.env_id == ENV


def test_a_loop_folder_is_a_study_of_its_training_optima_only(looped):
    root, *_ = looped
    with (root / "out" / "round_1" / "policy" / "demonstrations.csv").open() as fh:
        cloned = {row["condition"]: float(row["cost_of_transport"]) for row in csv.DictReader(fh)}
    demos = demonstrations(root / "out")
    assert {d.key: d.cost_of_transport for d in demos} == pytest.approx(cloned)
    assert HELDOUT_KEY not in {d.key for d in demos}


def test_a_rerun_solves_and_clones_nothing(looped, monkeypatch):
    root, policy, result, _ = looped
    before = _records(root / "out")
    assert before

    def fail(*args, **kwargs):
        raise AssertionError("solved or cloned again")

    monkeypatch.setattr("quadgym.optim.multistart.run_job", fail)
    monkeypatch.setattr("quadgym.optim.polish.run_polish", fail)
    monkeypatch.setattr("quadgym.train.clone.clone", fail)
    again = run_loop(_spec(), root / "out", policy, progress=False)
    assert _records(root / "out") == before
    assert again.rows == result.rows


def _earlier_key(m, c) -> str:
    """The one-folder key loops gave a condition (on the stride relation, l_B 1) before they
    shared the sweeps' keys."""
    return (
        f"mF{m.fore_mass:.4f}_lH{m.hind_leg_length:.4f}_lF{m.fore_leg_length:.4f}"
        f"_U{c.speed:.4f}_c1D{c.force_rate_coefficient_dalmatian:.1e}"
    )


def test_a_loop_written_with_the_earlier_keys_resumes_in_its_folders(looped, tmp_path, monkeypatch):
    root, policy, result, _ = looped
    out = tmp_path / "out"
    shutil.copytree(root / "out", out)
    keys = {condition_key(m, c): _earlier_key(m, c) for m, c in (*TRAINING, *HELDOUT)}
    for new, old in keys.items():
        (out / "round_0" / new).rename(out / "round_0" / old)
        (out / "round_0" / new).parent.rmdir()
    described = json.loads((out / "loop.json").read_text())
    for side in ("training", "heldout"):
        for pair in described[side]:
            pair["key"] = keys[pair["key"]]
    described["references"] = {keys[k]: v for k, v in described["references"].items()}
    (out / "loop.json").write_text(json.dumps(described))
    before = _records(out)
    assert before

    def fail(*args, **kwargs):
        raise AssertionError("solved or cloned again")

    monkeypatch.setattr("quadgym.optim.multistart.run_job", fail)
    monkeypatch.setattr("quadgym.optim.polish.run_polish", fail)
    monkeypatch.setattr("quadgym.train.clone.clone", fail)
    again = run_loop(_spec(), out, policy, progress=False)
    assert again.rows == result.rows
    assert _records(out) == before
    assert sorted(p.name for p in (out / "round_0").iterdir()) == sorted(keys.values())
    optima = {key: root for key, root, _ in training_optima(out)}
    assert optima and all(root.parent.name == "round_0" for root in optima.values())
    assert set(optima) <= {condition_key(m, c) for m, c in TRAINING}


def test_random_guesses_and_templates_at_training_conditions_teach_beside_the_proposals(
    looped, tmp_path
):
    """With random = 1 and templates = 1 each training condition also solves one random
    guess (round 0: seed 0) in its random/ store and the template suited first in its
    templates/ store, held-out ones neither, and the clone's demonstrations are the best over
    proposals, random guesses and templates."""
    from quadgym.train.templates import suited_templates

    root, policy, *_ = looped
    out = tmp_path / "out"
    run_loop(_spec(random=1, templates=1), out, policy, progress=False)
    optima = {}
    for m, c in TRAINING:
        proposals = out / "round_0" / condition_key(m, c)
        stores = [proposals, proposals / "random", proposals / "templates"]
        for store in stores[1:]:
            assert ResultStore(store).completed() == {0}
        run = json.loads((proposals / "templates" / "run.json").read_text())
        assert run["templates"] == suited_templates(m, c)
        solves = [x for store in stores for x in ResultStore(store).records()]
        polished = [x for store in stores for x in ResultStore(store).polished.records()]
        top = best(solves, polished)
        if top is not None:
            optima[condition_key(m, c)] = top.cost_of_transport
    for name in ("random", "templates"):
        assert not (out / "round_0" / HELDOUT_KEY / name).exists()
    with (out / "round_1" / "policy" / "demonstrations.csv").open() as fh:
        demos = {row["condition"]: float(row["cost_of_transport"]) for row in csv.DictReader(fh)}
    assert optima and demos == pytest.approx(optima)
    described = json.loads((out / "loop.json").read_text())
    assert (described["random"], described["templates"]) == (1, 1)
    # a loop without them describes itself as before they existed
    assert not {"random", "templates"} & set(json.loads((root / "out" / "loop.json").read_text()))


def test_env_at_pins_a_drawn_body_to_the_condition():
    m, c = Morphology(0.64, 0.97, 0.88, body_length=0.5), relation_condition(1.1)
    drawn = env_at(ENV, {"speed_range": [0.3, 2.8]}, m, c)
    fixed = FootfallAsymmetricEnv(
        morphology=m,
        speed=c.speed,
        stride_length=c.stride_length,
        force_rate_coefficient=c.force_rate_coefficient(m),
    )
    a, _ = drawn.reset(seed=4)
    b, _ = fixed.reset(seed=4)
    assert drawn.unwrapped.morphology == m and drawn.unwrapped.condition.speed == c.speed
    shared = b.size  # FootfallAsymmetricEnv's observation (without a target speed)
    np.testing.assert_array_equal(a[:shared], b)
    np.testing.assert_array_equal(a[-4:], [0.64, 0.97, 0.88, c.stride_length])
    action = np.linspace(-0.6, 0.6, 13).astype(np.float32)
    a, reward_a, *_ = drawn.step(action)
    b, reward_b, *_ = fixed.step(action)
    np.testing.assert_array_equal(a[:shared], b)
    assert reward_a == reward_b


def test_env_at_pins_a_stride_off_the_relation_within_the_trained_scale():
    """The Dalmatian strides at 0.77 times the relation: a policy trained over stride scales
    0.7-1.1 is pinned to its D' (1.21); one trained on the relation alone refuses it."""
    dalmatian = PRESETS["dalmatian"]
    condition = dalmatian.condition(dalmatian.speed)
    env = env_at(ENV, {"stride_scale_range": (0.7, 1.1)}, dalmatian.morphology, condition)
    obs, _ = env.reset(seed=0)
    assert math.isclose(env.unwrapped.condition.stride_length, 1.21, rel_tol=1e-12)
    assert math.isclose(obs[-1], 1.21, rel_tol=1e-12)
    assert env.unwrapped.morphology == dalmatian.morphology
    with pytest.raises(ValueError, match=r"0.77.. times .*stride_scale_range \[1.0, 1.0\]"):
        env_at(ENV, {}, dalmatian.morphology, condition)


@pytest.mark.parametrize(
    ("morphology", "condition", "message"),
    [
        (Morphology(0.62, 0.9, 0.8), Condition(0.8, 2.0), r"0.9398 times .*stride_scale_range"),
        (Morphology(0.50, 0.9, 0.8), relation_condition(0.8), "fore_mass_range"),
        (Morphology(0.62, 0.9, 0.8), relation_condition(3.0), "speed_range"),
    ],
)
def test_env_at_refuses_a_condition_off_the_drawn_body_env(morphology, condition, message):
    with pytest.raises(ValueError, match=message):
        env_at(ENV, {}, morphology, condition)


def test_training_morphologies_fill_the_ranges_reproducibly():
    bodies = training_morphologies(6, seed=3)
    assert bodies == training_morphologies(6, seed=3) != training_morphologies(6, seed=4)
    for name, (low, high) in BODY_RANGES.items():
        values = sorted(getattr(b, name) for b in bodies)
        assert low <= values[0] and values[-1] <= high
        # a Latin hypercube: one body in each sixth of every range
        assert [int((v - low) / (high - low) * 6) for v in values] == list(range(6))
    with pytest.raises(ValueError, match="count"):
        training_morphologies(0)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"rounds": 0}, "rounds"),
        ({"warm": 0}, "warm"),
        ({"random": -1}, "random must be an integer >= 0"),
        ({"templates": -1}, "templates must be an integer >= 0"),
        ({"templates": 7}, r"templates must be an integer in \[0, 6\]"),
        ({"polish": -1}, "polish"),
        ({"polish_intervals": 1}, "polish_intervals"),
        ({"training": ()}, "training"),
        ({"heldout": TRAINING[:1], "references": {condition_key(*TRAINING[0]): 1.0}}, "must not"),
        ({"references": {}}, "references"),
        ({"references": {HELDOUT_KEY: -1.0}}, "references"),
        ({"references": {HELDOUT_KEY: math.nan}}, "references"),
    ],
)
def test_loop_spec_refuses_bad_input(changes, message):
    fields = {"training": TRAINING, "heldout": HELDOUT, "references": {HELDOUT_KEY: 1.0}}
    with pytest.raises(ValueError, match=message):
        LoopSpec(**{**fields, **TINY, **changes})


def test_a_reference_is_read_from_a_stored_study_of_the_condition(tmp_path):
    from quadgym.optim.gait_search import problem_job

    m, c = HELDOUT[0]
    other = replace(m, body_length=0.48)  # a preset's body length: the same problem
    store = ResultStore(tmp_path / "compare" / "random")
    store.check_run(RunDescription.of(problem_job(other, c, store.root)))
    store.write(solve_record(0, 0.31))
    store.write(solve_record(1, 0.2, valid=False))
    ResultStore(store.root).polished.write(solve_record(0, 0.305, polished_from=0.31))
    assert store_reference(tmp_path / "compare", m, c) == pytest.approx(0.305)
    assert store_reference(store.root) == pytest.approx(0.305)
    # a stride given on the command line as 1.72 is the relation's 1.04 + 1.36 * 0.5
    typed = ResultStore(tmp_path / "typed")
    walk = relation_condition(0.5)
    written = replace(walk, stride_length=1.72)
    assert written.stride_length != walk.stride_length
    typed.check_run(RunDescription.of(problem_job(m, written, typed.root)))
    typed.write(solve_record(0, 0.3))
    assert store_reference(typed.root, m, walk) == pytest.approx(0.3)
    with pytest.raises(ValueError, match="not the held-out"):
        store_reference(store.root, m, relation_condition(0.9))
    with pytest.raises(ValueError, match="holds no results store"):
        store_reference(tmp_path)


def test_run_loop_refuses_a_folder_without_a_policy(tmp_path):
    with pytest.raises(ValueError, match="round0_policy .* no policy folder"):
        run_loop(_spec(), tmp_path / "out", tmp_path, progress=False)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--warm", "0"], "warm must be an integer >= 1, got 0"),
        (["--random", "-1"], "random must be an integer >= 0, got -1"),
        (["--templates", "7"], "templates must be an integer in [0, 6]"),
        (["--polish-intervals", "1"], "polish_intervals must be an integer >= 2, got 1"),
        (["--jobs", "0"], "jobs must be an integer >= 1, got 0"),
        (["--heldout", "0.6,0.9,0.8"], "--heldout must be a semicolon list"),
        (["--reference", "0.3;0.4"], "--reference must give 1 entries"),
        (["--train-speeds", "fast"], "--train-speeds"),
        (["--train-stride-scales", "0"], "stride_scale must be > 0, got 0.0"),
        (["--heldout", "0.6,0.9,0.8,1.0,2.0,3"], "four or five numbers each"),
    ],
)
def test_loop_command_refuses_bad_input(tmp_path, capsys, argv, message):
    base = {"--policy": str(tmp_path), "--heldout": "0.6,0.9,0.8,1.0", "--reference": "0.3"}
    given = dict(zip(argv[::2], argv[1::2], strict=True))
    args = [item for flag, value in {**base, **given}.items() for item in (flag, value)]
    with pytest.raises(SystemExit) as exit_:
        main(["loop", *args, "--out", str(tmp_path / "out"), "--no-progress"])
    assert exit_.value.code == 2
    assert message in capsys.readouterr().err


def test_teachers_teach_every_clone_beside_the_training_optima(looped, tmp_path):
    """A loop at one training condition, taught also by a stored study (the tiny loop's
    folder: optima at both training conditions), clones from the study's optimum at the
    other condition too, and records the study in loop.json."""
    root, policy, *_ = looped
    teacher = root / "out"
    out = tmp_path / "out"
    run_loop(_spec(training=TRAINING[:1], teachers=[teacher]), out, policy, progress=False)
    with (out / "round_1" / "policy" / "demonstrations.csv").open() as fh:
        cloned = {row["condition"]: float(row["cost_of_transport"]) for row in csv.DictReader(fh)}
    own = best(
        ResultStore(out / "round_0" / condition_key(*TRAINING[0])).records(),
        ResultStore(out / "round_0" / condition_key(*TRAINING[0])).polished.records(),
    )
    taught = {d.key: d.cost_of_transport for d in demonstrations(teacher)}
    other = condition_key(*TRAINING[1])
    assert cloned[other] == pytest.approx(taught[other])
    mine = [cost for key, cost in cloned.items() if key != other]  # the one problem both solve
    assert mine == pytest.approx([min(own.cost_of_transport, taught[condition_key(*TRAINING[0])])])
    assert json.loads((out / "loop.json").read_text())["teachers"] == [str(teacher.resolve())]
    assert "teachers" not in json.loads((teacher / "loop.json").read_text())


def test_teachers_must_not_solve_a_held_out_condition(looped, tmp_path):
    root, policy, *_ = looped
    spec = _spec(
        training=TRAINING[:1],
        heldout=TRAINING[1:],
        references={condition_key(*TRAINING[1]): 1.0},
        teachers=[root / "out"],
    )
    with pytest.raises(ValueError, match="teachers must not solve a held-out condition"):
        run_loop(spec, tmp_path / "out", policy, progress=False)
    assert not (tmp_path / "out").exists()
