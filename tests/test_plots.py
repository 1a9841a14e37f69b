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
