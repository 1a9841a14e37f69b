"""Draw the documentation's figures from the stored optima in ``tests/data``.

Run from the repository root: ``python docs/make_figures.py`` (about 20 s). Writes into
``docs/figures/``:

- ``dalmatian_*.png``: the Dalmatian singlefoot walk (``tests/data/dalmatian_singlefoot.npz``,
  U'_H = 0.39, J_tot 0.1904 on 48 mesh intervals): gait diagram, ground reaction forces, stick
  figures and force against leg-length change;
- ``labrador_*.png``: the same four of the Labrador trot (``tests/data/labrador_trot.npz``,
  U'_H = 1.15, J_tot 0.4405 on 48 mesh intervals);
- ``labrador_trot.gif``: one stride of that trot driven open loop through the MuJoCo env from its
  periodic orbit, the frames of
  ``quadgym render tests/data/labrador_trot.npz --periodic --strides 1 --every 2 --width 288
  --height 180 --out docs/figures/labrador_trot.gif``. Rendering is offscreen: ``MUJOCO_GL``
  defaults to ``egl``; set ``MUJOCO_GL=osmesa`` where EGL is missing.
"""

import subprocess
import sys
from pathlib import Path

from quadgym.optim.solution_file import load_trajectory
from quadgym.plots import save_gait_figures

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "figures"
#: Stored optimum, figure-name prefix and title of each stride drawn.
STRIDES = (
    ("dalmatian_singlefoot.npz", "dalmatian", "Dalmatian, U'_H = 0.39: singlefoot walk"),
    ("labrador_trot.npz", "labrador", "Labrador, U'_H = 1.15: trot"),
)
#: The ``quadgym render`` arguments of the animation (one stride, every second env step).
ANIMATION = (
    "tests/data/labrador_trot.npz",
    "--periodic",
    *("--strides", "1", "--every", "2", "--width", "288", "--height", "180"),
    *("--out", "docs/figures/labrador_trot.gif", "--no-progress"),
)


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for file, prefix, title in STRIDES:
        stride = load_trajectory(ROOT / "tests" / "data" / file)
        for path in save_gait_figures(stride, OUT / prefix, title=title):
            target = OUT / f"{prefix}_{path.name}"
            path.replace(target)
            print(target)
        (OUT / prefix).rmdir()
    command = [sys.executable, "-m", "quadgym.app.cli", "render", *ANIMATION]
    subprocess.run(command, cwd=ROOT, check=True)


if __name__ == "__main__":
    main()
