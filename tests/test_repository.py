"""The repository speaks to outside readers: no references to the team's process or to files
outside the repository, in code, docs or configuration."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SKIP = {".git", ".venv", "venv", "build", "dist", "runs", "out", "__pycache__"}
SUFFIXES = {".py", ".pyx", ".md", ".toml", ".yml", ".yaml", ".cff", ".cfg", ".txt", ".in"}
# Spelled in pieces so that this file does not match itself.
FORBIDDEN = re.compile(
    "|".join(
        [
            r"\bissues?\s+#?\d",
            "issue's " + "notes",
            "closing " + "note",
            r"\.\./" + "shared",
            "NOTES" + r"\.md",
            "NOTES " + "erratum",
            "these " + "machines",
            "here EGL " + "works",
        ]
    ),
    re.IGNORECASE,
)


def _files():
    for path in ROOT.rglob("*"):
        parts = set(path.relative_to(ROOT).parts)
        if parts & SKIP or any(p.endswith(".egg-info") for p in parts) or not path.is_file():
            continue
        if path.suffix in SUFFIXES or path.name == "run":
            yield path


def test_no_file_refers_to_the_teams_process_or_outside_files():
    hits = [
        f"{path.relative_to(ROOT)}:{n}: {line.strip()}"
        for path in _files()
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), start=1)
        if FORBIDDEN.search(line)
    ]
    assert not hits, "\n".join(hits)


def test_license_and_citation_are_present():
    assert "MIT License" in (ROOT / "LICENSE").read_text()
    citation = (ROOT / "CITATION.cff").read_text()
    assert "cff-version" in citation and "10.1371/journal.pcbi.1007444" in citation
