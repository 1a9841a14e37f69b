"""Make the footfall-pattern env, roll out a scripted trot, and read the rollout's gait.

One env step of ``quadgym/Footfall-Labrador-v0`` is one stride of a symmetrical footfall
pattern, executed by a force-profile generator in MuJoCo. The script holds one action (a trot:
duty factor 0.4, fore pair half a stride after the hind pair) for a few strides, prints each
stride's cost of transport and distance, and analyses the last stride with the gait readout
that the optimiser's solutions get.

Run: ``python examples/roll_out_env.py``.
"""

import gymnasium as gym
import numpy as np

import quadgym  # noqa: F401  (registers the quadgym/ env ids)
from quadgym.envs.gait_generator import FootfallPattern
from quadgym.gait import analyse_gait

STRIDES = 5
#: Each action entry maps linearly onto its range (a = 0 the middle, +-1 the ends; the table in
#: the env's manual): duty factors 0.4 of [0.25, 0.8], fore phase 0.5 of [0, 0.5] (a trot),
#: no touchdown offsets, hip and shoulder held at 0.8 of the leg length.
DUTY = (0.4 - 0.525) / 0.275
TROT = np.array([DUTY, DUTY, 1.0, 0.0, 0.0, 0.0, 0.0], dtype=np.float32)


def main() -> None:
    pattern = FootfallPattern.from_action(TROT)
    print(f"pattern: duty {pattern.duty_hind:.2f}, fore phase {pattern.fore_phase:.2f}")
    env = gym.make("quadgym/Footfall-Labrador-v0")
    env.reset(seed=0)
    strides = 0
    for stride in range(STRIDES):
        _, reward, terminated, truncated, info = env.step(TROT)
        if "stride_cost_of_transport" in info:
            strides += 1
            print(
                f"stride {stride}: reward {reward:+.3f}, cost of transport "
                f"{info['stride_cost_of_transport']:.3f}, distance {info['stride_distance']:.3f}"
            )
        if terminated or truncated:
            break
    last = env.unwrapped.trajectory().window(strides - 1, strides)
    gait = analyse_gait(last)
    duty = ", ".join(f"{limb} {value:.2f}" for limb, value in gait.duty_factor.items())
    print(f"last stride: {gait.gait} ({gait.mechanics}), pair lag {gait.pair_lag:.2f}")
    print(f"duty factors: {duty}")
    env.close()


if __name__ == "__main__":
    main()
