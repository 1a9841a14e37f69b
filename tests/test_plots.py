"""The stride figures render and save as PNGs."""

from test_gait import SINGLEFOOT, double_hump, make_stride

from quadgym.plots import save_gait_figures


def test_save_gait_figures_writes_four_pngs(tmp_path):
    paths = save_gait_figures(
        make_stride(SINGLEFOOT, profile=double_hump), tmp_path / "figs", title="singlefoot walk"
    )
    assert len(paths) == 4
    assert len(set(paths)) == 4
    for path in paths:
        assert path.parent == tmp_path / "figs"
        assert path.suffix == ".png"
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_stick_figures_tell_fore_from_hind_and_left_from_right():
    from quadgym.plots import STICK_STYLE, stick_figures

    stride = make_stride(SINGLEFOOT, profile=double_hump)
    fig = stick_figures(stride, snapshots=5)
    ax = fig.axes[0]
    legend = [text.get_text() for text in fig.legends[0].get_texts()]
    assert legend == ["LH", "RH", "LF", "RF"]
    assert len({STICK_STYLE[limb] for limb in legend}) == 4  # four distinct leg drawings
    legs = [line for line in ax.lines if line.get_marker() in ("o", "s") and len(line.get_xdata())]
    # each leg drawn ends on the ground at its foot marker; a singlefoot has 2-3 legs in stance
    assert legs and all(line.get_ydata()[1] == 0.0 for line in legs)
    drawn = {(line.get_linestyle(), line.get_marker()) for line in legs}
    assert drawn <= {("-", "o"), ("--", "o"), ("-", "s"), ("--", "s")} and len(drawn) == 4
