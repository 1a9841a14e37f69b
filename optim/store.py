"""The results store: every solve of a run, written as it completes, safe against kills.

Layout of a store directory::

    DIR/
      run.json                    the condition, morphology and settings of the run
      summary.json                guesses, valid_guesses, best (rewritten after every solve)
      solves/guess_000042.json    one record per solve (:class:`quadgym.optim.record.SolveRecord`):
                                  seed, solver status per stage, validity figures, J_tot and
                                  its parts, gait summary
      solves/guess_000042.npz     the full solution (format: :mod:`quadgym.optim.solution_file`)
      refined/guess_000042.*      the same solve re-solved on a finer mesh (polishing)

Every file is written to a temporary name in the same folder and renamed into place
(``os.replace`` is atomic on POSIX), the .npz before the .json: a record's .json exists only
once its solve is complete, so a run killed at any moment leaves no partial or corrupt record,
and ``completed()`` tells a restarted run exactly which guesses are done.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

from quadgym.optim.record import SolveRecord, finite

__all__ = ["ResultStore", "atomic_write"]


def atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    """Call ``write(tmp)`` on a temporary file beside ``path``, then rename it to ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(Path(tmp))
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


class ResultStore:
    """A folder of solve records keyed by guess seed (``folder``: solves/ or refined/)."""

    def __init__(self, root: str | os.PathLike, folder: str = "solves"):
        self.root = Path(root)
        self.solves = self.root / folder

    def record_path(self, seed: int) -> Path:
        return self.solves / f"guess_{seed:06d}.json"

    def solution_path(self, seed: int) -> Path:
        return self.solves / f"guess_{seed:06d}.npz"

    def write_json(self, path: Path, data: dict) -> None:
        """Write ``data`` as JSON atomically; non-finite numbers are stored as null."""
        text = json.dumps(finite(data), indent=1, allow_nan=False)
        atomic_write(path, lambda tmp: tmp.write_text(text))

    def write(self, record: SolveRecord) -> None:
        """Store ``record`` at :meth:`record_path` of its seed, atomically."""
        atomic_write(self.record_path(record.seed), lambda tmp: tmp.write_text(record.to_json()))

    def completed(self) -> set[int]:
        """Seeds whose record is stored."""
        if not self.solves.is_dir():
            return set()
        return {int(p.stem.split("_")[1]) for p in self.solves.glob("guess_*.json")}

    def records(self) -> list[SolveRecord]:
        """All stored records, by seed.

        Raises:
            quadgym.optim.record.RecordFormatError: for a record of an unknown format version.
            ValueError: naming the file, for one that is no solve record.
        """
        return [SolveRecord.read(self.record_path(s)) for s in sorted(self.completed())]

    def records_by_seed(self) -> dict[int, SolveRecord]:
        """All stored records, keyed by seed."""
        return {r.seed: r for r in self.records()}

    def check_run(self, run: dict) -> None:
        """Store ``run`` on first use; refuse to mix a different run into the same folder."""
        path = self.root / "run.json"
        if path.exists():
            stored = json.loads(path.read_text())
            if stored != run:
                differing = sorted(
                    k for k in stored.keys() | run.keys() if stored.get(k) != run.get(k)
                )
                hint = (
                    "its solves were of another NLP formulation, written by another version "
                    "of quadgym: choose another --out"
                    if "formulation" in differing
                    else "run it with the same options (the solver settings include "
                    "--continuation, --linear-solver and --mesh), or choose another --out or "
                    "delete it"
                )
                raise ValueError(
                    f"out folder {self.root} holds a different run (differing in "
                    f"{', '.join(differing)}; see {path}); {hint}"
                )
        else:
            self.write_json(path, run)
