"""The ideal-model experiment of Section 5.2 as a report: the numbers the example and the CLI print."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from etg_drake.metrics import DEFAULT_TOLERANCE_M, task_time
from etg_drake.model.ideal import simulate_ideal
from etg_drake.params import ControllerParams, RobotParams

PAPER_Q0 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -math.pi / 8, math.pi / 8, 0.0)
"""q₀ of Section 5.2."""
PAPER_TARGET = (2.0, 1.0, 0.3)
"""p_f of Section 5.2."""


@dataclass
class IdealReport:
    tip_initial: list[float]
    task_time_s: float
    tolerance_m: float
    final_position_error_m: float
    nonholonomic_residual_max: float
    manipulability_initial: float
    manipulability_final: float
    cond_e_max: float
    duration_s: float

    def lines(self) -> list[str]:
        k0 = ", ".join(f"{x:.4f}" for x in self.tip_initial)
        m0, m1 = self.manipulability_initial, self.manipulability_final
        return [
            f"k(q0)                      = [{k0}] m",
            f"task time (tol {self.tolerance_m * 1e3:.1f} mm)     = {self.task_time_s:.3f} s",
            f"final error at t = {self.duration_s:g} s    = {self.final_position_error_m:.3e} m",
            f"max |A(q) qdot|            = {self.nonholonomic_residual_max:.3e}",
            f"manipulability start / end = {m0:.5f} / {m1:.5f}",
            f"max cond(E)                = {self.cond_e_max:.3e}",
        ]


def run_ideal_report(
    robot: RobotParams | None = None,
    controller: ControllerParams | None = None,
    q0: tuple[float, ...] = PAPER_Q0,
    target: tuple[float, float, float] = PAPER_TARGET,
    duration: float = 12.0,
    dt: float = 1.0e-3,
    tolerance: float = DEFAULT_TOLERANCE_M,
) -> IdealReport:
    """Integrate Eq. (12) on the ideal model and summarise the run."""
    robot = robot or RobotParams()
    controller = controller or ControllerParams()
    p = np.asarray(target, dtype=float)
    run = simulate_ideal(
        np.asarray(q0), p, robot, controller, duration, dt=dt, record_every=10, with_condition=True
    )
    dist = np.linalg.norm(run.tip - p, axis=1)
    return IdealReport(
        tip_initial=run.tip[0].tolist(),
        task_time_s=task_time(run.t, dist, tolerance),
        tolerance_m=tolerance,
        final_position_error_m=float(dist[-1]),
        nonholonomic_residual_max=float(run.nonholonomic_residual.max()),
        manipulability_initial=float(run.manipulability[0]),
        manipulability_final=float(run.manipulability[-1]),
        cond_e_max=float(run.cond_e.max()),
        duration_s=duration,
    )
