"""``etg-drake compare`` on the paper's scenario: every generator runs to ok, and the README's figures.

One module-scoped compare run (without the jerk sweep, with the modes of docs/plant.md given, so
that the test does not identify them again: tests/test_modes.py does) is shared by the tests.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from etg_drake.cli import main
from etg_drake.compare.experiment import GENERATORS, OFFLINE, run_compare, shaping_modes
from etg_drake.scenario import paper_scenario

MODES = [(13.44, 0.114), (16.75, 0.101), (44.61, 0.099)]
"""`etg-drake modes examples/paper_scenario.yaml --generator tg` (docs/plant.md)."""
REQUIRED = (
    "generator", "status", "task_time_s", "planned_duration_s", "tau_limit_excess",
    "tip_accel_band_10_20hz", "residual_vibration", "tau_rate_peak",
)  # fmt: skip


@pytest.fixture(scope="module")
def compared(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    out = tmp_path_factory.mktemp("compare")
    names = [n for n in GENERATORS if n != "jerk_sweep"]
    result = run_compare(paper_scenario("etg"), out, only=names, modes=MODES, jobs=2, log=lambda m: None)
    return out, result, {r["generator"]: r for r in result.rows}


def test_every_generator_runs_to_ok(compared) -> None:  # type: ignore[no-untyped-def]
    out, result, rows = compared
    assert set(rows) == {"tg", "etg", *OFFLINE}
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
        assert rows[name]["model_margin_usage"] <= 1.01, name
        assert rows[name]["planned_duration_s"] > 0
    assert rows["tg"]["planned_duration_s"] is None


def test_the_readme_figures(compared) -> None:  # type: ignore[no-untyped-def]
    """The README's comparison (section "Comparison with other motion generators"), within bands."""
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
