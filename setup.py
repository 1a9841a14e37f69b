"""Build of the one compiled module, ``quadgym.envs._leg_rules`` (Cython); the rest of the
package's metadata is in pyproject.toml."""

from Cython.Build import cythonize
from setuptools import Extension, setup

setup(
    ext_modules=cythonize(
        [Extension("quadgym.envs._leg_rules", ["quadgym/envs/_leg_rules.pyx"])],
        compiler_directives={"language_level": 3},
    )
)
