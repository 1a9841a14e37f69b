"""One section of ``report.md``: a paper figure's PNGs, its table (also as CSV), the findings
beside the paper's values, and the paper values it cites (:mod:`quadgym.paper_values`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from quadgym import paper_values as paper
from quadgym.app.report.drawing import MissingData
from quadgym.app.store_table import StoreTable
from quadgym.paper_values import Stated
from quadgym.tables import markdown_table, write_csv

__all__ = ["NOT_OURS", "TABLE2_CITED", "Section", "cite"]

#: The line of a section whose store is not the paper's case; ``case`` names the paper's.
NOT_OURS = "Not the paper's case ({case}): its values are not shown."
#: Table 2's measured gaits, for the list of where each paper value is stated.
TABLE2_CITED = Stated(
    "Table 2 gait classification, PL, DFh, DFf",
    paper.TABLE2_WHERE,
    "Empirical data used for validation and as input (bold) for the model.",
    "empirical",
)


@dataclass
class Section:
    """One part of report.md: a paper figure's PNGs, its table (also as CSV) and findings.

    Attributes:
        title, about: heading and a sentence on what it shows.
        figures: PNGs written; skipped: "Fig N: why" for each figure not drawn.
        rows: the table, measured values beside the paper's; csv: its file name.
        lines: measured-against-paper sentences; cited: the paper values used.
    """

    title: str
    about: str
    figures: list[Path] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    rows: list[dict] = field(default_factory=list)
    csv: str | None = None
    lines: list[str] = field(default_factory=list)
    cited: list[Stated] = field(default_factory=list)

    def draw(self, label: str, figure, table: StoreTable, out: Path) -> None:
        """Run ``figure(table, out)``; on :class:`MissingData` record why ``label`` is skipped."""
        try:
            self.figures += figure(table, out)
        except MissingData as why:
            self.skipped.append(f"{label}: {why}")

    def table(self, out: Path, name: str, rows: list[dict]) -> None:
        """Keep ``rows`` as the section's table and write them to ``out/name``."""
        if rows:
            self.rows, self.csv = rows, write_csv(out / name, rows).name

    def markdown(self) -> list[str]:
        lines = [f"## {self.title}", "", self.about, ""]
        for path in self.figures:
            lines += [f"![{path.stem}]({path.name})", ""]
        if self.rows:
            lines += [markdown_table(self.rows), "", f"Table: [{self.csv}]({self.csv})", ""]
        lines += [f"- {line}" for line in self.lines]
        lines += [f"- Skipped {why}" for why in self.skipped]
        return lines


def cite(stated: Stated | None, section: Section):
    """The stated value (a range as text), noted as cited by ``section``; None when there is
    none."""
    if stated is None:
        return None
    section.cited.append(stated)
    return stated.text() if isinstance(stated.value, tuple) else stated.value
