"""Kinematics of the mobile manipulator: k(q) (Eq. 24), J(q), k_a, J_a, manipulability (Eq. 7).

Eq. (24) in compact form: with the arm heading ψ = θ − q₁ (note the sign,
paper-notes 7) and the arm's horizontal reach and height in its own plane

    ρ(q) = l₁ + l₂ cos q₂ + l₃ cos(q₂+q₃) + l₄ cos(q₂+q₃+q₄),
    ζ(q) = −(l₂ sin q₂ + l₃ sin(q₂+q₃) + l₄ sin(q₂+q₃+q₄)),

the tip is k = [x_c + x_r cθ − y_r sθ + ρ cos ψ,
                y_c + x_r sθ + y_r cθ + ρ sin ψ,
                z_c + z_r + ζ]
(the products c⁺_j, s⁺_j of Eq. 24 are 2 cos ψ cos Σ and 2 sin ψ cos Σ).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from etg_drake.coordinates import N_Q, Q1, Q2, Q3, Q4, THETA, X_C, Y_C
from etg_drake.params import RobotParams

FloatArray = NDArray[np.float64]


def _arm_plane(qa: FloatArray, robot: RobotParams) -> tuple[float, float, FloatArray]:
    """ρ, ζ and the (2, 3) Jacobian P = ∂(ρ, ζ)/∂(q₂, q₃, q₄) of the arm's vertical plane."""
    l1, l2, l3, l4 = robot.lengths
    a2 = qa[1]
    a3 = a2 + qa[2]
    a4 = a3 + qa[3]
    c2, c3, c4 = math.cos(a2), math.cos(a3), math.cos(a4)
    s2, s3, s4 = math.sin(a2), math.sin(a3), math.sin(a4)
    rho = l1 + l2 * c2 + l3 * c3 + l4 * c4
    zeta = -(l2 * s2 + l3 * s3 + l4 * s4)
    s_tail = np.array([l2 * s2 + l3 * s3 + l4 * s4, l3 * s3 + l4 * s4, l4 * s4])
    c_tail = np.array([l2 * c2 + l3 * c3 + l4 * c4, l3 * c3 + l4 * c4, l4 * c4])
    return rho, zeta, np.vstack([-s_tail, -c_tail])


def end_effector_position(q: FloatArray, robot: RobotParams) -> FloatArray:
    """k(q) of Eq. (24): the arm tip in the world frame, shape (3,)."""
    q = np.asarray(q, dtype=float)
    th = q[THETA]
    psi = th - q[Q1]
    rho, zeta, _ = _arm_plane(q[Q1 : Q4 + 1], robot)
    ct, st = math.cos(th), math.sin(th)
    return np.array(
        [
            q[X_C] + robot.x_r * ct - robot.y_r * st + rho * math.cos(psi),
            q[Y_C] + robot.x_r * st + robot.y_r * ct + rho * math.sin(psi),
            robot.z_c + robot.z_r + zeta,
        ]
    )


def end_effector_jacobian(q: FloatArray, robot: RobotParams) -> FloatArray:
    """J(q) = ∂k/∂q, shape (3, 9).  The wheel columns are zero."""
    q = np.asarray(q, dtype=float)
    th = q[THETA]
    psi = th - q[Q1]
    rho, _, p = _arm_plane(q[Q1 : Q4 + 1], robot)
    ct, st = math.cos(th), math.sin(th)
    cp, sp = math.cos(psi), math.sin(psi)
    jac = np.zeros((3, N_Q))
    jac[0, X_C] = 1.0
    jac[1, Y_C] = 1.0
    jac[0, THETA] = -robot.x_r * st - robot.y_r * ct - rho * sp
    jac[1, THETA] = robot.x_r * ct - robot.y_r * st + rho * cp
    jac[0, Q1] = rho * sp
    jac[1, Q1] = -rho * cp
    for j, col in enumerate((Q2, Q3, Q4)):
        jac[0, col] = p[0, j] * cp
        jac[1, col] = p[0, j] * sp
        jac[2, col] = p[1, j]
    return jac


def arm_position(qa: FloatArray, robot: RobotParams) -> FloatArray:
    """k_a(q_a): the tip in the arm-base frame (platform heading along x), shape (3,)."""
    qa = np.asarray(qa, dtype=float)
    rho, zeta, _ = _arm_plane(qa, robot)
    return np.array([rho * math.cos(-qa[0]), rho * math.sin(-qa[0]), zeta])


def arm_jacobian(qa: FloatArray, robot: RobotParams) -> FloatArray:
    """J_a(q_a) = ∂k_a/∂q_a, shape (3, 4)."""
    qa = np.asarray(qa, dtype=float)
    q = np.zeros(N_Q)
    q[Q1 : Q4 + 1] = qa
    return end_effector_jacobian(q, robot)[:, Q1 : Q4 + 1]


def manipulability(qa: FloatArray, robot: RobotParams) -> float:
    """Yoshikawa's measure √det(J_a J_aᵀ) (Eq. 7 is its negative, H_μ)."""
    ja = arm_jacobian(qa, robot)
    return math.sqrt(max(float(np.linalg.det(ja @ ja.T)), 0.0))
