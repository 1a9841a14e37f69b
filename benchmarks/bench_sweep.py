"""Benchmark of sweeps: local throughput on 1 and N workers, and the Ray backend's overhead.

Run from the repository root:

    python benchmarks/bench_sweep.py                      # Malinois, 2 speeds x 4 guesses
    python benchmarks/bench_sweep.py --speeds 0.5,1.0,1.5 --guesses 8 --jobs 4

It runs the same sweep (default solver mesh, no polishing unless ``--polish``) three times,
side by side in one run, each into a fresh folder: on the local backend with 1 worker, on the
local backend with ``--jobs`` workers, and on the ray backend with a local Ray instance of
``--jobs`` CPUs, started and stopped inside the timed call as ``quadgym sweep --backend ray``
does. It prints the solves per minute of each (wall time: process start-up and each worker's
NLP build included), the local throughput ratio N workers / 1, and Ray's wall time over the
local backend's on the same number of workers (its overhead ratio), and checks that all three
stored the same solves.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import tempfile
import time
from pathlib import Path

from quadgym.optim.record import SolveRecord
from quadgym.optim.sweep import SweepSpec, grid, parse_list, parse_speeds, run_sweep


def costs(root: Path) -> dict[str, float]:
    """J_tot of every stored solve, keyed by its path below the sweep folder."""
    return {
        str(p.relative_to(root)): SolveRecord.read(p).cost_of_transport
        for p in sorted((root / "conditions").rglob("solves/guess_*.json"))
    }


def timed(spec: SweepSpec, backend: str, jobs: int, folder: Path) -> dict:
    start = time.perf_counter()
    run_sweep(spec, folder, backend=backend, jobs=jobs, progress=False)
    seconds = time.perf_counter() - start
    solves = len(spec.points) * spec.guesses
    return {
        "label": f"{backend}, {jobs} worker{'s' if jobs > 1 else ''}",
        "seconds": seconds,
        "per_minute": 60 * solves / seconds,
        "costs": costs(folder),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="malinois", help="preset(s), comma list")
    parser.add_argument("--speeds", default="0.5,1.0", help="U'_H values or start:stop:step")
    parser.add_argument("--guesses", type=int, default=4, help="guesses per condition")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="workers")
    parser.add_argument("--polish", type=int, default=0, help="polished solves per condition")
    args = parser.parse_args()
    points = grid(parse_list("--preset", args.preset, str), parse_speeds(args.speeds))
    spec = SweepSpec(points, guesses=args.guesses, polish=args.polish)
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for backend, jobs in (("local", 1), ("local", args.jobs), ("ray", args.jobs)):
            if backend == "ray" and importlib.util.find_spec("ray") is None:
                print('ray is not installed (pip install "quadgym[cluster]"): Ray not measured')
                continue
            runs.append(timed(spec, backend, jobs, Path(tmp) / f"{backend}-{jobs}"))
    solves = len(spec.points) * spec.guesses
    print(
        f"\nSweep benchmark: {len(spec.points)} conditions ({', '.join(p.key for p in points)}) "
        f"x {spec.guesses} guesses = {solves} solves, polish {spec.polish}, default mesh, "
        f"{os.cpu_count()} cores\n"
    )
    print("| backend | wall s | solves per minute |")
    print("| --- | --- | --- |")
    for r in runs:
        print(f"| {r['label']} | {r['seconds']:.1f} | {r['per_minute']:.1f} |")
    one, many = runs[0], runs[1]
    ratio = many["per_minute"] / one["per_minute"]
    print(f"\nlocal throughput, {args.jobs} workers / 1 worker: {ratio:.2f}")
    if len(runs) == 3:
        overhead = runs[2]["seconds"] / many["seconds"]
        print(f"ray wall time / local wall time, {args.jobs} workers each: {overhead:.2f}")
    same = all(r["costs"] == one["costs"] for r in runs)
    print(f"same stored J_tot in every run: {'yes' if same else 'NO'}")


if __name__ == "__main__":
    main()
