"""The manual's pages link only to files that exist, and cite no work-item numbers, which a reader of
the package cannot look up (say what the thing is instead)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = sorted([ROOT / "README.md", ROOT / "CHANGELOG.md", *(ROOT / "docs").glob("*.md")])
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
WORK_ITEM = re.compile(r"\b(issue|session|stop) \d+", re.IGNORECASE)


def relative_links(text: str) -> list[str]:
    """The link targets of a Markdown text that are paths in the repository: no URL scheme, no
    in-page anchor; a path's own anchor (``page.md#part``) is cut off."""
    targets = []
    for target in LINK.findall(text):
        if re.match(r"[a-z][a-z0-9+.-]*:", target, flags=re.I) or target.startswith("#"):
            continue
        targets.append(target.split("#", 1)[0])
    return targets


def test_the_pages_exist() -> None:
    names = {p.relative_to(ROOT).as_posix() for p in PAGES}
    assert {"README.md", "CHANGELOG.md", "docs/controller.md"} <= names


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_resolves(page: Path) -> None:
    missing = [t for t in relative_links(page.read_text()) if not (page.parent / t).exists()]
    assert not missing, f"{page.relative_to(ROOT)}: no such file: {missing}"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_no_work_item_numbers(page: Path) -> None:
    hits = [
        f"{i}: {line.strip()}"
        for i, line in enumerate(page.read_text().splitlines(), 1)
        if WORK_ITEM.search(line)
    ]
    assert not hits, f"{page.relative_to(ROOT)} cites work items:\n" + "\n".join(hits)


def test_the_link_check_can_fail() -> None:
    text = "[a](docs/plant.md) ![b](figures/x.png) [c](https://x.org/y) [d](#part) [e](paper.md#part)"
    assert relative_links(text) == ["docs/plant.md", "figures/x.png", "paper.md"]
    assert WORK_ITEM.search("since Issue " + "10") and WORK_ITEM.search("session " + "7's")
    assert not WORK_ITEM.search("paper-notes item 15") and not WORK_ITEM.search("task 13")
