"""etg_timewarp on the paper's loop (StateFeedback: the generator on the robot's own state): braking
from a state whose velocity terms alone break the limits.  The same on the tracking loop:
tests/test_timewarp_tracking.py."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from etg_drake.generators.etg_timewarp import EtgTimewarpConfig
from etg_drake.params import ControllerParams
from etg_drake.scenario import paper_scenario
from etg_drake.simulate import RunOutcome, outcome_metrics, run
from etg_drake.systems._ports import as_drake

V, W = 0.3, 0.7
"""Platform speed (m/s) and turning rate (rad/s) at the start: b ≈ 0.22, 0.21 N·m on the wheels
(margin 0.18)."""


def moving_start(built: Any, sim: Any) -> None:
    """Set the settled robot in motion: forward V, turning W, wheels rolling (A q̇ = 0)."""
    yb, robot = built.youbot, built.scenario.robot
    pctx = yb.plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    x = np.asarray(yb.plant.GetPositionsAndVelocities(pctx), dtype=float)
    q, _ = yb.to_paper(x)
    th = q[2]
    qdot = np.zeros(9)
    qdot[:5] = [V * np.cos(th), V * np.sin(th), W, (V + robot.d * W) / robot.r, (V - robot.d * W) / robot.r]
    yb.plant.SetPositionsAndVelocities(pctx, as_drake(yb.state_map.from_paper(q, qdot, x_base=x)))


def moving_run(generator: str, **time_warp: Any) -> tuple[RunOutcome, dict[str, Any]]:
    config = EtgTimewarpConfig(**time_warp) if generator == "etg_timewarp" else generator
    sc = paper_scenario(config, duration=0.6, controller=ControllerParams())
    outcome = run(sc, before_start=moving_start)
    return outcome, outcome_metrics(outcome)  # what `etg-drake simulate` writes, with its status


@pytest.fixture(scope="module")
def warp() -> tuple[RunOutcome, dict[str, Any]]:
    return moving_run("etg_timewarp")


def test_the_start_state_breaks_the_limits_through_its_velocity_terms_alone(
    warp: tuple[RunOutcome, dict[str, Any]],
) -> None:
    outcome, _ = warp
    vcc = outcome.built.blocks.generator.warp_control
    warp_log = outcome.log["warp"]
    # in the first steps the robot brakes (β < 0): no σ ∈ [0, σ_max] alone keeps the wheels inside
    assert np.min(warp_log[:50, 1]) < 0.0
    assert vcc is not None


def test_time_warp_brakes_with_no_excess(warp: tuple[RunOutcome, dict[str, Any]]) -> None:
    outcome, m = warp
    # 0.6 s: the task is not done (the metrics say not_reached), the loop is sound (no fault ended it)
    assert m["status"] == outcome.status == "not_reached", outcome.detail
    assert m["tau_limit_excess"] == 0.0
    assert m["tau_margin_excess"] <= 1e-9
    assert m["vcc_infeasible_steps"] == 0


@pytest.mark.parametrize(("generator", "time_warp"), [("etg", {}), ("etg_timewarp", {"brake_rate_max": 0.0})])
def test_without_braking_the_same_start_breaks_the_limits(generator: str, time_warp: dict[str, Any]) -> None:
    """Ablation: the paper's ETG, and the time warp with braking switched off, exceed the limits."""
    _, m = moving_run(generator, **time_warp)
    assert m["tau_limit_excess"] > 0.0
    assert m["vcc_infeasible_steps"] > 0


def test_command_line_selects_etg_timewarp(tmp_path: Any, capsys: Any) -> None:
    import json

    from etg_drake.cli import main

    scenario = tmp_path / "s.yaml"
    scenario.write_text("duration: 0.2\n")  # the experiment's controller: the tracking loop
    assert main(["simulate", str(scenario), "--generator", "etg_timewarp", "--out", str(tmp_path / "o")]) == 1
    metrics = json.loads((tmp_path / "o" / "metrics.json").read_text())
    assert metrics["generator"] == "etg_timewarp" and metrics["status"] == "not_reached"
    assert metrics["tau_limit_excess"] == 0.0
    bad = tmp_path / "bad.yaml"
    bad.write_text("generator: !EtgTimewarpConfig {damping: none}\n")
    assert main(["simulate", str(bad)]) == 2
    assert "generator.damping" in capsys.readouterr().err
