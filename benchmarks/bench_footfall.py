"""Footfall env speed: ms per stride of ``quadgym/Footfall-<Preset>-v0``, compiled against per step.

Run from the repository root: ``python benchmarks/bench_footfall.py [--strides 200]
[--rounds 3] [--profile]``. Each preset runs single-process with a fixed action (0, a
singlefoot walk, and a trot, ``fore_phase`` 0.5) along both paths of a stride (one stride =
``substeps_per_stride`` env steps): the compiled stride the envs run
(``FootfallEnv.compiled_stride``, one call of compiled code per stride) and the per-step path
it replaces and equals to the bit (the generator's ``command`` and QuadrupedEnv's ``step`` at
each env step). All cases alternate in rounds so that machine noise hits all; the median ms per
stride of each path, their ratio (per step / compiled, measured in this run) and the compiled
strides per second are printed, beside the floor that MuJoCo sets: the same number of bare
MuJoCo steps as a stride's, each the four calls a compiled env step makes (actuation and
acceleration, RK4, then the position and velocity stages for the tendons), with nothing else.
``--profile`` adds cProfile's top entries by own time for each preset's compiled walk.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

import gymnasium as gym
import mujoco
import numpy as np

import quadgym  # noqa: F401  (registers the quadgym ids)

IDS = ("quadgym/Footfall-Labrador-v0", "quadgym/Footfall-Dalmatian-v0")
ACTIONS = {"walk": np.zeros(7), "trot": np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0])}
#: The two paths of a stride: FootfallEnv.compiled_stride.
PATHS = {"per step": False, "compiled": True}


def run_strides(
    env_id: str, action: np.ndarray, strides: int, compiled: bool = True, seed: int = 0
) -> float:
    """Seconds [s] that ``strides`` strides of ``action`` take, resets at episode ends included,
    along the compiled path or per step."""
    env = gym.make(env_id)
    env.unwrapped.compiled_stride = compiled
    env.reset(seed=seed)
    start = time.perf_counter()
    for _ in range(strides):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return elapsed


def run_mujoco(env_id: str, strides: int, seed: int = 0) -> float:
    """Seconds [s] that ``strides`` strides' worth of bare MuJoCo steps take on the env's model
    from its reset state: per step mj_forwardSkip from the velocity stage, mj_RungeKutta and
    mj_fwdPosition + mj_fwdVelocity, the calls of a compiled env step that moves no foot."""
    env = gym.make(env_id)
    env.reset(seed=seed)
    base = env.unwrapped.base
    model, data, steps = base.model, base.data, base.substeps_per_stride * strides
    from_velocity = int(mujoco.mjtStage.mjSTAGE_VEL)
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_forwardSkip(model, data, from_velocity, 0)
        mujoco.mj_RungeKutta(model, data, 4)
        mujoco.mj_fwdPosition(model, data)
        mujoco.mj_fwdVelocity(model, data)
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
    cases = [(i, name, path) for i in IDS for name in ACTIONS for path in PATHS]
    seconds = {c: [] for c in cases}
    bare = {env_id: [] for env_id in IDS}
    for _ in range(args.rounds):
        for env_id, name, path in cases:
            elapsed = run_strides(env_id, ACTIONS[name], args.strides, PATHS[path])
            seconds[env_id, name, path].append(elapsed)
        for env_id in IDS:
            bare[env_id].append(run_mujoco(env_id, args.strides))
    print(
        "| env | action | per step, ms per stride | compiled, ms per stride | ratio "
        "| compiled strides/s | MuJoCo steps alone, ms per stride | compiled / MuJoCo alone |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for env_id in IDS:
        floor = 1e3 * float(np.median(bare[env_id])) / args.strides
        for name in ACTIONS:
            ms = {p: 1e3 * float(np.median(seconds[env_id, name, p])) / args.strides for p in PATHS}
            per_step, compiled = ms["per step"], ms["compiled"]
            print(
                f"| {env_id} | {name} | {per_step:.3f} | {compiled:.3f} "
                f"| {per_step / compiled:.1f} | {1e3 / compiled:.0f} | {floor:.3f} "
                f"| {compiled / floor:.2f} |"
            )
    if args.profile:
        for env_id in IDS:
            profiler = cProfile.Profile()
            profiler.runcall(run_strides, env_id, ACTIONS["walk"], args.strides)
            print(f"\n{env_id}, walk, compiled, {args.strides} strides:")
            pstats.Stats(profiler).sort_stats("tottime").print_stats(args.top)


if __name__ == "__main__":
    main()
