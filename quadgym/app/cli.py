"""The ``quadgym`` command line, a thin dispatcher: the optimiser's subcommands (solve, sweep,
report, render) are in :mod:`quadgym.app.optim_commands`, the training subcommands (train,
compare, evaluate, ...) in :mod:`quadgym.app.train_commands`. Each parses its arguments, calls
the library and prints.

Exit statuses; every non-zero one comes with one line on stderr, ``quadgym COMMAND: ...``:

- 0: the command wrote its results. A shortfall that is itself a result (a method of
  ``compare`` or an agent of ``baselines`` that found nothing) is in its tables and named in a
  line of its output.
- 1: the command ran but found no answer to its question
  (:class:`~quadgym.app.arguments.NoResult`: ``solve``, ``sweep`` or ``compare`` left a
  condition without a valid solve; the line says which and how to go on), or the system
  refused (a file it could not read or write, a missing optional package).
- 2: bad input (a ``ValueError``: the line names the parameter and its allowed range), or
  malformed arguments (argparse's usage message).
- 130: interrupted (Ctrl-C); the commands that store as they go resume on a rerun.

Run ``quadgym solve --help`` (``sweep --help`` ...) for the options, stated in the paper's terms.
"""

from __future__ import annotations

import argparse
import sys

from quadgym.app import optim_commands, train_commands
from quadgym.app.arguments import NoResult

__all__ = ["main"]

#: The optional dependencies (pyproject.toml) that provide each top-level module a command may
#: import and lack.
EXTRAS = {
    "gymnasium": "env",
    "mujoco": "env",
    "imageio": "env",
    "torch": "train",
    "stable_baselines3": "train",
    "yaml": "train",
    "tensorboard": "train",
    "rich": "train",
    "ray": "cluster",
}


def _missing_package(err: ImportError) -> str:
    """The one-line reason of an ``ImportError``, with the extra that installs the module."""
    root = (err.name or "").split(".")[0]
    extra = EXTRAS.get(root)
    hint = f": pip install 'quadgym[{extra}]'" if extra else ""
    return f"{err}{hint}"


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default: the command line), run the subcommand, return its exit status
    (module docstring) after printing why where it is not 0; bad input and malformed arguments
    exit at once (``SystemExit`` with status 2), as argparse does."""
    parser = argparse.ArgumentParser(
        prog="quadgym",
        description="Energetically optimal gaits of the Polet & Bertram (2019) quadruped.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    optim_commands.add_commands(sub)
    train_commands.add_commands(sub)
    args = parser.parse_args(argv)
    name = f"quadgym {args.command}"
    try:
        return args.func(args)
    except ValueError as err:
        parser.exit(2, f"{name}: error: {_one_line(err)}\n")
    except NoResult as err:
        return _failed(1, f"{name}: {_one_line(err)}")
    except ImportError as err:
        return _failed(1, f"{name}: error: {_one_line(_missing_package(err))}")
    except OSError as err:
        return _failed(1, f"{name}: error: {_one_line(err)}")
    except KeyboardInterrupt:
        return _failed(130, f"{name}: interrupted")


def _failed(status: int, line: str) -> int:
    """Print ``line`` to stderr; return ``status``."""
    print(line, file=sys.stderr)
    return status


def _one_line(message) -> str:
    return " ".join(str(message).split())


if __name__ == "__main__":
    sys.exit(main())
