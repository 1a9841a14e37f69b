"""A multistart or a comparison over speeds killed with SIGKILL and restarted solves every
guess exactly once."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from quadgym.optim.record import SolveRecord
from quadgym.optim.solution_file import load_stride, load_trajectory

GUESSES = 3


def command(out: Path) -> list[str]:
    return [
        sys.executable,
        "-m",
        "quadgym.app.cli",
        "solve",
        "--preset",
        "dalmatian",
        "--guesses",
        str(GUESSES),
        "--jobs",
        "2",
        "--mesh",
        "6,6,8,12",
        "--mesh-tolerance",
        "1e-2",
        "--polish",
        "1",
        "--polish-intervals",
        "12",
        "--no-progress",
        "--out",
        str(out),
    ]


def children(pid: int) -> list[int]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(p) for p in path.read_text().split()] if path.exists() else []


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    stat = Path(f"/proc/{pid}/stat")
    return stat.exists() and stat.read_text().split()[2] != "Z"


def test_sigkill_and_restart_solves_each_guess_once(tmp_path):
    out = tmp_path / "run"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen(
        command(out), env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    deadline = time.time() + 300
    while not list(out.glob("solves/guess_*.json")):
        assert proc.poll() is None, "the run ended before it could be killed"
        assert time.time() < deadline, "no solve completed in time"
        time.sleep(0.2)
    workers = children(proc.pid)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    time.sleep(2.0)
    assert not [w for w in workers if alive(w)], "workers outlived their killed parent"
    before = {p.name: p.read_bytes() for p in out.glob("solves/guess_*.json")}
    assert 1 <= len(before) < GUESSES

    subprocess.run(
        command(out),
        env=env,
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        timeout=600,
    )
    records = sorted(out.glob("solves/guess_*.json"))
    assert [p.name for p in records] == [f"guess_{s:06d}.json" for s in range(GUESSES)]
    for name, content in before.items():  # solved before the kill: not solved again
        assert (out / "solves" / name).read_bytes() == content
    assert not list(out.glob("solves/.*.tmp")), "temporary files left behind"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["guesses"] == GUESSES
    assert summary["polished"] == 1 and len(list(out.glob("polished/guess_*.npz"))) == 1
    for seed in range(GUESSES):
        record = SolveRecord.read(out / "solves" / f"guess_{seed:06d}.json")
        assert record.seed == seed
        path = out / "solves" / f"guess_{seed:06d}.npz"
        if record.gait is None:  # both footholds of a limb loaded at once: no trajectory
            assert not record.valid and np.all(np.isfinite(load_stride(path).states))
            continue
        assert np.all(np.isfinite(load_trajectory(path).trunk))


def compare_command(out: Path) -> list[str]:
    return [
        *(sys.executable, "-m", "quadgym.app.cli", "compare", "--preset", "malinois"),
        *("--speeds", "1.0,1.5", "--random", "2", "--warm", "2", "--polish", "1"),
        *("--polish-intervals", "12"),
        *("--jobs", "2", "--mesh", "4,4,6,8", "--mesh-tolerance", "1e-2"),
        *("--no-progress", "--out", str(out)),
    ]


def test_a_killed_comparison_over_speeds_resumes_without_solving_again(tmp_path):
    out = tmp_path / "compare"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen(
        compare_command(out), env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    solves = "conditions/**/solves/guess_*.json"
    deadline = time.time() + 300
    while len(list(out.glob(solves))) < 3:
        assert proc.poll() is None, "the comparison ended before it could be killed"
        assert time.time() < deadline, "no solve completed in time"
        time.sleep(0.2)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    time.sleep(2.0)
    before = {p: p.read_bytes() for p in out.glob(solves)}
    assert not (out / "sweep_comparison.csv").exists()

    # exit status 1: a speed without any valid solve on these tiny meshes (U'_H 1.5)
    rerun = subprocess.run(
        compare_command(out), env=env, capture_output=True, text=True, timeout=600
    )
    assert rerun.returncode in (0, 1), rerun.stderr
    assert "Traceback" not in rerun.stderr
    for path, content in before.items():  # solved before the kill: not solved again
        assert path.read_bytes() == content
    for speed in ("U1.000", "U1.500"):
        stores = {p.parent.name: p for p in out.glob(f"conditions/**/{speed}_*/*/solves")}
        assert len(list(stores["random"].glob("guess_*.json"))) == 2
        assert len(list(stores["templates"].glob("guess_*.json"))) == 2
    rows = (out / "sweep_comparison.csv").read_text().splitlines()
    assert len(rows) == 3  # header and a row per speed
