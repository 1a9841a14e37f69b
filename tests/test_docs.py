"""The README is a front door and the documentation describes the code as it is: README.md
stays short, its relative links resolve, and neither it nor docs/ tells the history of how a
figure was reached."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").rglob("*.md"))]
#: Most lines of README.md.
README_LINES = 300
#: Phrases of measurement history (case-insensitive, whole words). Physics that happens
#: "before touchdown" or "before the first stride" is not history, so no phrase is "before" alone.
HISTORY = [
    "the default before",
    "an earlier run",
    "the run before",
    "the check before",
    "in the latest run",
    "in the latest check",
    "earlier version",
    "previous version",
    "earlier revision",
    "v1 continuation",
    "v2 continuation",
    "before v2",
    "since v2",
    "before the term",
    "before the hand-over",
    "measured before",
    "as before",
    "than before",
    "used to be",
    "at commit",
    # spelled in pieces, as tests/test_repository.py spells its own phrases
    "issue " + "12",
    "#41",
    "closing " + "note",
    "this session",
]
_HISTORY = re.compile(
    "|".join(rf"(?<![\w#]){re.escape(phrase)}(?!\w)" for phrase in HISTORY), re.IGNORECASE
)
#: Markdown links and images: [text](target) and ![alt](target).
_LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def _history(text: str) -> list[str]:
    return [
        f"{n}: {match.group(0)!r} in {line.strip()[:80]!r}"
        for n, line in enumerate(text.splitlines(), start=1)
        for match in _HISTORY.finditer(line)
    ]


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_page_tells_the_history_of_its_figures(page):
    hits = _history(page.read_text())
    assert not hits, f"{page.relative_to(ROOT)}:\n" + "\n".join(hits)


@pytest.mark.parametrize(
    "line",
    [
        "the default before v2 was another continuation",
        "In an earlier run the optimum was lower.",
        "as in the run before, 8 of 8 were valid",
        "the V1 continuation redistributes the mesh",
        "see " + "issue " + "12 and #41",
        "measured before the hand-over term existed",
    ],
)
def test_the_history_phrases_catch_history(line):
    assert _history(line)


@pytest.mark.parametrize(
    "line",
    [
        "the fore-aft force brakes before touchdown of the next limb",
        "a stance that began before the first stride",
        "the leading contact is loaded before the trailing one unloads",
        "a leg pushes only while no longer than its standing length",
        "tissue 12 of the sample, entry #410",
    ],
)
def test_the_history_phrases_spare_physics(line):
    assert not _history(line)


def test_the_readme_is_short():
    lines = len(README.read_text().splitlines())
    assert lines <= README_LINES, f"README.md has {lines} lines, at most {README_LINES}"


def test_every_relative_link_of_the_readme_is_a_file():
    targets = _LINK.findall(README.read_text())
    relative = [t for t in targets if not re.match(r"[a-z]+:", t) and not t.startswith("#")]
    assert relative, "README.md links to no file of the repository"
    missing = [t for t in relative if not (ROOT / t.split("#")[0]).exists()]
    assert not missing, f"README.md links to missing files: {missing}"


def test_the_readme_keeps_the_two_commands_of_its_quick_start():
    text = README.read_text()
    install = 'python3 -m venv .venv && . .venv/bin/activate && pip install -e ".[test]" && '
    assert install + "quadgym solve\n" in text
    assert "python -m pytest -q\n" in text
