"""The scripts of examples/ run as a user runs them (a subprocess from the repository root) and
print what their docstrings promise."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def _run(script: str, *arguments: str) -> str:
    env = {**os.environ, "MPLBACKEND": "Agg", "OMP_NUM_THREADS": "1"}
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *arguments],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_every_example_is_run_by_a_test():
    tested = set(re.findall(r'_run\("(\w+\.py)"', Path(__file__).read_text()))
    assert {path.name for path in EXAMPLES.glob("*.py")} == tested


def test_the_small_solve_stores_and_prints_its_optimum(tmp_path):
    out = tmp_path / "store"
    printed = _run("solve_small_mesh.py", str(out))
    summary = json.loads((out / "summary.json").read_text())
    assert f"valid solves: {summary['valid_guesses']} of 2" in printed
    assert summary["best"] is not None, printed
    assert f"| {summary['best']['cost_of_transport']:.4f} |" in printed
    assert sorted(p.name for p in (out / "figures").iterdir()) == [
        "force_length.png",
        "gait_diagram.png",
        "grf.png",
        "stick_figures.png",
    ]


def test_the_env_rollout_trots_and_reads_its_gait():
    printed = _run("roll_out_env.py")
    assert "pattern: duty 0.40, fore phase 0.50" in printed
    assert len(re.findall(r"^stride \d: reward", printed, re.MULTILINE)) == 5
    assert "last stride: trot (run), pair lag 0.50" in printed


def test_the_stored_optimum_is_read_back_at_its_stored_cost(tmp_path):
    printed = _run("analyse_stored_optimum.py", "tests/data/labrador_trot.npz", str(tmp_path))
    recomputed, stored = re.search(r"J_tot = (\S+) \(stored: (\S+)\)", printed).groups()
    assert recomputed == stored == "0.4405"
    assert "gait: trot, run mechanics" in printed
    assert len(list(tmp_path.glob("*.png"))) == 4


@pytest.mark.parametrize("script", sorted(p.name for p in EXAMPLES.glob("*.py")))
def test_each_example_says_how_to_run_it(script):
    assert f"Run: ``python examples/{script}" in (EXAMPLES / script).read_text()
