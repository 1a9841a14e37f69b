"""The baseline table of trained agents (quadgym.train.baselines): what holds the speed, the
aggregation per env id and algorithm, and reading both kinds of agent folder."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from quadgym.train.baselines import Agent, baseline_table, evaluate_agent, find_agents  # noqa: E402
from quadgym.train.policies import POLICIES  # noqa: E402


def _row(seed, holds, cot=0.5, ret=100.0, gait="trot", algo="sac"):
    return {
        "env_id": "quadgym/QuadrupedTracking-Labrador-v0",
        "algo": algo,
        "seed": seed,
        "timesteps": 1000,
        "wall_seconds": 120.0,
        "episode_return": ret,
        "strides": 20 if holds else 3,
        "holds_speed": holds,
        "speed_ratio": 1.0,
        "cost_of_transport": cot,
        "gap": cot / 0.44,
        "gait": gait,
    }


def test_a_seed_holds_only_if_every_episode_holds_and_figures_come_from_holding_episodes():
    rows = [_row(0, True, 0.5, 300.0), _row(0, True, 0.6, 302.0)]
    rows += [_row(1, True, 0.9), _row(1, False, 5.0, gait="asymmetric")]
    rows += [_row(2, True, 0.46, algo="ppo")]
    by_algo = {r["algo"]: r for r in baseline_table(rows)}
    sac = by_algo["sac"]
    assert (sac["seeds"], sac["seeds_holding"]) == (2, 1)
    assert sac["episode_return"].startswith("301.0 +- 1.0, ")
    # per-seed means over the holding episodes only: seed 0 0.55, seed 1 0.9 (not 2.95)
    assert sac["cost_of_transport"] == "0.550-0.900"
    assert sac["gaits"] == "trot 3"
    assert sac["wall_minutes"] == "2.0"
    assert by_algo["ppo"]["gap"] == f"{0.46 / 0.44:.2f}"


def test_the_shipped_agent_holds_the_speed_at_the_gap_of_its_reference():
    agent = Agent.read(POLICIES / "labrador-tracking")
    assert (agent.algo, agent.seed, agent.timesteps) == ("ppo", 1, 1_500_000)
    assert math.isnan(agent.wall_seconds)
    (row,) = evaluate_agent(agent, episodes=1)
    assert row["holds_speed"] and row["strides"] == 20 and not row["fell"]
    assert row["speed_error"] < 0.05
    assert row["optimum"] == pytest.approx(0.44053, abs=1e-5)  # the reference stride's J_tot
    assert row["gap"] == pytest.approx(row["cost_of_transport"] / row["optimum"])
    assert 300 < row["episode_return"] < 400
    (strict,) = evaluate_agent(agent, episodes=1, tolerance=row["speed_error"] / 2)
    assert not strict["holds_speed"]


def test_an_agent_of_a_footfall_env_is_evaluated_in_strides():
    """The footfall envs step once per stride: a full episode is their 20 steps."""
    agent = Agent.read(POLICIES / "dalmatian")
    assert agent.env_id == "quadgym/Footfall-Dalmatian-v0"
    (row,) = evaluate_agent(agent, episodes=1)
    assert row["strides"] == 20 and not row["fell"] and row["holds_speed"]
    assert math.isnan(row["optimum"])  # the env replays no reference stride


def test_bad_arguments_and_folders_are_named(tmp_path):
    agent = Agent.read(POLICIES / "labrador-tracking")
    with pytest.raises(ValueError, match="episodes"):
        evaluate_agent(agent, episodes=0)
    with pytest.raises(ValueError, match="tolerance"):
        evaluate_agent(agent, tolerance=1.5)
    with pytest.raises(ValueError, match="holds no policy folder and no RL Zoo run"):
        find_agents([tmp_path])
    with pytest.raises(ValueError, match="neither a policy folder"):
        Agent.read(tmp_path)


def test_a_log_folder_is_searched_for_its_agents(tmp_path):
    import shutil

    for name in ("labrador-tracking", "dalmatian-tracking"):
        shutil.copytree(POLICIES / name, tmp_path / "ppo" / name)
    agents = find_agents([tmp_path])
    assert [Path(a.folder).name for a in agents] == ["dalmatian-tracking", "labrador-tracking"]


def test_the_command_writes_the_tables(tmp_path, capsys):
    from quadgym.app.cli import main

    out = tmp_path / "table"
    args = ["baselines", str(POLICIES / "labrador-tracking"), "--episodes", "1", "--no-progress"]
    assert main([*args, "--out", str(out)]) == 0
    for name in ("baselines.csv", "baselines.md", "episodes.csv", "episodes.md"):
        assert (out / name).is_file()
    assert (
        "| quadgym/QuadrupedTracking-Labrador-v0 | ppo | 1 | 1 |"
        in (out / "baselines.md").read_text()
    )
    with pytest.raises(SystemExit) as exc:
        main([*args[:2], "--episodes", "0", "--out", str(out)])
    assert exc.value.code == 2 and "--episodes" in capsys.readouterr().err


def test_the_command_exits_0_naming_the_agents_that_held_no_speed(tmp_path, capsys):
    """The tables are the result: an agent none of whose seeds held the speed (here, by a
    tolerance no stride meets) is named in a line, and the command succeeds."""
    from quadgym.app.cli import main

    args = ["baselines", str(POLICIES / "labrador-tracking"), "--episodes", "1", "--no-progress"]
    assert main([*args, "--tolerance", "1e-12", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "| quadgym/QuadrupedTracking-Labrador-v0 | ppo | 1 | 0 |" in out
    assert "quadgym/QuadrupedTracking-Labrador-v0 ppo: no seed held the speed" in out


def test_an_agent_of_an_env_other_than_quadgyms_is_refused_naming_its_env(tmp_path):
    agent = Agent(tmp_path, "ppo", "CartPole-v1", {}, 0, 1, math.nan, tmp_path / "a.zip", None)
    with pytest.raises(ValueError, match="CartPole-v1 is no quadgym env"):
        evaluate_agent(agent, episodes=1)
