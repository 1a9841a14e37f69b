"""An on-disk cache of the NLP's derivative functions, shared by every worker and later run.

An IPOPT solver needs the NLP's gradient, constraint Jacobian and Hessian of the Lagrangian.
The Hessian is summed from a compiled per-point Hessian (:mod:`quadgym.optim.point_hessian`);
the others are derived here (``_derive``) rather than by ``nlpsol`` itself, for one reason: the
symmetry constraint (Eq 16, an integral over the stride) is a dense row of the constraint
Jacobian, and with it in the same Jacobian CasADi's colouring needs about one directional
derivative per variable, so ``nlpsol``'s derivation grows with the square of the mesh size
(over a minute for a polishing mesh; docs/benchmarks.md). Differentiating the dense rows (by
reverse sweeps) apart from the sparse ones (by coloured forward sweeps) gives the same
functions (the dense rows' Jacobian entries to rounding) in time linear in the mesh size.

The derived expressions repeat themselves (a coloured sweep recomputes what another computed):
CasADi's common subexpression elimination (``cse``) takes a quarter to a third of the
operations out of the Jacobian with the same values bit for bit, but itself takes time that
grows faster than the mesh, so the caller chooses (``merge``).

The derivative functions depend only on the NLP's expressions, not on the condition
(morphology, speed and mesh widths are NLP parameters), so they are computed once per machine,
serialised (CasADi's own format, zlib-compressed) and handed to later solvers through
``nlpsol``'s ``cache`` option, which makes solver creation instant.

A cache entry is keyed by the CasADi version, the version of this derivation
(``DERIVATION``), whether common subexpressions are merged and a hash of the serialised NLP
itself, so any change to the model, the transcription or the way it is differentiated makes a
new entry, never a stale one. The folder is ``$QUADGYM_CACHE`` if set, else
``$XDG_CACHE_HOME/quadgym`` (``~/.cache/quadgym``); ``QUADGYM_CACHE=off`` turns the cache off.
Entries are written atomically; two workers that miss at once both compute and write the same
entry.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import zlib
from pathlib import Path

import casadi as ca
import numpy as np

__all__ = ["DERIVATION", "cache_folder", "derivative_functions"]

DERIVATION = 4
"""Version of ``_derive``, part of every entry's key: an entry written by another derivation is
never read."""


def cache_folder() -> Path | None:
    """The cache folder, or ``None`` when the cache is turned off."""
    setting = os.environ.get("QUADGYM_CACHE")
    if setting is not None:
        return None if setting.lower() in ("off", "0", "") else Path(setting)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "quadgym"


def _entry(nlp: dict[str, ca.SX], name: str, merge: bool, folder: Path) -> Path:
    oracle = ca.Function("nlp", [nlp["x"], nlp["p"]], [nlp["f"], nlp["g"]])
    key = f"{ca.__version__}\n{DERIVATION}\n{merge}\n{oracle.serialize()}"
    digest = hashlib.sha256(key.encode()).hexdigest()
    form = "-cse" if merge else ""
    return folder / f"{name}-casadi{ca.__version__}-d{DERIVATION}{form}-{digest[:20]}.bin"


def _constraint_jacobian(g: ca.SX, x: ca.SX) -> ca.SX:
    """dg/dx, its dense rows (over 10 times the median row's nonzeros) apart from the rest."""
    rows = np.array(ca.jacobian_sparsity(g, x).get_triplet()[0], dtype=int)
    counts = np.bincount(rows, minlength=g.numel())
    dense = counts > 10 * max(np.median(counts), 1.0)
    if not dense.any() or dense.all():
        return ca.jacobian(g, x)
    sparse_rows, dense_rows = np.flatnonzero(~dense).tolist(), np.flatnonzero(dense).tolist()
    stacked = ca.vertcat(ca.jacobian(g[sparse_rows], x), ca.jacobian(g[dense_rows], x))
    return stacked[np.argsort(sparse_rows + dense_rows).tolist(), :]


def _derive(nlp: dict[str, ca.SX], merge: bool) -> dict[str, ca.Function]:
    """The functions ``nlpsol``'s IPOPT plugin asks its cache for, with its names and layout,
    but the Hessian of the Lagrangian (``nlp_hess_l``: :mod:`quadgym.optim.point_hessian`); with
    ``merge``, the common subexpressions of the constraint Jacobian merged (IPOPT evaluates it
    every iteration; the gradient has few, and ``nlp_grad`` is not evaluated in a solve that
    does not ask for the parameters' multipliers).

    (``nlp_f`` and ``nlp_g`` are the NLP itself: cheaper to rebuild than to read.)
    """
    x, p, f, g = nlp["x"], nlp["p"], nlp["f"], nlp["g"]
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", g.numel())
    gamma = lam_f * f + ca.dot(lam_g, g)  # the Lagrangian
    inputs, input_names = [x, p, lam_f, lam_g], ["x", "p", "lam_f", "lam_g"]
    options = {"cse": merge}
    return {
        "nlp_grad_f": ca.Function(
            "nlp_grad_f", [x, p], [f, ca.gradient(f, x)], ["x", "p"], ["f", "grad_f_x"]
        ),
        "nlp_jac_g": ca.Function(
            "nlp_jac_g",
            [x, p],
            [g, _constraint_jacobian(g, x)],
            ["x", "p"],
            ["g", "jac_g_x"],
            options,
        ),
        "nlp_grad": ca.Function(
            "nlp_grad",
            inputs,
            [f, g, ca.gradient(gamma, x), ca.gradient(gamma, p)],
            input_names,
            ["f", "g", "grad_gamma_x", "grad_gamma_p"],
        ),
    }


def _write(path: Path, functions: dict[str, ca.Function]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = "\n".join(f"{n}\n{f.serialize()}" for n, f in functions.items())
    with tempfile.NamedTemporaryFile(dir=path.parent, prefix=f".{path.name}.", delete=False) as fh:
        fh.write(zlib.compress(payload.encode(), 1))
    os.replace(fh.name, path)


def _read(path: Path) -> dict[str, ca.Function]:
    lines = zlib.decompress(path.read_bytes()).decode().split("\n")
    return {lines[i]: ca.Function.deserialize(lines[i + 1]) for i in range(0, len(lines), 2)}


def derivative_functions(
    nlp: dict[str, ca.SX], name: str, merge: bool = False
) -> dict[str, ca.Function]:
    """The functions an IPOPT solver of ``nlp`` needs (``nlp_jac_g``, ``nlp_grad_f``, ...),
    from the cache when present, else computed and stored; for ``nlpsol``'s ``cache`` option.

    ``name`` starts the entry's file name (e.g. the NLP structure), for people browsing it.
    ``merge``: whether their common subexpressions are merged (same values, fewer operations;
    worth its one-off cost where the functions are evaluated often).
    """
    folder = cache_folder()
    if folder is None:
        return _derive(nlp, merge)
    path = _entry(nlp, name, merge, folder)
    try:
        return _read(path)
    except (OSError, ValueError, RuntimeError, IndexError, zlib.error):
        pass  # missing, or unreadable (e.g. cut short by a full disk): compute it again
    functions = _derive(nlp, merge)
    try:
        _write(path, functions)
    except OSError:
        pass  # a read-only or full cache folder only costs the next process the same time
    return functions
