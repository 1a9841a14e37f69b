"""Reading a results store into a :class:`~quadgym.app.store_table.StoreTable`.

Every solve record is read typed (:class:`quadgym.optim.record.SolveRecord`, format 1 or 2); a
record that is unreadable, of an unknown format version or no solve record at all is skipped
and listed in :attr:`StoreTable.notes`, as are a missing ``refined/`` folder, run.json or
sweep folder: the values they would have given stay empty (``None``).
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from quadgym.app.store_table import ConditionRun, Optimum, StoreTable, preset_of
from quadgym.optim.record import SolveRecord, best

__all__ = ["load_store"]


def load_store(path) -> StoreTable:
    """Read a sweep (``sweep.json``) or a single ``quadgym solve`` folder into a table.

    Raises:
        ValueError: naming ``path`` if it is not a folder, or neither a sweep nor a run store.
    """
    root = Path(path)
    if not root.is_dir():
        raise ValueError(f"store {str(root)!r} is not a folder")
    notes: list[str] = []
    sweep = root / "sweep.json"
    if sweep.is_file():
        entries = (_read_json(sweep, notes) or {}).get("conditions")
        if not isinstance(entries, list):
            raise ValueError(f"store {str(root)!r}: {sweep.name} has no list of conditions")
        bad = [e for e in entries if not (isinstance(e, dict) and "key" in e)]
        if bad:
            notes.append(f"{sweep}: {len(bad)} condition(s) without a key, skipped")
        kind = "sweep"
        runs = [_sweep_condition(root, e, notes) for e in entries if e not in bad]
    elif (root / "run.json").is_file() or (root / "solves").is_dir():
        kind, runs = "single run", [_single_run(root, root.resolve().name, notes)]
    else:
        raise ValueError(
            f"store {str(root)!r} is neither a sweep (no sweep.json) nor a quadgym solve "
            f"folder (no run.json or solves/)"
        )
    conditions, optima = [], []
    for run in runs:
        counts, rows = _condition_optima(run, notes)
        conditions.append(counts)
        optima += rows
    return StoreTable(root, kind, tuple(conditions), tuple(optima), tuple(notes))


def _read_json(path: Path, notes: list[str]) -> dict | None:
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as err:
        notes.append(f"{path}: unreadable ({err}), skipped")
        return None


def _records(folder: Path, notes: list[str]) -> dict[int, tuple[SolveRecord, Path | None]]:
    """Records of one store subfolder by seed, each with its solution file (None if absent)."""
    out = {}
    for path in sorted(folder.glob("guess_*.json")) if folder.is_dir() else []:
        try:
            record = SolveRecord.read(path)
        except (OSError, ValueError) as err:  # each names the file; RecordFormatError included
            notes.append(f"{err}; skipped")
            continue
        npz = path.with_suffix(".npz")
        out[record.seed] = (record, npz if npz.is_file() else None)
    return out


def _condition_optima(run: ConditionRun, notes: list[str]) -> tuple[ConditionRun, list[Optimum]]:
    """Read one condition folder: its counts and its valid optima, relative costs filled in."""
    coarse = _records(run.folder / "solves", notes)
    refined = _records(run.folder / "refined", notes)
    chosen = best([r for r, _ in coarse.values()], [r for r, _ in refined.values()])
    rows = []
    for seed in sorted(set(coarse) | set(refined)):
        usable = [refined.get(seed), coarse.get(seed)]
        found = next((pair for pair in usable if pair is not None and pair[0].valid), None)
        if found is not None:
            rows.append(Optimum.of(run, *found, chosen))
    if rows and not (run.folder / "refined").is_dir():
        notes.append(f"{run.key}: no refined/ folder; optima are the multistart's own solves")
    counts = replace(
        run,
        guesses=len(coarse),
        valid_guesses=sum(r.valid for r, _ in coarse.values()),
        refined=len(refined),
    )
    return counts, rows


def _single_run(root: Path, key: str, notes: list[str]) -> ConditionRun:
    """A condition from one store folder's run.json (or, lacking it, a solution's metadata)."""
    run = _read_json(root / "run.json", notes)
    if run is None:
        npz = next(iter(sorted((root / "solves").glob("guess_*.npz"))), None)
        run = _solution_metadata(npz, notes) if npz else None
        notes.append(
            f"{key}: no run.json; "
            + (f"problem read from {npz.name}" if run else "its problem is unknown")
        )
    run = run or {}
    morphology = run.get("morphology") or {}
    return ConditionRun(key, root, preset_of(morphology), morphology, run.get("condition") or {})


def _solution_metadata(path: Path, notes: list[str]) -> dict | None:
    try:
        with np.load(path) as data:
            return json.loads(str(data["metadata"]))
    except (OSError, KeyError, ValueError) as err:
        notes.append(f"{path}: unreadable metadata ({err})")
        return None


def _sweep_condition(root: Path, entry: dict, notes: list[str]) -> ConditionRun:
    """A sweep.json entry (key, morphology, condition), its folder's run.json filling any
    field the entry lacks. The preset is the Table 2 case whose morphology it has: a sweep's
    ``preset`` names the base of a custom morphology too."""
    key = str(entry["key"])
    folder = root / "conditions" / key
    if not folder.is_dir():
        notes.append(f"{key}: no folder {folder}, not run yet")
    stored = _single_run(folder, key, []) if folder.is_dir() else ConditionRun(key, folder, None)
    morphology = entry.get("morphology") or stored.morphology
    return ConditionRun(
        key,
        folder,
        preset_of(morphology),
        morphology,
        entry.get("condition") or stored.condition,
    )
