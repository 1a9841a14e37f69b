"""The package layout and the compiled modules; the rest of the metadata is in pyproject.toml.

Only the name ``quadgym`` is installed: the repository's ``optim/`` and ``train/`` folders become
the subpackages ``quadgym.optim`` and ``quadgym.train`` (``package_dir``), so that no top-level
``optim`` or ``train`` lands in site-packages. Every folder below the three roots is a package,
data folders (shipped policies, hyperparameters) included. The compiled modules,
``quadgym.envs._leg_rules`` (the leg rules) and ``quadgym.envs._force_profile`` (the footfall
envs' force-profile generator, built on the leg rules' declarations in ``_leg_rules.pxd``), are
built with Cython. Their arithmetic is that of the Python they replace, to the bit, so the C
compiler may not fuse a multiply and an add into one rounding (``-ffp-contract=off``, where the
compiler is not MSVC's). ``quadgym.optim._qdldl_pardiso``, plain C, is the library through which
IPOPT factorises with QDLDL (``quadgym.optim.linear_solver``); it opens the ``qdldl`` package's
library at run time (``dlopen``), so it is built where that exists: not on Windows.
"""

import sys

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


#: Compiled modules of quadgym.envs.
COMPILED = ("_leg_rules", "_force_profile")
#: No fused multiply-adds: each operation rounds as in the Python it replaces.
COMPILE_ARGS = [] if sys.platform == "win32" else ["-ffp-contract=off"]


def _qdldl_pardiso() -> list[Extension]:
    """IPOPT's PARDISO interface served by QDLDL, where ``dlopen`` exists."""
    if sys.platform == "win32":
        return []
    libraries = ["dl"] if sys.platform.startswith("linux") else []
    return [
        Extension("quadgym.optim._qdldl_pardiso", ["optim/_qdldl_pardiso.c"], libraries=libraries)
    ]


setup(
    package_dir=ROOTS,
    packages=_packages(),
    ext_modules=cythonize(
        [
            Extension(
                f"quadgym.envs.{name}",
                [f"quadgym/envs/{name}.pyx"],
                extra_compile_args=COMPILE_ARGS,
            )
            for name in COMPILED
        ],
        compiler_directives={"language_level": 3},
    )
    + _qdldl_pardiso(),
)
