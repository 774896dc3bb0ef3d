"""Model mismatch: the simulated robot is not the controller's model (payload, masses, friction)."""

from __future__ import annotations

import numpy as np
import pytest

from etg_drake.metrics import compute_metrics
from etg_drake.params import ControllerParams, TrackingParams
from etg_drake.plant.params import PlantParams
from etg_drake.scenario import paper_scenario
from etg_drake.simulate import run

TRACKING = ControllerParams(tracking=TrackingParams(enabled=True))
CASES = {
    "payload +0.5 kg": PlantParams(tip_payload_mass=0.5),
    "masses x1.2": PlantParams(arm_mass_scale=1.2, platform_mass_scale=1.2),
    "masses x0.8": PlantParams(arm_mass_scale=0.8, platform_mass_scale=0.8),
    "friction x2": PlantParams(friction_scale=2.0),
}


@pytest.mark.parametrize("plant", list(CASES.values()), ids=list(CASES))
def test_etg_with_tracking_reaches_the_target_and_holds_the_wheel_limits(plant: PlantParams) -> None:
    sc = paper_scenario("etg", plant=plant, duration=10.0, controller=TRACKING)  # all reach by 8.5 s
    outcome = run(sc)
    assert outcome.status == "ok", outcome.detail
    m = compute_metrics(outcome.log, sc.robot, tolerance_m=sc.tolerance_m)
    assert m["reached"], m["final_position_error_m"]
    # what DM computes is what is sent (the logged τ is the held value the plant applied)
    assert m["tau_limit_excess"] == 0.0
    span = np.subtract(sc.controller.tau_max, sc.controller.tau_min)
    assert m["tau_margin_excess"] <= 0.01 * float(np.max(span))
    assert m["vcc_infeasible_steps"] == 0
    # the generator's reference reaches the target too, and the robot stayed near it
    assert m["reference_final_position_error_m"] < sc.tolerance_m
    # arm joints, rad: measured 0.024 (payload, q₄), 0.002–0.007 otherwise (elastic arm, tracking at 3 Hz)
    assert max(m["tracking_error_max"][2:]) < 0.05
    # the controller's model is nominal: the plant's own perturbed parameters never reach it
    assert outcome.built.rigid_model.total_mass() == pytest.approx(27.807, abs=1e-6)


def test_the_papers_loop_alone_does_not_hold_a_payload() -> None:
    """The paper's loop (no tracking) holds the arm only through Eq. (11), stiffness ~ M Λ_P: an arm
    heavier than the model sags until the loop diverges (docs/controller.md, Known limits); measured on
    the elastic arm: ``diverged`` at 0.45 s, the plant's state exploded (not a fault of a block)."""
    paper_loop = ControllerParams()  # tracking off (the experiment's default has it on)
    sc = paper_scenario("etg", plant=CASES["payload +0.5 kg"], duration=1.0, controller=paper_loop)
    outcome = run(sc)
    assert outcome.status == "diverged", (outcome.status, outcome.detail)
    assert outcome.detail.startswith(("plant state non-finite", "plant state beyond")), outcome.detail
    assert not outcome.traceback
    assert 0.3 < float(outcome.log["q_t"][-1]) < 0.6
