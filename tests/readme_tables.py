"""Checking a table copied into the README or a docs page against the one a command wrote: the same
text around the numbers, every number within its band but never tighter than half a unit of its
last printed digit (so a number that rounds to another printed value differs).  Used by
tests/test_paper_full.py (``summary.md``: docs/paper.md, and its first table in the README),
tests/test_compare.py (``compare.md``: docs/compare.md, and some of its rows in the README) and
tests/test_modes.py (the modes table in docs/plant.md)."""

from __future__ import annotations

import re

NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def between(text: str, begin: str, end: str, where: str) -> str:
    """The text between the markers ``begin`` and ``end`` (each once in ``text``), stripped, with one
    final newline; ``where`` names the file in the failure."""
    assert text.count(begin) == 1 and text.count(end) == 1, f"{where} lost the markers {begin} … {end}"
    inner = text.split(begin, 1)[1].split(end, 1)[0]
    return inner.strip() + "\n"


def table_after(text: str, header: str) -> str:
    """The Markdown table of ``text`` whose header line starts with ``header``: that line and the
    ``|`` lines after it, with one final newline."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(header))
    end = next((i for i in range(start, len(lines)) if not lines[i].startswith("|")), len(lines))
    return "\n".join(lines[start:end]) + "\n"


def first_table(md: str) -> str:
    """The first paragraph of ``md`` (up to its first blank line): a command's first table."""
    return md.strip().split("\n\n", 1)[0] + "\n"


def masked(text: str) -> str:
    """The text with every number replaced by ``#``: what must match exactly."""
    return NUMBER.sub("#", text)


def number_problems(readme: str, run: str, tol: float, where: str) -> list[str]:
    """The numbers of ``readme`` (the copy) that differ from ``run``'s (same masked text) by more than
    the relative ``tol`` and half a unit of the copy's last printed digit (``tol`` = 0: the copy prints
    the run's numbers, digit for digit)."""
    problems = []
    for x, y in zip(NUMBER.findall(readme), NUMBER.findall(run), strict=True):
        digits = len(x.split(".")[1].split("e")[0]) if "." in x else 0
        unit = 10.0**-digits if "e" not in x else 0.0
        fx, fy = float(x), float(y)
        if abs(fx - fy) > max(tol * abs(fy), 0.5 * unit * 1.0001):
            problems.append(f"{where}: copy {x}, run {y} (band {tol:.0%})")
    return problems
