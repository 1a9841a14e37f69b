"""A multistart killed with SIGKILL and restarted solves every guess exactly once."""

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
        "6,6,8,10",
        "--mesh-tolerance",
        "1e-2",
        "--polish",
        "1",
        "--polish-mesh",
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
    assert summary["refined"] == 1 and len(list(out.glob("refined/guess_*.npz"))) == 1
    for seed in range(GUESSES):
        record = SolveRecord.read(out / "solves" / f"guess_{seed:06d}.json")
        assert record.seed == seed
        path = out / "solves" / f"guess_{seed:06d}.npz"
        if record.gait is None:  # both footholds of a limb loaded at once: no trajectory
            assert not record.valid and np.all(np.isfinite(load_stride(path).states))
            continue
        assert np.all(np.isfinite(load_trajectory(path).trunk))
