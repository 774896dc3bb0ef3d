"""The performance index H = H_μ + Σ κⁱ(Cⁱ) (Eqs. 7, 8) and the joint-limit distances Cⁱ (Eq. 6).

* H_μ(q_a) = −√det(J_a J_aᵀ) (Eq. 7).  For this arm det(J_a J_aᵀ) = ρ² det(P Pᵀ),
  with ρ the arm's horizontal reach and P the Jacobian of its planar part, so
  H_μ = −ρ √det(P Pᵀ); it does not depend on q₁ (paper-notes 14).
* κ (Eq. 8, not specified in the paper): the inverse barrier κ(C) = w / C on
  each side of each arm joint's range, C = q − q_lo and C = q_hi − q; w is
  ``ControllerParams.penalty_weights`` (zeros switch the penalties off).

The exact derivatives come from the generated module (tools/generate_model.py).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from etg_drake.coordinates import ARM
from etg_drake.model import _kernels
from etg_drake.params import RobotParams

FloatArray = NDArray[np.float64]


class ObjectiveDerivatives(NamedTuple):
    """H and its derivatives on the arm joints q₁…q₄."""

    value: float
    gradient: FloatArray
    """∂H/∂q_a, shape (4,)."""
    hessian: FloatArray
    """∂²H/∂q_a², shape (4, 4)."""
    third: FloatArray
    """Σ_jk ∂³H/∂q_i∂q_j∂q_k v_j v_k, shape (4,)."""


def joint_limit_distances(q: FloatArray, robot: RobotParams) -> FloatArray:
    """Cⁱ(q) of Eq. (6) for the L = 8 arm limits: [q − q_lo (4), q_hi − q (4)]; feasible iff all ≥ 0."""
    qa = np.asarray(q, dtype=float)[ARM]
    return np.concatenate([qa - np.asarray(robot.q_arm_lower), np.asarray(robot.q_arm_upper) - qa])


def objective_derivatives(
    qa: FloatArray, va: FloatArray, robot: RobotParams, penalty_weights: list[float]
) -> ObjectiveDerivatives:
    """H(q_a) (Eq. 8) with its gradient, Hessian and third derivative contracted twice with ``va``."""
    a1, a2, a3, a4 = np.asarray(qa, dtype=float).tolist()
    v1, v2, v3, v4 = np.asarray(va, dtype=float).tolist()
    w1, w2, w3, w4 = penalty_weights
    lo1, lo2, lo3, lo4 = robot.q_arm_lower
    hi1, hi2, hi3, hi4 = robot.q_arm_upper
    out = _kernels.objective_terms(
        a1, a2, a3, a4, v1, v2, v3, v4, robot.l1, robot.l2, robot.l3, robot.l4, w1, w2, w3, w4,
        lo1, lo2, lo3, lo4, hi1, hi2, hi3, hi4,
    )  # fmt: skip
    hess = np.zeros((4, 4))
    it = 5
    for i in range(4):
        for j in range(i, 4):
            hess[i, j] = hess[j, i] = out[it]
            it += 1
    return ObjectiveDerivatives(float(out[0]), np.array(out[1:5]), hess, np.array(out[15:19]))


def objective(qa: FloatArray, robot: RobotParams, penalty_weights: list[float]) -> float:
    """H(q_a) of Eq. (8)."""
    return objective_derivatives(qa, np.zeros(4), robot, penalty_weights).value
