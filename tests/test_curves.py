"""Learning curves from run folders' evaluations.csv (quadgym.train.curves, quadgym curves)."""

import csv

import pytest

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
