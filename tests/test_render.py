"""Offscreen rendering (MUJOCO_GL=egl) and the ``quadgym render`` command."""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")
iio = pytest.importorskip("imageio.v3")

from quadgym.app.cli import main  # noqa: E402
from quadgym.envs.quadruped_v0 import QuadrupedEnv  # noqa: E402

TROT = Path(__file__).parent / "data" / "labrador_trot.npz"
#: A walk whose open-loop replay falls in its first stride and has no periodic orbit.
WALK = Path(__file__).parent / "data" / "dalmatian_singlefoot.npz"


def test_rgb_array_frames_show_the_moving_body():
    env = QuadrupedEnv(render_mode="rgb_array", width=96, height=64)
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (64, 96, 3) and first.dtype == np.uint8
    assert first.std() > 5  # not a blank frame
    for _ in range(10):
        env.step(np.r_[-np.ones(2), np.zeros(2), np.zeros(4)])  # hind legs released
    assert np.abs(env.render().astype(int) - first).sum() > 0
    env.close()


def test_the_camera_follows_the_trunk_under_a_sky():
    from quadgym.envs.footfall_v0 import FootfallEnv
    from quadgym.envs.gait_generator import FootfallPattern

    env = FootfallEnv(preset="labrador", render_mode="rgb_array", width=192, height=128)
    env.reset(seed=0)
    trot = np.array([-0.6, -0.6, 1.0, 0.0, 0.0, -0.375, -0.375])  # duty 0.4, phase 0.5
    assert FootfallPattern.from_action(trot).fore_phase == 0.5
    for _ in range(2):
        assert not env.step(trot)[2]
    frame = env.render().astype(int)  # after two strides, 3.9 l_B on from the start
    r, g, b = frame[..., 0], frame[..., 1], frame[..., 2]
    # the hip and the hind legs (red), in the middle half of the frame
    hind = (r > g + 60) & (r > b + 60)
    assert hind[:, 48:144].sum() >= 20
    sky = frame[:4].reshape(-1, 3).mean(axis=0)
    assert sky.min() > 80 and sky[2] > sky[0]  # light blue, not black
    env.close()


def test_render_command_writes_a_gif(tmp_path, capsys):
    out = tmp_path / "trot.gif"
    argv = ["render", str(TROT), "--strides", "0.2", "--width", "64", "--height", "48"]
    assert main([*argv, "--out", str(out), "--no-progress"]) == 0
    frames = iio.imread(out)
    assert frames.shape == (11, 48, 64, 3)  # the start and 10 steps of T/50
    assert "11 frames" in capsys.readouterr().out


def test_render_command_starts_on_the_periodic_orbit(tmp_path, capsys):
    out = tmp_path / "trot.gif"
    argv = ["render", str(TROT), "--strides", "0.2", "--width", "64", "--height", "48"]
    assert main([*argv, "--periodic", "--out", str(out), "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "periodic orbit: 1.950 l_B per stride; multiplier moduli 3.30, 3.30, 1.89" in printed


def test_render_command_says_in_one_line_that_the_trunk_fell_and_keeps_the_frames(tmp_path, capsys):
    out = tmp_path / "walk.gif"
    argv = ["render", str(WALK), "--strides", "3", "--every", "10", "--width", "32"]
    assert main([*argv, "--height", "32", "--out", str(out), "--no-progress"]) == 1
    printed = capsys.readouterr()
    # 44 steps: the start, every 10th step and the fall
    expected = f"quadgym render: the trunk fell after 0.88 of 3 strides; {out} holds the 6 "
    assert printed.err.splitlines() == [expected + "frames up to the fall"]
    assert printed.out == ""
    assert iio.imread(out).shape[0] == 6


def test_render_command_without_a_periodic_orbit_says_so_in_one_line_and_writes_nothing(
    tmp_path, capsys
):
    out = tmp_path / "walk.gif"
    assert main(["render", str(WALK), "--periodic", "--out", str(out), "--no-progress"]) == 1
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("quadgym render: --periodic: no periodic orbit found: max |residual|")
    assert line.endswith("; nothing written")
    assert not out.exists()


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--out", "x.avi"], "must end in one of"),
        (["--strides", "0"], "--strides"),
        (["--every", "0"], "--every"),
    ],
)
def test_render_command_rejects_bad_input(tmp_path, capsys, argv, message):
    with pytest.raises(SystemExit) as exit_:
        main(["render", str(TROT), "--no-progress", *argv])
    assert exit_.value.code == 2 and message in capsys.readouterr().err


def test_render_command_names_a_missing_solution(capsys):
    with pytest.raises(SystemExit):
        main(["render", "no/such.npz"])
    assert "no/such.npz does not exist" in capsys.readouterr().err
