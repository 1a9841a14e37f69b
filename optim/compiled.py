"""CasADi functions compiled to machine code once per machine, kept in the on-disk cache.

CasADi evaluates an SX function in its interpreter, one instruction at a time; the C code that
its code generator writes for the same function, compiled, computes the same values (bit for
bit: the same operations in the same order, without floating-point contraction) several times
faster. Compiling pays only for a small function evaluated often (a function of the whole
stride unrolled is megabytes of C that take minutes to compile), which is why the NLP's
Hessian is assembled from one compiled per-point function (:mod:`quadgym.optim.point_hessian`).

:func:`compiled` writes the function's C code, compiles it with the C compiler (``$CC``, else
``cc``; ``COMPILE_FLAGS``) into a shared library in the cache folder
(:func:`quadgym.optim.derivative_cache.cache_folder`), keyed by a hash of the code, the compiler
and its flags, and loads it with ``casadi.external``. Later processes load the library without
compiling (one that does not load, cut short, is compiled again). With the cache turned off
(``QUADGYM_CACHE=off``), or where compiling fails (no C compiler), it returns the function
itself, interpreted: the same values, more slowly (a warning says why, once per process).
"""

from __future__ import annotations

import hashlib
import os
import shlex
import subprocess
import tempfile
import warnings
from pathlib import Path

import casadi as ca

from quadgym.optim.derivative_cache import cache_folder

__all__ = ["COMPILE_FLAGS", "compiled"]

#: Flags of the compilation; ``-ffp-contract=off`` keeps every multiply and add apart, as
#: CasADi's interpreter computes them, where a compiler for a processor with fused
#: multiply-adds would otherwise contract them.
COMPILE_FLAGS = ("-O2", "-ffp-contract=off", "-fPIC", "-shared")

_warned: set[str] = set()


def _compiler() -> list[str]:
    return shlex.split(os.environ.get("CC") or "cc")


def _source(function: ca.Function, folder: Path) -> Path:
    generator = ca.CodeGenerator(f"{function.name()}.c", {"with_header": False})
    generator.add(function)
    return Path(generator.generate(f"{folder}{os.sep}"))


def _build(function: ca.Function, folder: Path, again: bool = False) -> Path:
    """The compiled library of ``function`` in ``folder``, compiled unless already there (or
    ``again``)."""
    with tempfile.TemporaryDirectory() as scratch:
        source = _source(function, Path(scratch))
        code = source.read_bytes()
        command = [*_compiler(), *COMPILE_FLAGS]
        key = b"\n".join([ca.__version__.encode(), " ".join(command).encode(), code])
        digest = hashlib.sha256(key).hexdigest()[:20]
        library = folder / f"{function.name()}-casadi{ca.__version__}-{digest}.so"
        if library.exists() and not again:
            return library
        folder.mkdir(parents=True, exist_ok=True)
        handle, name = tempfile.mkstemp(dir=folder, prefix=f".{library.name}.")
        os.close(handle)
        partial = Path(name)
        try:
            subprocess.run(
                [*command, str(source), "-o", str(partial)],
                check=True,
                capture_output=True,
                text=True,
            )
            os.replace(partial, library)  # atomic: a worker never loads a library half written
        finally:
            partial.unlink(missing_ok=True)
        return library


def compiled(function: ca.Function) -> ca.Function:
    """``function`` compiled (once per machine, cached), or ``function`` itself where it cannot
    be: the cache turned off, or no working C compiler (with a warning)."""
    folder = cache_folder()
    if folder is None:
        return function
    try:
        try:
            return ca.external(function.name(), str(_build(function, folder)))
        except RuntimeError:  # a library that does not load (cut short): compile it again
            return ca.external(function.name(), str(_build(function, folder, again=True)))
    except (OSError, RuntimeError, subprocess.CalledProcessError) as error:
        detail = getattr(error, "stderr", None) or str(error)
        if function.name() not in _warned:
            _warned.add(function.name())
            warnings.warn(
                f"could not compile {function.name()!r} ({detail.strip()[:300]}); "
                "evaluating it in CasADi's interpreter instead (the same values, slower)",
                RuntimeWarning,
                stacklevel=2,
            )
        return function
