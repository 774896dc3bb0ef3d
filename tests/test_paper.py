"""`etg-drake paper`: its files, the figures and a replay that a browser renders (on the shared full run,
tests/conftest.py::paper_run), and a run too short to reach the target, which says so."""

from __future__ import annotations

import json
from pathlib import Path

import browser
import numpy as np
import pytest

from etg_drake.paper import RUNS, PaperResult, run_paper, summary_table
from etg_drake.scenario import paper_scenario

ORANGE = (0.95, 0.55, 0.1)  # the arm links' colour in models/youbot.sdf


@pytest.fixture(scope="module")
def result(paper_run: PaperResult) -> PaperResult:
    return paper_run


def test_writes_every_output(result: PaperResult) -> None:
    out = result.files[0].parents[1]
    for name in RUNS:
        m = json.loads((out / name / "metrics.json").read_text())
        assert m["generator"] == name.split("_")[0] and m["sim_time_s"] == pytest.approx(12.0)
        assert np.load(out / name / "log.npz")["tau"].shape[1] == 6
    for fig in (
        "fig5_wheel_controls",
        "fig6_paths",
        "fig7_virtual_control",
        "fig8_tip_acceleration",
        "fig9_spectra",
    ):
        assert (out / f"{fig}.png").stat().st_size > 10_000
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["wheel_tau_peak"]["tg_over_limit"] > 5
    assert (out / "summary.md").read_text().startswith(summary_table(summary))


def test_a_run_that_does_not_reach_the_target_says_so(tmp_path: Path) -> None:
    scenarios = {g: paper_scenario(g, duration=0.3) for g in ("tg", "etg")}
    result = run_paper(tmp_path, scenarios=scenarios, show_progress=False, figures=False, replay=False)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert result.status == summary["status"] == "failed"  # 0.3 s is too short: said, not hidden
    assert summary["task_time_s"]["etg"] is None and "plants" not in summary
    assert "| task time, s (stays below 3.7 mm) | — | — |" in (tmp_path / "summary.md").read_text()


def test_replay_html_renders_both_robots_offline(result: PaperResult, tmp_path: Path) -> None:
    if browser.chromium_path() is None:
        import os

        if os.environ.get("CI"):
            pytest.fail("chromium is missing under CI")
        pytest.skip("chromium not installed (apt-get install -y chromium)")
    html = result.files[0].parents[1] / "replay.html"
    text = html.read_text()
    assert "http://" not in text.split("<script")[0]  # self-contained: nothing fetched before the scripts
    total = 640 * 400

    def two_arms_drawn(png: Path) -> bool:
        return browser.count_hue_pixels(png, ORANGE) / total > 0.001

    png = browser.screenshot(
        html, tmp_path / "replay.png", width=640, height=400, timeout_s=45, ready=two_arms_drawn, retries=1
    )
    arm = browser.count_hue_pixels(png, ORANGE)
    # two orange arms in view; an empty Meshcat scene has ~0.02% of such pixels (tests/test_browser.py)
    assert arm / total > 0.001, arm
