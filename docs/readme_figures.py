"""Draw the README's figures from the stored Dalmatian optimum (``tests/data``).

Run from the repository root: ``python docs/readme_figures.py``. Writes the gait diagram and the
stick figures of the pseudo-global optimum of ``quadgym solve --preset dalmatian`` (singlefoot
walk, J_tot 0.1904 on 48 mesh intervals) into ``docs/figures/``.
"""

from pathlib import Path

from quadgym.optim.solution_file import load_trajectory
from quadgym.plots import gait_diagram, stick_figures

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "figures"


def main() -> None:
    stride = load_trajectory(ROOT / "tests" / "data" / "dalmatian_singlefoot.npz")
    OUT.mkdir(parents=True, exist_ok=True)
    title = "Dalmatian, U'_H = 0.39: singlefoot walk, J_tot = 0.1904"
    for name, fig in (
        ("dalmatian_gait_diagram", gait_diagram(stride)),
        ("dalmatian_stick_figures", stick_figures(stride)),
    ):
        fig.suptitle(title)
        fig.savefig(OUT / f"{name}.png", dpi=90)
        print(OUT / f"{name}.png")


if __name__ == "__main__":
    main()
