"""Checking a table copied into the README against the one a command wrote: the same text around
the numbers, every number within its band but never tighter than one unit of its last printed digit.
Used by tests/test_paper_full.py (``summary.md``) and tests/test_compare.py (``compare.md``)."""

from __future__ import annotations

import re

NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def masked(text: str) -> str:
    """The text with every number replaced by ``#``: what must match exactly."""
    return NUMBER.sub("#", text)


def number_problems(readme: str, run: str, tol: float, where: str) -> list[str]:
    """The numbers of ``readme`` that differ from ``run``'s (same masked text) by more than the
    relative ``tol`` and one unit of the README's last printed digit."""
    problems = []
    for x, y in zip(NUMBER.findall(readme), NUMBER.findall(run), strict=True):
        digits = len(x.split(".")[1].split("e")[0]) if "." in x else 0
        unit = 10.0**-digits if "e" not in x else 0.0
        fx, fy = float(x), float(y)
        if abs(fx - fy) > max(tol * abs(fy), unit * 1.0001):
            problems.append(f"{where}: README {x}, run {y} (band {tol:.0%})")
    return problems
