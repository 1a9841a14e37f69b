"""MkDocs hook: the installed layout of ``quadgym`` as a folder of links, for mkdocstrings.

The repository's ``optim/`` and ``train/`` folders are installed as ``quadgym.optim`` and
``quadgym.train`` (``package_dir`` in ``setup.py``), a layout that griffe, mkdocstrings' source
reader, cannot follow in an editable install. At the start of every ``mkdocs`` command this
hook lays out ``build/api-source/quadgym/`` as links to ``quadgym/*``, ``optim/`` and ``train/``,
which ``mkdocs.yml`` gives mkdocstrings as its search path.
"""

import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The folder mkdocstrings searches (``paths`` in ``mkdocs.yml``).
SOURCE = ROOT / "build" / "api-source"


def on_startup(command: str, dirty: bool) -> None:
    """Lay out ``SOURCE/quadgym`` afresh (links only), before mkdocstrings reads its config."""
    tree = SOURCE / "quadgym"
    if tree.exists():
        shutil.rmtree(tree)
    tree.mkdir(parents=True)
    links = {p.name: p for p in (ROOT / "quadgym").iterdir() if p.name != "__pycache__"}
    links |= {"optim": ROOT / "optim", "train": ROOT / "train"}
    for name, target in links.items():
        (tree / name).symlink_to(target)
