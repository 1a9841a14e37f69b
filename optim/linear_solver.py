"""IPOPT's linear solver for the KKT systems of a solve: QDLDL through PARDISO's door, or MUMPS.

``SolverSettings.ipopt`` may name ``("linear_solver", name)`` with one of :data:`LINEAR_SOLVERS`:

- ``"mumps"`` (IPOPT's own default, bundled with CasADi; named by no option): a multifrontal
  LDL^T with threshold pivoting.
- ``"qdldl"`` (quadgym's default, :data:`DEFAULT_LINEAR_SOLVER`, where its interface is built):
  QDLDL (OSQP's LDL^T without pivoting) on SuiteSparse AMD's ordering, from the
  ``qdldl`` package, with a static regularisation of 1e-9 and one step of iterative refinement
  per solve (``optim/_qdldl_pardiso.c``). IPOPT reaches it as a PARDISO library
  (``linear_solver pardiso``, ``pardisolib``): :func:`ipopt_options` makes that translation.
  Without pivoting it can meet pivots too small for an accurate solve where MUMPS would pivot,
  so its iterates, and some guesses' outcomes, differ from MUMPS's, and a continuation stage
  that fails with it is solved again with MUMPS (:func:`quadgym.optim.solve.solve_stride`).

QDLDL is the default for its speed: about half of MUMPS's time per IPOPT iteration on the
stride NLP, with valid fractions and polished optima as MUMPS's (the figures are in the
documentation, docs/benchmarks.md, "Design choices and the figures behind them").
"""

from __future__ import annotations

import importlib
import importlib.util

__all__ = [
    "DEFAULT_LINEAR_SOLVER",
    "LINEAR_SOLVERS",
    "check_linear_solver",
    "ipopt_options",
    "naming_options",
    "qdldl_library",
]

#: The linear solvers a solve may name in its IPOPT options.
LINEAR_SOLVERS = ("mumps", "qdldl")

_INTERFACE, _QDLDL = "quadgym.optim._qdldl_pardiso", "qdldl"  # the modules QDLDL needs

#: The linear solver of the default settings: QDLDL where the compiled interface and the
#: ``qdldl`` package are installed (``setup.py`` builds the interface on Linux and macOS),
#: MUMPS elsewhere.
DEFAULT_LINEAR_SOLVER = (
    "qdldl" if all(importlib.util.find_spec(module) for module in (_INTERFACE, _QDLDL)) else "mumps"
)

_NO_QDLDL = (
    "linear_solver 'qdldl' needs quadgym's compiled PARDISO interface "
    "(quadgym.optim._qdldl_pardiso, built on Linux and macOS) and the qdldl package "
    "(pip install qdldl)"
)


def check_linear_solver(name: str, parameter: str = "linear_solver") -> None:
    """Raise ValueError naming ``parameter`` unless ``name`` is in :data:`LINEAR_SOLVERS`."""
    if name not in LINEAR_SOLVERS:
        raise ValueError(f"{parameter} must be one of {list(LINEAR_SOLVERS)}, got {name!r}")


def naming_options(name: str) -> tuple[tuple[str, str], ...]:
    """The IPOPT options that choose linear solver ``name``: none for MUMPS, IPOPT's own
    default, so that the settings of a MUMPS solve equal those of a store whose settings name
    no linear solver."""
    return () if name == "mumps" else (("linear_solver", name),)


def qdldl_library() -> str:
    """The path of the PARDISO-convention library that serves IPOPT with QDLDL, bound to the
    ``qdldl`` package's QDLDL and AMD in this process (once).

    Raises:
        ImportError: where the compiled interface or the ``qdldl`` package is missing, or the
            package's library lacks (or miscomputes) the functions it needs.
    """
    try:
        interface = importlib.import_module(_INTERFACE)
        qdldl = importlib.import_module(_QDLDL)
    except ImportError as error:
        raise ImportError(f"{_NO_QDLDL}: {error}") from None
    if not interface.bound():
        interface.bind(qdldl.__file__)
    return interface.__file__


def ipopt_options(options: dict) -> dict:
    """``options`` as IPOPT takes them: a ``linear_solver`` of ``"qdldl"`` becomes
    ``linear_solver pardiso`` with ``pardisolib`` at :func:`qdldl_library`.

    Raises:
        ValueError: for a ``linear_solver`` not in :data:`LINEAR_SOLVERS`.
    """
    name = options.get("linear_solver", "mumps")
    check_linear_solver(name)
    if name != "qdldl":
        return dict(options)
    return {**options, "linear_solver": "pardiso", "pardisolib": qdldl_library()}
