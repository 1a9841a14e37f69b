"""Videos of env rollouts: MuJoCo offscreen frames written as MP4 (ffmpeg) or GIF (Pillow)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

__all__ = ["RecordedRollout", "record_rollout"]

#: File suffixes :func:`record_rollout` writes.
FORMATS = (".gif", ".mp4")


@dataclass(frozen=True)
class RecordedRollout:
    """What :func:`record_rollout` ran and wrote.

    Attributes:
        frames: frames written.
        steps: env steps run.
        terminated: whether the episode terminated (the trunk fell), which ends the rollout;
            the video then ends at the terminal state.
    """

    frames: int
    steps: int
    terminated: bool


def record_rollout(
    env,
    action: Callable[[int], np.ndarray],
    steps: int,
    path: str | Path,
    every: int = 1,
    reset_options: dict | None = None,
    progress: bool = True,
) -> int:
    """Roll ``env`` out for ``steps`` steps, rendering every ``every``-th, and write ``path``.

    Args:
        env: an unwrapped quadgym env made with ``render_mode="rgb_array"``.
        action: the action of step k.
        steps: env steps to run (stops early if the episode terminates).
        path: output file, ``.gif`` or ``.mp4``; played at real time (``1 / (every * env.dt)``
            frames per second).
        every: render one frame per this many steps, >= 1.
        reset_options: passed to ``env.reset(options=...)``.
        progress: show a progress bar.

    Returns:
        The frames written, the steps run and whether the episode terminated
        (:class:`RecordedRollout`); a rollout that terminates is written up to its end.
    """
    import imageio.v3 as iio

    path = Path(path)
    if path.suffix not in FORMATS:
        raise ValueError(f"video path must end in one of {FORMATS}, got {path.name!r}")
    if env.render_mode != "rgb_array":
        raise ValueError("record_rollout needs an env made with render_mode='rgb_array'")
    if every < 1 or steps < 1:
        raise ValueError(f"steps and every must be >= 1, got steps={steps}, every={every}")
    env.reset(options=reset_options)
    frames = [env.render()]
    run, terminated = 0, False
    with tqdm(total=steps, desc="render", unit="step", disable=not progress) as bar:
        while run < steps and not terminated:
            _, _, terminated, _, _ = env.step(action(run))
            run += 1
            bar.update()
            if run % every == 0 or terminated:
                frames.append(env.render())
    fps = 1.0 / (every * env.dt)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".gif":
        iio.imwrite(path, np.stack(frames), duration=1000.0 / fps, loop=0)
    else:
        iio.imwrite(path, np.stack(frames), fps=fps)  # ffmpeg via imageio-ffmpeg
    return RecordedRollout(len(frames), run, bool(terminated))
