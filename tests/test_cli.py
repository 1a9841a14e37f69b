"""The ``quadgym`` command line: bad input fails at once with exit code 2 and an error naming the
parameter, before any solve starts; ``solve --help`` states the options in the paper's terms."""

import re

import pytest

import quadgym.optim.job
import quadgym.optim.multistart
from quadgym.app.cli import main


@pytest.fixture
def no_solve(monkeypatch):
    """Make any solve an immediate test failure."""

    def forbidden(job):
        raise AssertionError("a solve started")

    monkeypatch.setattr(quadgym.optim.job, "run_job", forbidden)
    monkeypatch.setattr(quadgym.optim.multistart, "run_job", forbidden)


BAD_INPUT = [
    (["--preset", "beagle"], r"preset must be one of \["),
    (["--speed", "0"], r"speed \(U'_H\) must lie in \(0.0, 10.0\], got 0.0"),
    (["--speed", "-1"], r"speed \(U'_H\) must lie in \(0.0, 10.0\], got -1.0"),
    (["--speed", "nan"], r"speed \(U'_H\) must be a finite number"),
    (["--preset", "malinois", "--speed", "-1"], r"speed \(U'_H\) must lie in"),
    (["--stride", "0"], r"stride_length \(D'\) must lie in \(0.0, 20.0\]"),
    (["--fore-mass", "1.5"], r"fore_mass \(m'_F\) must lie in \(0.0, 1.0\), got 1.5"),
    (["--fore-mass", "0"], r"fore_mass \(m'_F\) must lie in \(0.0, 1.0\)"),
    (["--hind-leg", "0"], r"hind_leg_length \(l'_Hmax\) must lie in \(0.05, 5.0\], got 0.0"),
    (["--fore-leg", "-0.7"], r"fore_leg_length \(l'_Fmax\) must lie in \(0.05, 5.0\]"),
    (["--c1d", "-0.001"], r"force_rate_coefficient_dalmatian \(c'_1D\) must lie in \[0.0, 10.0\]"),
    (["--c1", "-1"], r"force_rate_coefficient_override \(c'_1\) must lie in \[0.0, 10.0\]"),
    (["--guesses", "0"], r"guesses must be an integer >= 1, got 0"),
    (["--guesses", "-3"], r"guesses must be an integer >= 1, got -3"),
    (["--jobs", "0"], r"jobs must be an integer >= 1, got 0"),
    (["--polish", "-1"], r"polish must be an integer >= 0, got -1"),
    (["--polish-intervals", "1"], r"polish_intervals must be an integer >= 2, got 1"),
    (["--threshold", "0"], r"contact_threshold \(m g\) must lie in \(0.0, 10.0\), got 0.0"),
    (["--mesh-tolerance", "0"], r"tolerance mesh_error must lie in \(0.0, inf\), got 0.0"),
]


@pytest.mark.parametrize(("args", "message"), BAD_INPUT, ids=[" ".join(a) for a, _ in BAD_INPUT])
@pytest.mark.usefixtures("no_solve")
def test_bad_input_exits_2_naming_the_parameter(args, message, tmp_path, capsys):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main(["solve", "--no-progress", "--jobs", "1", "--out", str(out), *args])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("quadgym solve: error: ")
    assert err.count("\n") == 1
    assert re.search(message, err), err
    assert not out.exists()  # nothing stored: the run never started


@pytest.mark.parametrize(
    "args",
    [
        ["--speed", "fast"],
        ["--guesses", "1.5"],
        ["--jobs", "x"],
        ["--linear-solver", "ma27"],
        ["--no-such-option"],
        [],
    ],
)
def test_malformed_arguments_exit_2(args, capsys):
    argv = ["solve", *args] if args else []
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert "error:" in capsys.readouterr().err


def test_solve_help(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["solve", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    for term in (
        "U'_H",
        "D'",
        "c'_1D",
        "c'_1",
        "m'_F",
        "l'_Hmax",
        "l'_Fmax",
        "J_tot",
        "--preset",
        "--speed",
        "--stride",
        "--guesses",
        "--jobs",
        "--out",
    ):
        assert term in text, term
    for name in ("ridgeback_mix", "dalmatian", "labrador", "malinois"):
        assert name in text


@pytest.mark.usefixtures("no_solve")
def test_the_deprecated_polish_mesh_says_so_in_one_line_and_sets_the_polish_intervals(
    tmp_path, capsys
):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main(["solve", "--no-progress", "--out", str(out), "--polish-mesh", "1"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [
        "quadgym: --polish-mesh is deprecated; use --polish-intervals",
        "quadgym solve: error: polish_intervals must be an integer >= 2, got 1",
    ]
    assert not out.exists()
