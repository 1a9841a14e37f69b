"""Learning curves from run folders' evaluations.csv, and RL Zoo run folders' evaluations.npz of
every env family (quadgym.train.curves, quadgym curves)."""

import csv

import numpy as np
import pytest
import yaml

pytest.importorskip("matplotlib")

from quadgym.app.cli import main  # noqa: E402
from quadgym.train.curves import CURVES, learning_curves, read_evaluations  # noqa: E402


def _run(folder, rows):
    folder.mkdir()
    with (folder / "evaluations.csv").open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=["timesteps", *(n for n, _ in CURVES), "gait"])
        writer.writeheader()
        writer.writerows(rows)
    return folder


def _rows(costs):
    return [
        {
            "timesteps": 1000 * (i + 1),
            "cost_of_transport": c,
            "speed_ratio": 1.0,
            "strides": 20,
            "gait": "trot",
        }
        for i, c in enumerate(costs)
    ]


def test_each_run_is_a_line_on_every_axis(tmp_path):
    a = _run(tmp_path / "s0", _rows([0.9, 0.6, 0.5]))
    b = _run(tmp_path / "s1", _rows([0.8, 0.7]))
    assert read_evaluations(a)["cost_of_transport"] == [0.9, 0.6, 0.5]
    fig = learning_curves([a, b], optimum=0.44)
    cost_axis = fig.axes[0]
    lines = [line for line in cost_axis.get_lines() if line.get_label() in ("s0", "s1")]
    assert [list(line.get_ydata()) for line in lines] == [[0.9, 0.6, 0.5], [0.8, 0.7]]
    assert list(lines[0].get_xdata()) == [1000, 2000, 3000]
    assert len(fig.axes) == len(CURVES)


def test_the_command_writes_the_figure_and_refuses_a_folder_without_evaluations(tmp_path, capsys):
    run = _run(tmp_path / "s0", _rows([0.9, 0.6]))
    assert main(["curves", str(run), "--optimum", "0.44", "--out", str(tmp_path / "c.png")]) == 0
    assert (tmp_path / "c.png").stat().st_size > 0
    with pytest.raises(SystemExit):
        main(["curves", str(tmp_path), "--out", str(tmp_path / "d.png")])
    assert "holds no evaluations.csv" in capsys.readouterr().err


#: Env steps per stride of each env family (the footfall families step once per stride).
STEPS_PER_STRIDE = {
    "Quadruped": 50,
    "QuadrupedSymmetric": 50,
    "QuadrupedTracking": 50,
    "Footfall": 1,
    "FootfallAsymmetric": 1,
    "FootfallMorphology": 1,
}


def _family_ids() -> dict[str, str]:
    """One registered id per env family (the name before the preset)."""
    pytest.importorskip("mujoco")
    from gymnasium.envs.registration import parse_env_id

    from quadgym import ENV_IDS

    return {parse_env_id(env_id)[1].split("-")[0]: env_id for env_id in ENV_IDS}


def _zoo_run(logs, env_id, ep_lengths):
    """A tiny RL Zoo run folder of PPO on ``env_id``, as rl_zoo3.train lays it out, with an
    evaluations.npz of the given episode lengths (one row per evaluation)."""
    name = env_id.replace("/", "-")
    run = logs / "ppo" / f"{name}_1"
    (run / name).mkdir(parents=True)
    (run / f"{name}.zip").write_bytes(b"")
    (run / name / "args.yml").write_text(yaml.safe_dump({"algo": "ppo", "env": env_id, "seed": 0}))
    (run / name / "config.yml").write_text(yaml.safe_dump({"n_timesteps": 2000, "env_kwargs": {}}))
    lengths = np.array(ep_lengths)
    np.savez(
        run / "evaluations.npz",
        timesteps=np.arange(1, len(lengths) + 1) * 1000,
        results=np.zeros(lengths.shape),
        ep_lengths=lengths,
    )
    return run


def test_every_env_family_has_an_entry_here():
    assert set(_family_ids()) == set(STEPS_PER_STRIDE)


@pytest.mark.parametrize("family", sorted(STEPS_PER_STRIDE))
def test_zoo_runs_of_every_env_family_give_strides_survived(family, tmp_path, capsys):
    env_id = _family_ids()[family]
    per = STEPS_PER_STRIDE[family]
    run = _zoo_run(tmp_path, env_id, [[20 * per, 10 * per], [20 * per, 20 * per]])
    curves = read_evaluations(run)
    assert curves["timesteps"] == [1000.0, 2000.0]
    assert curves["strides"] == [15.0, 20.0]
    out = tmp_path / f"{family}.png"
    assert main(["curves", str(run), "--out", str(out)]) == 0
    assert out.stat().st_size > 0 and str(out) in capsys.readouterr().out


def test_a_zoo_run_of_a_renamed_id_is_read_as_its_task_with_a_one_line_notice(tmp_path, capsys):
    run = _zoo_run(tmp_path, "quadgym/Quadruped-Labrador-v1", [[1000, 500]])
    assert read_evaluations(run)["strides"] == [15.0]
    assert read_evaluations(run)["strides"] == [15.0]
    (notice,) = capsys.readouterr().err.splitlines()  # once per file
    assert "names quadgym/Quadruped-Labrador-v1" in notice
    assert "registered as quadgym/QuadrupedTracking-Labrador-v0" in notice
