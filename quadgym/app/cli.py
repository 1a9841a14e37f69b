"""The ``quadgym`` command line, a thin dispatcher: the optimiser's subcommands (solve, sweep,
report, render) are in :mod:`quadgym.app.optim_commands`, the training subcommands (train,
compare, evaluate) in :mod:`quadgym.app.train_commands`. Each parses its arguments, calls the
library and prints; a ``ValueError`` (bad input) exits with status 2 and its message.

Run ``quadgym solve --help`` (``sweep --help`` ...) for the options, stated in the paper's terms.
"""

from __future__ import annotations

import argparse
import sys

from quadgym.app import optim_commands, train_commands

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default: the command line), run the subcommand, return its exit status."""
    parser = argparse.ArgumentParser(
        prog="quadgym",
        description="Energetically optimal gaits of the Polet & Bertram (2019) quadruped.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    optim_commands.add_commands(sub)
    train_commands.add_commands(sub)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as err:
        parser.exit(2, f"quadgym {args.command}: error: {err}\n")


if __name__ == "__main__":
    sys.exit(main())
