"""etg_timewarp on the paper's scenario (12 s): the README's figures, within bands.

On the welded plant with the paper's loop, as the README's table (``benchmarks/timewarp_paper.py``):
``etg_timewarp`` has no tracking loop yet, and the paper's loop cannot hold the elastic arm.
"""

from __future__ import annotations

from typing import Any

import pytest

from etg_drake.params import ControllerParams
from etg_drake.plant.params import PlantParams
from etg_drake.scenario import paper_scenario
from etg_drake.simulate import outcome_metrics, run

ETG_TASK_TIME_S = 7.679
"""The paper ETG's task time on the same plant (README, the `etg (paper)` row of the time-warp table)."""
ETG_RMS = (0.110, 0.044, 0.040)
ETG_BAND = (0.0027, 0.0020)


@pytest.fixture(scope="module")
def warp() -> dict[str, Any]:
    plant, controller = PlantParams(rigid_arm=True), ControllerParams()
    return outcome_metrics(
        run(paper_scenario("etg_timewarp", duration=12.0, plant=plant, controller=controller))
    )


def test_limits_held_and_every_step_feasible(warp: dict[str, Any]) -> None:
    assert warp["status"] == "ok"
    assert warp["tau_limit_excess"] == 0.0 and warp["tau_margin_excess"] <= 1e-9
    assert warp["vcc_infeasible_steps"] == 0


def test_the_tip_does_not_leave_the_ball_after_its_first_entry(warp: dict[str, Any]) -> None:
    assert warp["task_time_s"] == pytest.approx(warp["task_time_first_reach_s"], abs=1e-9)


def test_task_time_within_ten_percent_of_the_paper_etg(warp: dict[str, Any]) -> None:
    assert warp["task_time_s"] == pytest.approx(7.840, abs=0.1)  # README table
    assert warp["task_time_s"] <= 1.1 * ETG_TASK_TIME_S


def test_vibration_no_worse_than_the_paper_etg(warp: dict[str, Any]) -> None:
    """RMS X/Y/Z at or below the paper ETG's, the 10–20 Hz band within 5 % of it (README table:
    0.0027 / 0.0020 / 0.0000, the same as the ETG's)."""
    for ours, etg in zip(warp["tip_accel_rms"], ETG_RMS, strict=True):
        assert ours <= etg
    band = warp["tip_accel_band_10_20hz"]
    for ours, etg in zip(band[:2], ETG_BAND, strict=True):
        assert ours <= 1.05 * etg
    assert band[2] < 1e-4
