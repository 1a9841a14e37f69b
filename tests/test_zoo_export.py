"""A policy folder laid out as an RL Zoo run (quadgym.train.zoo_export, quadgym zoo-export)."""

import pytest
import yaml

from quadgym.app.cli import main
from quadgym.train.config import TrainConfig
from quadgym.train.policies import POLICIES
from quadgym.train.zoo_export import export_for_zoo, zoo_name


def test_the_run_has_the_zoo_layout_and_the_policy_settings(tmp_path):
    policy = POLICIES / "labrador-tracking"
    run = export_for_zoo(policy, tmp_path)
    name = zoo_name("quadgym/QuadrupedTracking-Labrador-v0")
    assert run == tmp_path / "ppo" / f"{name}_1" and name == "quadgym-QuadrupedTracking-Labrador-v0"
    assert (run / f"{name}.zip").read_bytes() == (policy / "policy.zip").read_bytes()
    assert (run / name / "vecnormalize.pkl").is_file()
    saved = yaml.safe_load((run / name / "config.yml").read_text())
    config = TrainConfig.read(policy / "config.yml")
    assert saved["env_kwargs"] == config.env_kwargs
    assert saved["normalize"] == (config.normalize or True)
    with pytest.raises(ValueError, match="exists: choose another exp_id"):
        export_for_zoo(policy, tmp_path)


def test_bad_input_is_refused_by_name(tmp_path, capsys):
    with pytest.raises(ValueError, match="is no policy folder: it lacks policy.zip"):
        export_for_zoo(tmp_path, tmp_path / "logs")
    with pytest.raises(ValueError, match="exp_id must be an integer >= 1"):
        export_for_zoo(POLICIES / "labrador-tracking", tmp_path / "logs", exp_id=0)
    argv = ["zoo-export", str(POLICIES / "dalmatian-tracking"), "--out", str(tmp_path / "z")]
    assert main(argv) == 0
    assert "quadgym-QuadrupedTracking-Dalmatian-v0_1" in capsys.readouterr().out
