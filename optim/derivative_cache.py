"""An on-disk cache of the NLP's derivative functions, shared by every worker and later run.

Creating an IPOPT solver makes CasADi differentiate the whole collocation NLP symbolically
(gradient, constraint Jacobian, Hessian of the Lagrangian): about 4 s for 24 mesh intervals,
paid by every worker process for every mesh size. The derivative functions depend only on the
NLP's expressions, not on the condition (morphology, speed and mesh widths are NLP parameters),
so they are computed once per machine, serialised (CasADi's own format, zlib-compressed) and
handed to later solvers through ``nlpsol``'s ``cache`` option, which makes solver creation
instant.

A cache entry is keyed by the CasADi version and a hash of the serialised NLP itself, so any
change to the model or the transcription makes a new entry, never a stale one. The folder is
``$QUADGYM_CACHE`` if set, else ``$XDG_CACHE_HOME/quadgym`` (``~/.cache/quadgym``);
``QUADGYM_CACHE=off`` turns the cache off. Entries are written atomically; two workers that
miss at once both compute and write the same entry.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import zlib
from pathlib import Path

import casadi as ca

__all__ = ["cache_folder", "derivative_functions"]


def cache_folder() -> Path | None:
    """The cache folder, or ``None`` when the cache is turned off."""
    setting = os.environ.get("QUADGYM_CACHE")
    if setting is not None:
        return None if setting.lower() in ("off", "0", "") else Path(setting)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "quadgym"


def _entry(nlp: dict[str, ca.SX], name: str, folder: Path) -> Path:
    oracle = ca.Function("nlp", [nlp["x"], nlp["p"]], [nlp["f"], nlp["g"]])
    digest = hashlib.sha256(f"{ca.__version__}\n{oracle.serialize()}".encode()).hexdigest()
    return folder / f"{name}-casadi{ca.__version__}-{digest[:20]}.bin"


def _compute(nlp: dict[str, ca.SX]) -> dict[str, ca.Function]:
    solver = ca.nlpsol("derivatives", "ipopt", nlp, {"print_time": False})
    # nlp_f and nlp_g are the NLP itself: cheaper to rebuild than to read.
    names = [n for n in solver.get_function() if n not in ("nlp_f", "nlp_g")]
    return {n: solver.get_function(n) for n in names}


def _write(path: Path, functions: dict[str, ca.Function]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = "\n".join(f"{n}\n{f.serialize()}" for n, f in functions.items())
    with tempfile.NamedTemporaryFile(dir=path.parent, prefix=f".{path.name}.", delete=False) as fh:
        fh.write(zlib.compress(payload.encode(), 1))
    os.replace(fh.name, path)


def _read(path: Path) -> dict[str, ca.Function]:
    lines = zlib.decompress(path.read_bytes()).decode().split("\n")
    return {lines[i]: ca.Function.deserialize(lines[i + 1]) for i in range(0, len(lines), 2)}


def derivative_functions(nlp: dict[str, ca.SX], name: str) -> dict[str, ca.Function]:
    """The functions an IPOPT solver of ``nlp`` needs (``nlp_hess_l``, ``nlp_jac_g``, ...),
    from the cache when present, else computed and stored; for ``nlpsol``'s ``cache`` option.

    ``name`` starts the entry's file name (e.g. the NLP structure), for people browsing it.
    """
    folder = cache_folder()
    if folder is None:
        return _compute(nlp)
    path = _entry(nlp, name, folder)
    try:
        return _read(path)
    except (OSError, ValueError, RuntimeError, IndexError, zlib.error):
        pass  # missing, or unreadable (e.g. cut short by a full disk): compute it again
    functions = _compute(nlp)
    try:
        _write(path, functions)
    except OSError:
        pass  # a read-only or full cache folder only costs the next process the same time
    return functions
