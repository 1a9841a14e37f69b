"""Solve the Dalmatian preset from 2 random guesses on small meshes, and print the optimum.

The meshes are far coarser than the defaults (continuation stages on 6, 6, 8 and 12 intervals,
polishing on 12, the discretisation-error tolerance loosened to 1e-2), so the run takes seconds
and its optimum is a rough one; ``quadgym solve`` with its defaults is the real job.

Run: ``python examples/solve_small_mesh.py [OUT]`` (default OUT: ``runs/example-small``).
"""

import sys

import quadgym
from quadgym.optim.solve import SolverSettings
from quadgym.optim.validate import Tolerances


def main(out: str) -> None:
    search = quadgym.find_optimal_gait(
        "dalmatian",
        guesses=2,
        polish=1,
        polish_intervals=12,
        out=out,
        jobs=1,
        settings=SolverSettings().with_mesh((6, 6, 8, 12)),
        tolerances=Tolerances(mesh_error=1e-2),
        progress=False,
    )
    print(f"valid solves: {search.summary.valid_guesses} of {search.summary.guesses}")
    if search.best is None:
        print("no valid solve: try more guesses")
        return
    print(search.table())
    print("figures:", *(path.name for path in search.save_figures()))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "runs/example-small")
