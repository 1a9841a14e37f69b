"""Footfall env speed: strides per second of ``quadgym/Footfall-<Preset>-v0``, scripted actions.

Run from the repository root: ``python benchmarks/bench_footfall.py [--strides 200]
[--profile]``. Each preset runs single-process with a fixed action (0, a singlefoot walk, and a
trot, ``fore_phase`` 0.5), alternating in rounds so that machine noise hits all; the median
ms per stride (one stride = ``substeps_per_stride`` MuJoCo steps) and strides per second are
printed. ``--profile`` adds cProfile's top entries by own time for each preset's walk.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

import gymnasium as gym
import numpy as np

import quadgym  # noqa: F401  (registers the quadgym ids)

IDS = ("quadgym/Footfall-Labrador-v0", "quadgym/Footfall-Dalmatian-v0")
ACTIONS = {"walk": np.zeros(7), "trot": np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0])}


def run_strides(env_id: str, action: np.ndarray, strides: int, seed: int = 0) -> float:
    """Seconds [s] that ``strides`` strides of ``action`` take, resets at episode ends included."""
    env = gym.make(env_id)
    env.reset(seed=seed)
    start = time.perf_counter()
    for _ in range(strides):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strides", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--profile", action="store_true", help="print cProfile's top entries")
    parser.add_argument("--top", type=int, default=15, help="entries shown with --profile")
    args = parser.parse_args()
    cases = [(i, name) for i in IDS for name in ACTIONS]
    seconds = {c: [] for c in cases}
    for _ in range(args.rounds):
        for env_id, name in cases:
            seconds[env_id, name].append(run_strides(env_id, ACTIONS[name], args.strides))
    print("| env | action | ms per stride (median of rounds) | strides/s |")
    print("| --- | --- | --- | --- |")
    for (env_id, name), s in seconds.items():
        ms = 1e3 * float(np.median(s)) / args.strides
        print(f"| {env_id} | {name} | {ms:.3f} | {1e3 / ms:.0f} |")
    if args.profile:
        for env_id in IDS:
            profiler = cProfile.Profile()
            profiler.runcall(run_strides, env_id, ACTIONS["walk"], args.strides)
            print(f"\n{env_id}, walk, {args.strides} strides:")
            pstats.Stats(profiler).sort_stats("tottime").print_stats(args.top)


if __name__ == "__main__":
    main()
