"""Environment speed: quadgym's env steps per second against Gymnasium's HalfCheetah-v5.

Run from the repository root: ``python benchmarks/bench_env.py [--steps 5000]``. Both envs run
single-process with seeded random actions in the same run, alternating in rounds so that
machine noise hits both; the ratio quadgym / HalfCheetah is printed (the aim is >= 1.5).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import quadgym  # noqa: F401  (registers the quadgym ids)


def steps_per_second(env_id: str, steps: int, seed: int = 0) -> float:
    env = gym.make(env_id)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(steps)]
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    ids = ("quadgym/Quadruped-Labrador-v0", "HalfCheetah-v5")
    rates = {i: [] for i in ids}
    for _ in range(args.rounds):
        for env_id in ids:
            rates[env_id].append(steps_per_second(env_id, args.steps))
    median = {i: float(np.median(r)) for i, r in rates.items()}
    print("| env | steps/s (median of rounds) |")
    print("| --- | --- |")
    for env_id, rate in median.items():
        print(f"| {env_id} | {rate:.0f} |")
    print(f"\nratio quadgym / HalfCheetah-v5: {median[ids[0]] / median[ids[1]]:.2f}")


if __name__ == "__main__":
    main()
