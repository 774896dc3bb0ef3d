"""``etg-drake compare`` on the paper's scenario: every generator runs to ok, and the figures of
docs/compare.md (the whole table) and of the README (some of its rows, and its headline).

One module-scoped compare run (without the jerk sweep, with the modes of docs/plant.md given, so
that the test does not identify them again: tests/test_modes.py does) is shared by the tests.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from readme_tables import between, masked, number_problems

from etg_drake import generators
from etg_drake.cli import main
from etg_drake.compare.planning import shaping_modes

ROOT = Path(__file__).resolve().parents[1]
OFFLINE = tuple(n for n in generators.names("offline") if n != "jerk_sweep")
"""The offline plans the test session runs (the jerk sweep only runs in the full command)."""

REQUIRED = (
    "generator", "status", "task_time_s", "planned_duration_s", "tau_limit_excess",
    "tip_accel_band_10_20hz", "residual_vibration", "tau_rate_peak",
)  # fmt: skip


@pytest.fixture
def compared(compare_run):  # type: ignore[no-untyped-def]
    """The session's compare run (tests/conftest.py)."""
    return compare_run


def test_every_generator_runs_to_ok(compared) -> None:  # type: ignore[no-untyped-def]
    out, result, rows = compared
    assert set(rows) == set(generators.names()) - {"jerk_sweep"}
    for name, row in rows.items():
        assert row["status"] == "ok", (name, row["status_detail"])
    on_disk = json.loads((out / "compare.json").read_text())
    assert [r["generator"] for r in on_disk] == [r["generator"] for r in result.rows]
    for r in on_disk:
        for key in REQUIRED:
            assert key in r
    for name in (
        "compare.md",
        "pareto.png",
        "time_series.png",
        "replay.html",
        *(f"{n}/log.npz" for n in rows),
    ):
        assert (out / name).is_file(), name
    html = (out / "replay.html").read_text()
    for name in rows:
        assert f"{name}: y" in html  # the legend labels every robot


def test_offline_generators_keep_the_model_inside_the_margins(compared) -> None:  # type: ignore[no-untyped-def]
    _, _, rows = compared
    for name in OFFLINE:
        assert rows[name]["model_margin_usage"] <= 1.00005, name  # printed: ≤ 1.0000
        assert rows[name]["planned_duration_s"] > 0
    assert rows["tg"]["planned_duration_s"] is None


def test_the_readme_figures(compared) -> None:  # type: ignore[no-untyped-def]
    """The comparison's headline (the README's "Comparison with other motion generators", and
    docs/compare.md's reading of the results), within bands."""
    _, _, rows = compared
    to = rows["time_optimal"]
    assert to["task_time_s"] == pytest.approx(5.46, abs=0.05)
    assert to["task_time_ratio"] == pytest.approx(1.0, abs=0.02)
    assert to["tau_limit_excess"] <= 0.005  # tracked on the margin: the feedback stays inside the limits
    # the TG breaks the limits, the ETG does not, and takes 1.39x the time-optimal task time
    assert rows["tg"]["tau_limit_excess"] > 1.0
    assert rows["etg"]["tau_limit_excess"] <= 0.005
    assert rows["etg"]["task_time_ratio"] == pytest.approx(1.386, abs=0.03)
    assert rows["shaped"]["task_time_ratio"] < 1.03
    assert rows["jerk_limited"]["task_time_ratio"] == pytest.approx(1.126, abs=0.03)
    for name in OFFLINE:  # every retiming of the TG's path is faster than the ETG
        assert rows[name]["task_time_s"] < rows["etg"]["task_time_s"], name
    # residual vibration: the ETG's exponential arrival leaves none; the time-optimal stop rings the
    # modes; shaping it removes ≥ 20x of that for ~1.5 % more time
    resid = {n: r["residual_vibration"] for n, r in rows.items()}
    assert resid["etg"] < 1e-6 and resid["tg"] < 1e-6
    assert resid["time_optimal"] > 0.005
    assert resid["shaped"] < resid["time_optimal"] / 20 and resid["shaped_ei"] < resid["time_optimal"] / 20
    # the harshness of the controls: the ETG's wheel torque is the smoothest
    assert rows["etg"]["tau_rate_peak"] < 2.0 < 50.0 < rows["time_optimal"]["tau_rate_peak"]
    for name in ("tg", *OFFLINE):
        assert rows["etg"]["tau_rate_peak"] < rows[name]["tau_rate_peak"], name


def test_etg_fast_on_the_paper_task(compared) -> None:  # type: ignore[no-untyped-def]
    """etg_fast on the paper's task (docs/etg_fast.md): within 10 % of the tracked time-optimal task
    time, inside the limits with every step feasible, no more residual vibration than the EI-shaped
    plan, no more 10–20 Hz band on Y and Z than the paper's ETG, and the tip does not leave the ball
    after its first entry."""
    out, _, rows = compared
    fast, to = rows["etg_fast"], rows["time_optimal"]
    assert fast["task_time_s"] <= 1.10 * to["task_time_s"]
    assert fast["tau_limit_excess"] == 0.0 and fast["vcc_infeasible_steps"] == 0
    assert fast["residual_vibration"] <= rows["shaped_ei"]["residual_vibration"]
    for axis in (1, 2):
        assert fast["tip_accel_band_10_20hz"][axis] <= rows["etg"]["tip_accel_band_10_20hz"][axis]
    metrics = json.loads((out / "etg_fast" / "metrics.json").read_text())
    assert metrics["task_time_first_reach_s"] == metrics["task_time_s"]
    # the README's and docs/etg_fast.md's sentences, at their printed digits
    ratio, to_ei = (
        fast["task_time_s"] / to["task_time_s"],
        fast["task_time_s"] / rows["shaped_ei"]["task_time_s"],
    )
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert f"{fast['task_time_s']:.3f} s, {ratio:.3f}× the tracked time-optimal time" in readme
    assert f"time and {to_ei:.3f}× the EI-shaped plan's" in readme
    mantissa, exponent = f"{fast['residual_vibration']:.2e}".split("e")
    assert f"{mantissa}·10⁻{'⁰¹²³⁴⁵⁶⁷⁸⁹'[-int(exponent)]}" in readme


BEGIN, END = "<!-- etg-drake compare: compare.md -->", "<!-- end of compare.md -->"
"""Around the whole ``compare.md`` table in docs/compare.md."""
EXCERPT_BEGIN = "<!-- etg-drake compare: compare.md, some rows -->"
EXCERPT_END = "<!-- end of compare.md, some rows -->"
"""Around the README's rows of it (the header and some rows, copied)."""
TIME_COLUMNS = (1, 2, 3)
"""Cells (after the generator's name) held to ±2 %: task time, its ratio, the planned duration;
the others (torques, RMS figures, rates) to ±5 %, never tighter than half a unit of the last printed
digit."""
MARGIN_COLUMN = 9
"""The offline plan's largest τ / margin on the model: held to its printed digits (≤ 1.0000 is the claim)."""
UNCHECKED_COLUMNS = (10,)
"""The controller's µs per step: a wall-clock figure of the machine, not of the method."""


def table_header(md: str) -> str:
    return next(line for line in md.strip().splitlines() if line.startswith("| "))


def table_rows(md: str) -> dict[str, list[str]]:
    rows = [line for line in md.strip().splitlines() if line.startswith("| ")][1:]
    return {row.split("|")[1].strip(): [c.strip() for c in row.split("|")[2:-1]] for row in rows}


def table_problems(copy: str, run: str, *, every_row: bool = True) -> list[str]:
    """Every difference between a copy of the comparison table and the run's ``compare.md``: each
    of the run's rows (``every_row``) or each of the copy's rows (otherwise, an excerpt) must be in
    both, every cell within its band, under the same header."""
    problems = []
    mine, theirs = table_rows(copy), table_rows(run)
    if table_header(copy) != table_header(run):
        problems.append(f"header: copy {table_header(copy)!r}, run {table_header(run)!r}")
    for name in theirs if every_row else mine:
        if name not in mine:
            problems.append(f"the copy lacks the row {name}")
            continue
        if name not in theirs:
            problems.append(f"the run has no row {name}")
            continue
        for i, (a, b) in enumerate(zip(mine[name], theirs[name], strict=True)):
            if i in UNCHECKED_COLUMNS:
                continue
            if masked(a) != masked(b):
                problems.append(f"{name}, column {i}: copy {a!r}, run {b!r}")
                continue
            tol = 0.0 if i == MARGIN_COLUMN else 0.02 if i in TIME_COLUMNS else 0.05
            problems += number_problems(a, b, tol, f"{name}, column {i}")
    return problems


def test_the_docs_table_is_compare_md_within_bands(compared) -> None:  # type: ignore[no-untyped-def]
    """Every row the run writes is in docs/compare.md's table (copied from compare.md) within its
    band; its jerk-sweep rows come from the full command (the test skips the sweep's runs)."""
    out, _, _ = compared
    docs = between((ROOT / "docs" / "compare.md").read_text(), BEGIN, END, "docs/compare.md")
    run_md = (out / "compare.md").read_text()
    problems = table_problems(docs, run_md)
    assert not problems, "\n".join(problems) + "\n\nthe run's compare.md:\n" + run_md
    assert set(table_rows(docs)) - set(table_rows(run_md)) == {f"jerk_sweep_{ms}ms" for ms in (10, 30, 300)}


def test_the_readme_rows_are_compare_md_within_bands(compared) -> None:  # type: ignore[no-untyped-def]
    """The README's rows of the comparison (copied from compare.md) are the run's within their bands."""
    out, _, _ = compared
    readme = between((ROOT / "README.md").read_text(), EXCERPT_BEGIN, EXCERPT_END, "README.md")
    run_md = (out / "compare.md").read_text()
    assert {"tg", "etg", "time_optimal", "shaped"} <= set(table_rows(readme))
    problems = table_problems(readme, run_md, every_row=False)
    assert not problems, "\n".join(problems) + "\n\nthe run's compare.md:\n" + run_md


def test_the_table_check_can_fail() -> None:
    head = "| generator | a | b |\n|---|---|---|\n"
    base = head + "| etg | ok | 7.553 | 0.0074 | 0.2 | 0.2 | 0.2 | 0.2 | 0.2 | 0.2 | 0.2 | 920 |"
    assert table_problems(base, base) == []
    assert table_problems(base, base.replace("7.553", "7.780"))  # +3 % on a time
    assert table_problems(base, base.replace("0.0074", "0.0079"))  # +6.8 % on an RMS
    assert not table_problems(base, base.replace("920", "300"))  # the µs column is not checked
    assert table_problems(base, base.replace("| ok |", "| failed |"))
    two = base + "\n| tg | ok | 7.273 | 0.0348 | 0.2 | 0.2 | 0.2 | 0.2 | 0.2 | 0.2 | 0.2 | 447 |"
    assert table_problems(base, two)  # the copy lacks a row of the run
    assert table_problems(base, two, every_row=False) == []  # an excerpt may
    assert table_problems(two, base, every_row=False)  # but not hold a row the run lacks
    assert table_problems(base, two.replace("7.273", "7.500"), every_row=False) == []  # tg not copied
    assert table_problems(two, two.replace("7.273", "7.500"), every_row=False)  # +3 % on a copied row
    assert table_problems(base, base.replace("| b |", "| c |"))  # another header


def test_shaping_modes_merges_close_frequencies() -> None:
    table = [
        {"frequency_hz": 16.75, "damping_ratio": 0.10, "amplitude_m_s2": 2.2},
        {"frequency_hz": 16.96, "damping_ratio": 0.08, "amplitude_m_s2": 0.25},
        {"frequency_hz": 44.59, "damping_ratio": 0.10, "amplitude_m_s2": 3.0},
        {"frequency_hz": 44.61, "damping_ratio": 0.099, "amplitude_m_s2": 5.1},
        {"frequency_hz": 13.44, "damping_ratio": 0.114, "amplitude_m_s2": 0.96},
    ]
    assert shaping_modes(table) == [(13.44, 0.114), (16.75, 0.10), (44.61, 0.099)]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--only", "tg,nope"], "--only: unknown generator nope"),
        (["--modes", "13:2"], "--modes"),
        (["--jobs", "0"], "--jobs"),
    ],
)
def test_bad_input_exits_2(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["compare", *argv, "--out", str(tmp_path / "c")]) == 2
    assert message in capsys.readouterr().err


def test_missing_extra_exits_2_naming_it(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "toppra", None)  # import toppra now raises ImportError
    assert main(["compare", "--out", str(tmp_path / "c")]) == 2
    assert "etg-drake[compare]" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("statuses", "code"), [(["ok", "ok"], 0), (["ok", "not_reached"], 1), (["ok", "error"], 3)]
)
def test_the_compare_command_exit_status_follows_its_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, statuses: list[str], code: int
) -> None:
    """0 when every run did its task, 1 when one did not, 3 when one ended in error (a fault of the code)."""
    import etg_drake.compare.experiment as experiment

    def fake(scenario: object, out: Path, **kwargs: object) -> experiment.CompareResult:
        rows = [{"generator": g, "status": s} for g, s in zip(("tg", "etg"), statuses, strict=True)]
        return experiment.CompareResult(rows, {}, [], "ok" if set(statuses) == {"ok"} else "failed")

    monkeypatch.setattr(experiment, "run_compare", fake)
    monkeypatch.setattr("etg_drake.compare.rows.table", lambda rows: "")
    assert main(["compare", "--only", "tg,etg", "--modes", "13.44:0.1", "--out", str(tmp_path / "c")]) == code


def test_a_run_that_raises_gets_an_error_row_and_its_traceback(tmp_path: Path) -> None:
    """A closed-loop run that raises (here a duration the scenario refuses) is recorded, not lost:
    an ``error`` row, and the traceback in its folder, as for a worker that died."""
    from etg_drake import generators
    from etg_drake.compare.runs import RunTask, run_all
    from etg_drake.scenario import paper_scenario

    task = RunTask("tg", paper_scenario("tg"), None, -1.0, tmp_path / "tg", generators.spec("tg"))
    results = run_all([task], 1, lambda m: None)
    metrics = results["tg"]["metrics"]
    assert metrics["status"] == "error" and "traceback.txt" in metrics["status_detail"]
    assert "duration" in (tmp_path / "tg" / "traceback.txt").read_text()
