"""The docs' figures whose commands take minutes: each test runs the command and checks the docs'
copy, as the session tests do for the paper's and compare's tables.

These are marked ``slow`` and left out of the default run (and CI's, which keeps to ~10 minutes);
run them with ``python -m pytest -m slow`` (on a quiet 2-core machine the drift, mismatch and
``--variants`` tests take about 2 minutes and each 60-run random suite about 6).  Each prints the
command's table when it fails, to be copied into the docs.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from readme_tables import NUMBER, masked, number_problems, table_after

from etg_drake.cli import main

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"

pytestmark = pytest.mark.slow


def _same_table(copy: str, run: str, tol: float, where: str) -> None:
    assert masked(copy) == masked(run), f"{where} is not the command's table; the command wrote:\n{run}"
    problems = number_problems(copy, run, tol, where)
    assert not problems, "\n".join(problems) + f"\n\nthe command wrote:\n{run}"


def test_the_paper_loop_drifts_as_the_docs_say() -> None:
    """docs/paper.md and docs/plant.md: on the paper's loop the gears' sag drifts the motors off the
    target, TG ‖k(q) − p_f‖ 9.6 mm at 7 s and 14.5 mm at 12 s, ETG 14.1 mm at 12 s."""
    from etg_drake.model.kinematics import end_effector_position
    from etg_drake.params import ControllerParams
    from etg_drake.scenario import paper_scenario
    from etg_drake.simulate import run

    def error_mm(gen: str, times: tuple[float, ...]) -> list[float]:
        sc = paper_scenario(gen, controller=ControllerParams(), duration=12.0)  # tracking off
        log = run(sc).log
        k = np.array([end_effector_position(q, sc.robot) for q in log["q"]])
        e = np.linalg.norm(k - sc.target_array, axis=1)
        return [1e3 * float(e[np.argmin(np.abs(log["q_t"] - t))]) for t in times]

    tg_7, tg_12 = error_mm("tg", (7.0, 12.0))
    (etg_12,) = error_mm("etg", (12.0,))
    printed = {"TG at 7 s": (tg_7, 9.6), "TG at 12 s": (tg_12, 14.5), "ETG at 12 s": (etg_12, 14.1)}
    for what, (value, copy) in printed.items():
        assert value == pytest.approx(copy, abs=0.05), f"{what}: {value:.2f} mm, the docs print {copy}"
    assert text_has("paper.md", "9.6 mm at 7 s") and text_has("paper.md", "ETG 14.1 mm")


def text_has(page: str, words: str) -> bool:
    return words in " ".join((DOCS / page).read_text().split())


def test_the_mismatch_study_table_is_the_sweeps(tmp_path: Path) -> None:
    """docs/sweep.md's table is ``etg-drake sweep examples/sweeps/mismatch_study.yaml``'s summary.md."""
    out = tmp_path / "mismatch"
    code = main(
        ["sweep", str(ROOT / "examples/sweeps/mismatch_study.yaml"), "--out", str(out), "--workers", "2"]
    )
    assert code == 0
    header = "| id | label | plant.tip_payload_mass"
    copy = table_after((DOCS / "sweep.md").read_text(), header)
    run = table_after((out / "summary.md").read_text(), header)
    _same_table(copy, run, 0.02, "docs/sweep.md, the mismatch study")


def test_the_variants_table_is_the_commands(tmp_path: Path) -> None:
    """docs/paper.md's ``--variants`` table is :func:`etg_drake.paper.run_variants`' (what
    ``etg-drake paper --variants`` prints)."""
    from etg_drake.paper import run_variants, variants_table

    rows = run_variants(tmp_path / "variants")
    run = variants_table(rows) + "\n"
    copy = table_after((DOCS / "paper.md").read_text(), "| reading | TG time, s")
    _same_table(copy, run, 0.02, "docs/paper.md, the --variants table")


@pytest.mark.parametrize(
    ("sweeps", "seed", "heading"),
    [
        (("timewarp_random.yaml", "timewarp_random_etg.yaml"), 0, "tuned"),
        (("timewarp_random_validation.yaml",), 1, "validated"),
    ],
)
def test_the_random_suite_tables_are_the_sweeps(
    tmp_path: Path, sweeps: tuple[str, ...], seed: int, heading: str
) -> None:
    """docs/timewarp.md's random-suite tables: the seed-0 suite the defaults were chosen on, and the
    seed-1 suite that validates them, as ``benchmarks/random_suite.py --sweep`` tabulates the sweeps."""
    dirs = []
    for name in sweeps:
        out = tmp_path / Path(name).stem
        assert main(["sweep", str(ROOT / "examples/sweeps" / name), "--out", str(out), "--workers", "2"]) == 0
        dirs.append(str(out))
    subprocess.run(
        [sys.executable, str(ROOT / "benchmarks/random_suite.py"), "--sweep", *dirs, "--seed", str(seed),
         "--out", str(tmp_path / "table")],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    check_random_suite((tmp_path / "table" / "table.md").read_text(), heading)


def check_random_suite(run: str, heading: str) -> None:
    """docs/timewarp.md's tables of the suite ``heading`` ("tuned", "validated") are ``run``'s (the
    table ``benchmarks/random_suite.py --sweep`` writes), and the README's counts of runs over the
    limits are the table's."""
    text = (DOCS / "timewarp.md").read_text()
    section = text.split(f"<!-- random suite, {heading} -->", 1)[1]
    for header in ("| generator | runs | reached", "| task | heading, rad"):
        _same_table(
            table_after(section, header), table_after(run, header), 0.02, f"docs/timewarp.md ({heading})"
        )
    over = {
        line.split("|")[1].strip(): int(line.split("|")[4])
        for line in table_after(run, "| generator | runs | reached").splitlines()[2:]
    }
    readme = " ".join((ROOT / "README.md").read_text().split())
    if heading == "tuned":
        assert over["etg_timewarp"] == 0 and f"the paper's ETG leaves them in {over['etg']}," in readme
    else:
        assert f"in {over['etg_timewarp']} against {over['etg']}" in readme


SUITE_ONLY = "tg,etg,etg_timewarp,time_optimal,jerk_limited,shaped,shaped_ei"
"""The generators of the README's first suite (every one the registry had when it was measured)."""
FAST_ONLY = "etg_fast,time_optimal,shaped_ei"
"""The generators of the README's ``etg_fast`` suite."""
SUITES = {
    "all": (["--random", "100", "--seed", "1", "--only", SUITE_ONLY]),
    "etg_fast": (["--random", "200", "--seed", "11", "--only", FAST_ONLY]),
}
"""The README's two suites: ``compare`` arguments (with ``--workers 2``)."""
SUITE_END = "<!-- end of suite.md -->"
EVENTS_BEGIN = "<!-- etg-drake compare --events examples/compare/events.yaml: events.md -->"
EVENTS_END = "<!-- end of events.md -->"


def _cells(md: str) -> list[list[str]]:
    return [[c.strip() for c in line.split("|")[1:-1]] for line in md.strip().splitlines()[2:]]


def suite_begin(args: list[str]) -> str:
    """The marker before a suite's table in the README and docs: its command line."""
    return f"<!-- etg-drake compare {' '.join(args)} --workers 2: suite.md -->"


@pytest.mark.parametrize("suite", sorted(SUITES))
def test_the_readme_suite_summaries_are_the_commands(tmp_path: Path, suite: str) -> None:
    """The README's suite summaries (and docs/compare.md's or docs/etg_fast.md's copies) are their
    commands' suite.md: the counts digit for digit, the ratios within 2 %, the other figures within
    5 %.  About 55 minutes (the first) and 30 minutes (``etg_fast``'s) on 2 cores."""
    from readme_tables import between

    args = SUITES[suite]
    out = tmp_path / "suite"
    assert main(["compare", *args, "--workers", "2", "--out", str(out)]) == 0
    run = table_after((out / "suite.md").read_text(), "| generator |")
    docs = DOCS / ("compare.md" if suite == "all" else "etg_fast.md")
    for where in (ROOT / "README.md", docs):
        copy = table_after(
            between(where.read_text(), suite_begin(args), SUITE_END, where.name), "| generator |"
        )
        assert masked(copy) == masked(run), f"{where.name} is not suite.md:\n{run}"
        for mine, theirs in zip(_cells(copy), _cells(run), strict=True):
            for i, (a, b) in enumerate(zip(mine, theirs, strict=True)):
                tol = 0.0 if i <= 6 else 0.02 if i == 7 else 0.05
                problems = number_problems(a, b, tol, f"{where.name} {mine[0]} column {i}")
                assert not problems, "\n".join(problems) + f"\n\nsuite.md:\n{run}"
    if suite == "etg_fast":  # what the generator promises on it (docs/etg_fast.md)
        row = next(c for c in _cells(run) if c[0] == "etg_fast")
        assert row[1] == row[3] == "200" and row[4] == "0" and row[6] == "0"
        median, p90, _ = (float(x) for x in row[7].split("/"))
        assert median <= 1.2 and p90 <= 1.35
        rows = json.loads((out / "rows.json").read_text())
        fast = [r for r in rows if r["generator"] == "etg_fast"]
        assert len(fast) == 200 and all(r["tau_margin_excess"] == 0.0 for r in fast)  # inside the margins


def test_the_readme_events_table_is_the_commands(tmp_path: Path) -> None:
    """The README's events table (and docs/compare.md's copy) is `compare --events`'s events.md: the
    statuses exactly, the online and tracked rows' figures within 2 % (times) and 5 % (the rest);
    the replanned rows depend on the planner's CPU time on the machine (their delay sets where the
    new plan starts), so only their status and time are held, the time to 10 %.  About 5 minutes
    on 2 cores."""
    from readme_tables import between

    out = tmp_path / "events"
    code = main(["compare", "--events", str(ROOT / "examples/compare/events.yaml"), "--out", str(out)])
    assert code in (0, 1)
    run = (out / "events.md").read_text()
    for where in (ROOT / "README.md", DOCS / "compare.md"):
        copy = between(where.read_text(), EVENTS_BEGIN, EVENTS_END, where.name)
        for mine, theirs in zip(_cells(copy), _cells(run), strict=True):
            assert mine[:3] == theirs[:3], f"{where.name}: {mine[:3]} against {theirs[:3]}\n\n{run}"
            replan = mine[1].endswith("_replan")
            for i in range(3, len(mine)):
                if replan and i not in (3, 4):
                    continue  # its excess, residual and delay follow the planner's CPU time
                tol = (0.10 if replan else 0.02) if i in (3, 4) else 0.05
                if masked(mine[i]) != masked(theirs[i]):
                    raise AssertionError(
                        f"{where.name} {mine[:2]} column {i}: {mine[i]} / {theirs[i]}\n\n{run}"
                    )
                problems = number_problems(mine[i], theirs[i], tol, f"{where.name} {mine[:2]} column {i}")
                assert not problems, "\n".join(problems) + f"\n\nevents.md:\n{run}"


def test_the_readme_mecanum_figures_are_the_paper_commands(tmp_path: Path) -> None:
    """The README's Mecanum paragraph and docs/mecanum.md's Fig. 9 table: `etg-drake paper` and
    `etg-drake paper --platform mecanum` (task times to the printed digit, the ratio of the ETG's Z
    above 30 Hz to one decimal).  About 3 minutes on 2 cores."""
    for platform in ("differential", "mecanum"):
        assert main(["paper", "--platform", platform, "--out", str(tmp_path / platform)]) == 0
    check_mecanum_figures(tmp_path / "differential", tmp_path / "mecanum")


def check_mecanum_figures(differential: Path, mecanum: Path) -> None:
    import json

    highs = {}
    for name, out in (("differential", differential), ("mecanum", mecanum)):
        summary = json.loads((out / "summary.json").read_text())
        row = next(r for r in summary["paper_comparison"] if r["claim"].startswith("Fig. 9 above 30 Hz"))
        highs[name] = [float(x) for x in NUMBER.findall(row["measured"])[-6:]]
    times = (mecanum / "summary.md").read_text().splitlines()[2]
    readme = " ".join((ROOT / "README.md").read_text().split())
    tg, etg = (float(c) for c in times.split("|")[2:4])
    assert f"(TG {tg:.3f} s, ETG {etg:.3f} s)" in readme
    ratio = highs["mecanum"][5] / highs["differential"][5]  # the ETG's Z
    assert f"Z acceleration there is {ratio:.1f}× the (2,0) drive's" in readme
    mecanum_md = (DOCS / "mecanum.md").read_text()
    for name, label in (("differential", "(2,0) drive"), ("mecanum", "Mecanum wheels")):
        h = highs[name]
        line = f"| {label} | {h[0]:.4f} / {h[1]:.4f} / {h[2]:.4f} | {h[3]:.4f} / {h[4]:.4f} / {h[5]:.4f} |"
        assert line in mecanum_md, line
