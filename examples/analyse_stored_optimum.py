"""Read a stored optimum: its arrays with numpy alone, then its gait, cost and figures.

A solution file is a plain ``.npz`` (the format is in ``quadgym.optim.solution_file``):
``numpy.load`` gives the collocated states and controls, a dense trajectory and a JSON metadata
string. This script reads the Labrador trot shipped with the tests, recomputes its cost of
transport from the dense samples (Eq 17-19), reads its gait (footfalls, lags, duty factors,
GRF humps) and draws its four figures.

Run: ``python examples/analyse_stored_optimum.py [SOLUTION.npz] [OUT]`` (defaults: the
Labrador trot in ``tests/data``, figures into ``runs/example-analysis``).
"""

import json
import sys
from pathlib import Path

import numpy as np

import quadgym
from quadgym.gait import analyse_gait
from quadgym.optim.solution_file import load_trajectory
from quadgym.plots import save_gait_figures

ROOT = Path(__file__).resolve().parents[1]
DEFAULT = ROOT / "tests" / "data" / "labrador_trot.npz"


def main(path: Path, out: Path) -> None:
    with np.load(path) as data:
        metadata = json.loads(str(data["metadata"]))
        print(f"states {data['states'].shape}, controls {data['controls'].shape}")
        print(f"mesh: {data['mesh_widths'].size} intervals of {int(data['degree'])} Radau points")
    condition = metadata["condition"]
    print(f"U'_H = {condition['speed']}, D' = {condition['stride_length']} l_B")

    stride = load_trajectory(path)
    cost = quadgym.cost_of_transport(stride)
    print(f"J_tot = {cost.total:.4f} (stored: {metadata['cost_of_transport']:.4f})")
    print(f"work {cost.work:.4f}, force rate {cost.force_rate:.4f}")
    print(f"force-rate share {cost.force_rate_share:.1%}")

    gait = analyse_gait(stride)
    print(f"gait: {gait.gait}, {gait.mechanics} mechanics")
    lags = f"{gait.hind_lag:.3f} / {gait.pair_lag:.3f} / {gait.fore_lag:.3f}"
    print(f"hind / pair / fore lag: {lags}")
    print("duty factors:", ", ".join(f"{k} {v:.2f}" for k, v in gait.duty_factor.items()))
    print(f"GRF humps fore / hind: {gait.grf_humps['fore']} / {gait.grf_humps['hind']}")

    for figure in save_gait_figures(stride, out, title=f"{gait.gait}, J_tot {cost.total:.4f}"):
        print("wrote", figure)


if __name__ == "__main__":
    arguments = sys.argv[1:]
    solution = Path(arguments[0]) if arguments else DEFAULT
    folder = Path(arguments[1]) if len(arguments) > 1 else Path("runs/example-analysis")
    main(solution, folder)
