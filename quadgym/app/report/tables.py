"""The report's tables as CSV files and Markdown: every table of ``quadgym report`` (and of
``quadgym evaluate``) is a list of dicts with the same keys, named by the project's vocabulary
(docs/names.md)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

__all__ = ["format_cell", "markdown_table", "write_csv"]


def format_cell(value) -> str:
    """A table cell as text: numbers to 4 significant digits, booleans as yes/no, a missing
    value (None, NaN) as a dash."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "\u2013"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def write_csv(path: Path, rows: list[dict], columns: list[str] | None = None) -> Path:
    """Write ``rows`` (dicts with the same keys) as CSV, None as an empty cell; ``columns``
    names the header when there may be no rows."""
    path = Path(path)
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else columns or [])
        writer.writeheader()
        for row in rows:
            writer.writerow({k: "" if v is None else v for k, v in row.items()})
    return path


def markdown_table(rows: list[dict]) -> str:
    """``rows`` as a Markdown table, cells as :func:`format_cell` writes them."""
    if not rows:
        return ""
    header = list(rows[0])
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    lines += [
        "| " + " | ".join(format_cell(row[k]).replace("|", "\\|") for k in header) + " |"
        for row in rows
    ]
    return "\n".join(lines)
