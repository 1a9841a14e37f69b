"""The maps of the code: each package's docstring names every module and subpackage in it, and
tests/README.md names every test file."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Packages whose docstring maps their modules ("to change X, open Y").
MAPPED = ["optim", "train", "quadgym/envs", "quadgym/app", "quadgym/app/report"]


def _modules(folder: Path) -> list[str]:
    return sorted(
        p.name
        for p in folder.iterdir()
        if p.suffix in (".py", ".pyx") and p.name != "__init__.py" and p.is_file()
    )


def _subpackages(folder: Path) -> list[str]:
    return sorted(f"{p.name}/" for p in folder.iterdir() if (p / "__init__.py").is_file())


@pytest.mark.parametrize("package", MAPPED)
def test_the_package_docstring_names_every_module(package):
    folder = ROOT / package
    docstring = ast.get_docstring(ast.parse((folder / "__init__.py").read_text()))
    assert docstring and "To change ..., open:" in docstring
    names = _modules(folder) + _subpackages(folder)
    missing = [name for name in names if f"``{name}``" not in docstring]
    assert not missing, f"{package}/__init__.py does not map {missing}"


def test_the_tests_readme_names_every_test_file():
    readme = (ROOT / "tests" / "README.md").read_text()
    missing = [name for name in _modules(ROOT / "tests") if f"`{name}`" not in readme]
    assert not missing, f"tests/README.md does not map {missing}"
