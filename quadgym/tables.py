"""Tables as CSV and Markdown: the one writer of every table the package writes.

A table is a list of rows, each a dict with the same keys (the columns, named by the project's
vocabulary, docs/names.md). CSV cells hold the values as Python writes them (``0.25``,
``nan``), a missing value (None) as an empty cell, lines ended by ``"\\n"``. Markdown cells are
:func:`format_cell`'s: numbers to 4 significant digits, booleans as yes/no, a missing value
(None, NaN) as a dash.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "append_csv_row",
    "csv_text",
    "format_cell",
    "markdown_table",
    "write_csv",
    "write_table",
]

Row = Mapping[str, Any]


def format_cell(value: Any) -> str:
    """A Markdown cell as text: numbers to 4 significant digits, booleans as yes/no, a missing
    value (None, NaN) as a dash."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "\u2013"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def _columns(rows: Sequence[Row], columns: Sequence[str] | None) -> list[str]:
    return list(columns) if columns is not None else list(rows[0]) if rows else []


def markdown_table(rows: Sequence[Row], columns: Sequence[str] | None = None) -> str:
    """``rows`` as a Markdown table of ``columns`` (default: the first row's keys), cells as
    :func:`format_cell` writes them, ``|`` escaped; "" for no columns."""
    header = _columns(rows, columns)
    if not header:
        return ""
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    lines += [
        "| " + " | ".join(format_cell(row[k]).replace("|", "\\|") for k in header) + " |"
        for row in rows
    ]
    return "\n".join(lines)


def _writer(text: io.StringIO, header: list[str]) -> csv.DictWriter:
    return csv.DictWriter(text, fieldnames=header, lineterminator="\n")


def csv_text(rows: Sequence[Row], columns: Sequence[str] | None = None) -> str:
    """``rows`` as CSV text with a header of ``columns`` (default: the first row's keys).

    Raises:
        ValueError: for a row with a key that is no column.
    """
    text = io.StringIO()
    writer = _writer(text, _columns(rows, columns))
    writer.writeheader()
    writer.writerows(rows)
    return text.getvalue()


def write_csv(path: str | Path, rows: Sequence[Row], columns: Sequence[str] | None = None) -> Path:
    """Write :func:`csv_text` of ``rows`` to ``path``; returns the path."""
    path = Path(path)
    path.write_text(csv_text(rows, columns))
    return path


def append_csv_row(path: str | Path, row: Row) -> None:
    """Append ``row`` to the CSV file ``path``, first writing its header where the file is new
    (a log that grows a row at a time)."""
    path = Path(path)
    header = list(row)
    text = io.StringIO()
    writer = _writer(text, header)
    if not path.exists():
        writer.writeheader()
    writer.writerow(row)
    with path.open("a") as fh:
        fh.write(text.getvalue())


def write_table(folder: str | Path, stem: str, rows: Sequence[Row], notes: str = "") -> None:
    """``rows`` (at least one) as ``folder/stem.csv`` and ``folder/stem.md``: the Markdown table,
    then ``notes`` after an empty line where given."""
    folder = Path(folder)
    write_csv(folder / f"{stem}.csv", rows)
    text = markdown_table(rows) + "\n" + (f"\n{notes}\n" if notes else "")
    (folder / f"{stem}.md").write_text(text)
