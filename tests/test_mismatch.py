"""Model mismatch: the simulated robot is not the controller's model (payload, masses, friction)."""

from __future__ import annotations

import numpy as np
import pytest

from etg_drake.metrics import compute_metrics
from etg_drake.plant.params import PlantParams
from etg_drake.scenario import paper_scenario
from etg_drake.simulate import run

# The paper's controller has no joint-level feedback: the arm is held only through the task and
# transversality rows of Eq. (11) (stiffness ~ M Λ_P, about 0.1 N·m/rad at q₄), so an arm whose
# gravity differs from the model's sags until the loop leaves its valid range.  Known, measured,
# and left open in issue 6 (an inner joint loop is needed); strict, so a fix shows up here.
ARM_GRAVITY_MISMATCH = pytest.mark.xfail(
    strict=True, reason="no joint-level feedback: arm gravity mismatch makes the arm sag and the loop diverge"
)
CASES = {
    "payload +0.5 kg": pytest.param(PlantParams(tip_payload_mass=0.5), marks=ARM_GRAVITY_MISMATCH),
    "masses x1.2": pytest.param(
        PlantParams(arm_mass_scale=1.2, platform_mass_scale=1.2), marks=ARM_GRAVITY_MISMATCH
    ),
    "masses x0.8": pytest.param(
        PlantParams(arm_mass_scale=0.8, platform_mass_scale=0.8), marks=ARM_GRAVITY_MISMATCH
    ),
    "friction x2": pytest.param(PlantParams(friction_scale=2.0)),
}


@pytest.mark.parametrize("plant", list(CASES.values()), ids=list(CASES))
def test_etg_reaches_the_target_and_holds_the_wheel_limits_under_mismatch(plant: PlantParams) -> None:
    sc = paper_scenario("etg", plant=plant, duration=12.0)  # friction x2 finishes at 9.5 s
    outcome = run(sc)
    assert outcome.status == "ok"
    m = compute_metrics(outcome.log, sc.robot, tolerance_m=sc.tolerance_m)
    assert m["reached"], m["final_position_error_m"]
    # what DM computes is what is sent: the wheel torques stay inside the limits
    assert m["tau_limit_excess"] == 0.0
    span = np.subtract(sc.controller.tau_max, sc.controller.tau_min)
    assert m["tau_margin_excess"] <= 0.01 * float(np.max(span))
    # the controller's model is nominal: the plant's own perturbed parameters never reach it
    assert outcome.built.rigid_model.total_mass() == pytest.approx(27.807, abs=1e-6)
