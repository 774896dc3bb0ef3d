"""The README's two lines: the second is exactly what CI runs."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def readme_commands() -> list[str]:
    blocks = re.findall(r"```bash\n(.*?)\n```", (ROOT / "README.md").read_text(), flags=re.S)
    return [b.strip() for b in blocks[:2]]


def test_readme_starts_with_the_two_command_lines() -> None:
    text = (ROOT / "README.md").read_text().splitlines()
    assert text[0].startswith("# ")
    assert text[2] == "```bash"
    run_line, test_line = readme_commands()
    assert "pip install" in run_line and "etg-drake" in run_line
    assert "pytest" in test_line


def test_ci_runs_exactly_the_readme_test_line() -> None:
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert readme_commands()[1] in ci
