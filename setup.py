"""The package layout and the one compiled module; the rest of the metadata is in pyproject.toml.

Only the name ``quadgym`` is installed: the repository's ``optim/`` and ``train/`` folders become
the subpackages ``quadgym.optim`` and ``quadgym.train`` (``package_dir``), so that no top-level
``optim`` or ``train`` lands in site-packages. Every folder below the three roots is a package,
data folders (shipped policies, hyperparameters) included. ``quadgym.envs._leg_rules`` is built
with Cython.
"""

from Cython.Build import cythonize
from setuptools import Extension, find_namespace_packages, setup

#: Installed package name -> repository folder.
ROOTS = {"quadgym": "quadgym", "quadgym.optim": "optim", "quadgym.train": "train"}


def _packages() -> list[str]:
    found = []
    for name, folder in ROOTS.items():
        subpackages = find_namespace_packages(folder, exclude=["*__pycache__*"])
        found += [name, *(f"{name}.{sub}" for sub in subpackages)]
    return found


setup(
    package_dir=ROOTS,
    packages=_packages(),
    ext_modules=cythonize(
        [Extension("quadgym.envs._leg_rules", ["quadgym/envs/_leg_rules.pyx"])],
        compiler_directives={"language_level": 3},
    ),
)
