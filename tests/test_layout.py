"""The package layout: the layer contracts hold and can fail, only the name ``quadgym`` is
installed, and a user's own ``optim/`` or ``train.py`` cannot shadow quadgym's subpackages."""

import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINT = ROOT / ".ci" / "lint-layers"
#: The packages above the core, which the core must not import.
ABOVE_CORE = {"app", "optim", "train"}

needs_import_linter = pytest.mark.skipif(
    shutil.which("lint-imports") is None, reason="import-linter is not installed"
)


def _run(*command, cwd=ROOT):
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=300)


def _contracts() -> list[dict]:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    return config["tool"]["importlinter"]["contracts"]


def test_the_core_contract_lists_every_core_module():
    core = next(c for c in _contracts() if c["type"] == "forbidden")
    modules = {
        f"quadgym.{p.stem}"
        for p in (ROOT / "quadgym").iterdir()
        if (p.suffix == ".py" and p.stem != "__init__") or (p / "__init__.py").is_file()
    }
    expected = {m for m in modules if m.split(".")[1] not in ABOVE_CORE}
    assert set(core["source_modules"]) == expected
    assert set(core["forbidden_modules"]) == {f"quadgym.{name}" for name in ABOVE_CORE}


@needs_import_linter
def test_the_layer_contracts_hold():
    result = _run(str(LINT))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout


@needs_import_linter
def test_a_core_module_importing_the_optimiser_breaks_the_contract(tmp_path):
    for name in ("quadgym", "optim", "train"):
        shutil.copytree(ROOT / name, tmp_path / name, ignore=shutil.ignore_patterns("*.so"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path)
    gait = tmp_path / "quadgym" / "gait.py"
    gait.write_text(gait.read_text() + "\nimport quadgym.optim.solve  # noqa\n")
    result = _run(str(LINT), str(tmp_path))
    assert result.returncode != 0
    assert "quadgym.gait -> quadgym.optim.solve" in result.stdout


def test_only_quadgym_is_installed(tmp_path):
    """From a neutral folder, no top-level ``optim`` or ``train`` is importable."""
    code = (
        "import importlib.util as u; "
        "print([n for n in ('optim', 'train', 'quadgym.optim', 'quadgym.train') "
        "if u.find_spec(n) is not None])"
    )
    result = _run(sys.executable, "-c", code, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "['quadgym.optim', 'quadgym.train']"


def test_a_users_own_optim_and_train_do_not_shadow_quadgym(tmp_path):
    (tmp_path / "train.py").write_text("raise RuntimeError('the user train.py was imported')\n")
    (tmp_path / "optim").mkdir()
    (tmp_path / "optim" / "__init__.py").write_text("raise RuntimeError('the user optim/')\n")
    imports = _run(
        sys.executable,
        "-c",
        "import quadgym.optim.multistart, quadgym.train.compare, quadgym.app.cli",
        cwd=tmp_path,
    )
    assert imports.returncode == 0, imports.stderr
    cli = _run(sys.executable, "-m", "quadgym.app.cli", "solve", "--guesses", "0", cwd=tmp_path)
    assert cli.returncode == 2
    assert "quadgym solve: error: guesses must be an integer >= 1" in cli.stderr
