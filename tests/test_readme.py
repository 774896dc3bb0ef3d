"""The README's first screen: the name, what the project is, then the two command lines, the second
exactly what CI runs; and its tables are copies of the docs pages' (which the slow tests check
against the commands' own output)."""

from __future__ import annotations

import re
from pathlib import Path

from readme_tables import between

ROOT = Path(__file__).resolve().parents[1]
FIRST_SCREEN = 30
"""Lines of the README a reader sees first: the two command lines must start within them."""


def readme_commands() -> list[str]:
    blocks = re.findall(r"```bash\n(.*?)\n```", (ROOT / "README.md").read_text(), flags=re.S)
    return [b.strip() for b in blocks[:2]]


def test_readme_starts_with_the_two_command_lines() -> None:
    """The title, one paragraph, then the two command lines as the first code blocks of the page."""
    text = (ROOT / "README.md").read_text().splitlines()
    assert text[0].startswith("# ")
    fences = [i for i, line in enumerate(text) if line.startswith("```")]
    assert text[fences[0]] == "```bash" and text[fences[2]] == "```bash", "the first two blocks are bash"
    assert fences[3] < FIRST_SCREEN, f"the command lines end at line {fences[3] + 1}, past the first screen"
    prose = [line for line in text[1 : fences[0]] if line.strip()]
    assert prose and not any(line.startswith("#") for line in prose), "one paragraph before the commands"
    run_line, test_line = readme_commands()
    assert "pip install" in run_line and "etg-drake" in run_line
    assert "pytest" in test_line


def test_ci_runs_exactly_the_readme_test_line() -> None:
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert readme_commands()[1] in ci


def table_lines(block: str) -> list[str]:
    return [line for line in block.splitlines() if line.startswith("|")]


def _marked(page: str, begin: str, end: str) -> str:
    """The text of ``page`` between its markers ``<!-- begin -->`` and ``<!-- end of end -->``."""
    return between((ROOT / page).read_text(), f"<!-- {begin} -->", f"<!-- end of {end} -->", page)


def test_the_readme_results_table_is_docs_papers_first_table() -> None:
    """Copied, never retyped: the README's results table is, line for line, the first table of the
    ``summary.md`` copied into docs/paper.md (tests/test_paper_full.py checks both against a run)."""
    readme = _marked("README.md", "etg-drake paper: summary.md, first table", "summary.md, first table")
    docs = _marked("docs/paper.md", "etg-drake paper: summary.md", "summary.md")
    assert readme.strip() == docs.strip().split("\n\n", 1)[0]


def test_the_readme_comparison_rows_are_docs_compares() -> None:
    """Copied, never retyped: the README's comparison rows (and header) are lines of the ``compare.md``
    table copied into docs/compare.md (tests/test_compare.py checks both against a run)."""
    readme = _marked("README.md", "etg-drake compare: compare.md, some rows", "compare.md, some rows")
    docs = _marked("docs/compare.md", "etg-drake compare: compare.md", "compare.md")
    mine, theirs = table_lines(readme), table_lines(docs)
    assert mine[:2] == theirs[:2], "the same header"
    assert len(mine) > 2 and all(line in theirs[2:] for line in mine[2:]), "rows of docs/compare.md"
    assert mine[2:] == [line for line in theirs[2:] if line in mine[2:]], "in docs/compare.md's order"


def test_the_table_check_floor_is_half_a_unit_of_the_last_digit() -> None:
    """A copied number that rounds to another printed value than the run's fails, whatever its band."""
    from readme_tables import number_problems

    assert number_problems("| 0.0 |", "| 0.1 |", 0.05, "t")  # one unit of "0.0" differs
    assert number_problems("| 0.000 |", "| 0.001 |", 0.05, "t")
    assert not number_problems("| 0.000 |", "| 0.000 |", 0.05, "t")
    assert not number_problems("| 7.553 |", "| 7.600 |", 0.02, "t")  # inside the 2 % band
    assert number_problems("| 1.0000 |", "| 1.0001 |", 0.0, "t")  # tol 0: digit for digit
