"""The whole diagram against the pure model, and the ETG on the paper's scenario (Section 5.2)."""

from __future__ import annotations

import numpy as np
import pytest

from etg_drake.analysis import task_time
from etg_drake.model import end_effector_position
from etg_drake.model.ideal import simulate_ideal
from etg_drake.model.virtual_control import safety_margins
from etg_drake.plant.params import PlantParams
from etg_drake.scenario import paper_scenario
from etg_drake.simulate import RunOutcome, run


def tip_distance(outcome: RunOutcome) -> tuple[np.ndarray, np.ndarray]:
    sc = outcome.built.scenario
    tip = np.array([end_effector_position(q, sc.robot) for q in outcome.log["q"]])
    return tip, np.linalg.norm(tip - sc.target_array, axis=1)


@pytest.fixture(scope="module")
def tg_rigid() -> RunOutcome:
    return run(paper_scenario("tg", plant=PlantParams(rigid_arm=True), duration=9.0))


@pytest.fixture(scope="module")
def etg_paper() -> RunOutcome:
    return run(paper_scenario("etg", duration=10.0))


def test_tg_on_rigid_plant_follows_the_ideal_model(tg_rigid: RunOutcome) -> None:
    sc = tg_rigid.built.scenario
    assert tg_rigid.status == "ok"
    ideal = simulate_ideal(
        sc.q0_array, sc.target_array, sc.robot, sc.controller, 9.0, dt=1e-3, record_every=1
    )
    tip, dist = tip_distance(tg_rigid)
    n = min(len(tip), len(ideal.t))
    np.testing.assert_allclose(tg_rigid.log["q_t"][:n], ideal.t[:n], atol=1e-9)
    assert np.max(np.linalg.norm(tip[:n] - ideal.tip[:n], axis=1)) < 0.01
    t_plant = task_time(tg_rigid.log["q_t"], dist)
    t_ideal = task_time(ideal.t, np.linalg.norm(ideal.tip - sc.target_array, axis=1))
    assert t_plant == pytest.approx(t_ideal, rel=0.02)


def test_tg_initial_wheel_torques_exceed_the_limits_several_times(tg_rigid: RunOutcome) -> None:
    tau0 = np.abs(tg_rigid.log["tau"][0, :2])
    assert np.max(tau0) > 5 * 0.2


def test_etg_holds_the_wheel_torques_inside_the_margins(etg_paper: RunOutcome) -> None:
    sc = etg_paper.built.scenario
    ctrl = sc.controller
    lo, hi = safety_margins(np.array(ctrl.tau_min), np.array(ctrl.tau_max), ctrl.eps_tau)
    tau = etg_paper.log["tau"][:, :2]  # what was sent to the plant
    span = np.array(ctrl.tau_max) - np.array(ctrl.tau_min)
    excess = np.max(np.maximum(tau - hi, lo - tau) / span)
    assert excess <= 0.01
    assert etg_paper.vcc_infeasible_steps == 0


def test_etg_completes_the_task_and_u_starts_small_and_reaches_one(etg_paper: RunOutcome) -> None:
    assert etg_paper.status == "ok"
    _, dist = tip_distance(etg_paper)
    t = task_time(etg_paper.log["q_t"], dist)
    assert np.isfinite(t) and t < 8.5
    u = etg_paper.log["u"][:, 0]
    assert u[0] < 0.2
    assert u[-1] == pytest.approx(1.0, abs=1e-9)
