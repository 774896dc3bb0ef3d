"""Every script in examples/ runs as a user would run it (short durations), and prints its figures."""

from __future__ import annotations

import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def number(pattern: str, text: str) -> list[float]:
    """The numbers the script printed where ``pattern`` (a regex with groups) matches."""
    match = re.search(pattern, text)
    assert match, (pattern, text)
    return [float(g) for g in match.groups()]


def check_ideal(out: str) -> None:
    # the ideal model's figures as docs/commands.md ("`etg-drake ideal`") prints them, to its last digit
    assert number(r"task time \(tol 3\.7 mm\)\s+= ([\d.]+) s", out)[0] == pytest.approx(7.130, abs=5e-4)
    assert number(r"final error at t = 12 s\s+= ([\d.e+-]+) m", out)[0] == pytest.approx(3.3e-5, abs=0.05e-5)
    assert number(r"max \|A\(q\) qdot\|\s+= ([\d.e+-]+)", out)[0] < 1e-12
    m0, m1 = number(r"manipulability start / end = ([\d.]+) / ([\d.]+)", out)
    assert m0 == pytest.approx(0.01001, abs=5e-6) and m1 == pytest.approx(0.02459, abs=5e-6)


def check_by_hand(out: str) -> None:
    # ε_τ = 0.3: the wheel torques the hand-built ETG sends stay inside ±0.2 (1 − 0.3) = ±0.14 N·m
    peaks = number(r"peak wheel torques \[([\d.]+)\s+([\d.]+)\] N·m", out)
    assert max(peaks) <= 0.14 + 1e-4 and max(peaks) >= 0.139  # it drives at the margin, not below it
    # the largest feasible u(0) under these margins (measured 0.059; 0.078 with Table 1's ε_τ = 0.1)
    assert number(r"u\(0\) = ([\d.]+)", out)[0] == pytest.approx(0.059, abs=0.003)


RUNS: dict[str, tuple[list[str], Callable[[str], None]]] = {
    "ideal_model.py": ([], check_ideal),
    "build_diagram_by_hand.py": (["--duration", "0.5"], check_by_hand),
}


def test_every_example_script_is_run_here() -> None:
    assert {p.name for p in EXAMPLES.glob("*.py")} == set(RUNS)


@pytest.mark.parametrize("script", sorted(RUNS))
def test_example_runs(script: str, tmp_path: Path) -> None:
    args, check = RUNS[script]
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *args],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    check(proc.stdout)
