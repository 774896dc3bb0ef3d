"""The transversality condition (Eq. 9) and its exact derivatives.

    T(q) = H_{q,F}(q) − (𝒥_R⁻¹(q) 𝒥_F(q))ᵀ H_{q,R}(q),   𝒥 = [J; A]  (6 × 9)

With Z(q) = [−𝒥_R⁻¹𝒥_F; I] (rows ordered R then F) the null-space basis of 𝒥
whose F rows are the identity, T = Zᵀ H_q.  For the default split
R = {x_c, y_c, θ, q₁, q₂, q₃}, F = {φ₁, φ₂, q₄} the generated module gives T,
∂T/∂q and D²T[q̇, q̇] directly.  Any other split S is the same null space with
another normalisation: Z_S = Z C with C = (Z[F_S, :])⁻¹, so T_S = Cᵀ T and its
derivatives follow by the product rule (slower, exact).  At the zeros of T the
two agree, which is the invariance the tests check.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from etg_drake.coordinates import ARM, N_Q, PHI1, PHI2, Q1, Q2, Q3, Q4, THETA, X_C, Y_C
from etg_drake.errors import SingularConfigurationError
from etg_drake.model import _kernels
from etg_drake.model._generated import N_Z_ENTRIES
from etg_drake.model.constraints import pfaffian
from etg_drake.model.kinematics import end_effector_jacobian
from etg_drake.model.objective import objective_derivatives
from etg_drake.params import DEFAULT_R_COLUMNS, ControllerParams, RobotParams

FloatArray = NDArray[np.float64]

N_GENERATED = 39
"""Length of the generated ``tg_terms_into`` output (k, J's θ, q₁…q₄ columns, D²k, T, ∂T/∂q, D²T)."""

SINGULAR_COND = 1.0e12
"""𝒥_R with a larger condition number is treated as singular."""


class TransversalityTerms(NamedTuple):
    value: FloatArray
    """T(q), shape (3,)."""
    jacobian: FloatArray
    """∂T/∂q, shape (3, 9)."""
    second: FloatArray
    """D²T[q̇, q̇] = (d/dt ∂T/∂q) q̇, shape (3,)."""


def split_indices(controller: ControllerParams) -> tuple[list[int], list[int]]:
    """Indices of the R columns (in the order given) and of the F columns (ascending)."""
    from etg_drake.coordinates import index_of

    r = [index_of(n, "controller.r_columns") for n in controller.r_columns]
    f = [i for i in range(N_Q) if i not in r]
    return r, f


def is_default_split(controller: ControllerParams) -> bool:
    return sorted(controller.r_columns) == sorted(DEFAULT_R_COLUMNS)


def extended_constraint_jacobian(q: FloatArray, robot: RobotParams) -> FloatArray:
    """𝒥(q) = [J(q); A(q)], shape (6, 9)."""
    return np.vstack([end_effector_jacobian(q, robot), pfaffian(q, robot)])


def check_split(q: FloatArray, robot: RobotParams, controller: ControllerParams) -> float:
    """Condition number of 𝒥_R at q; raise :class:`SingularConfigurationError` if it is singular."""
    r, _ = split_indices(controller)
    jr = extended_constraint_jacobian(q, robot)[:, r]
    cond = float(np.linalg.cond(jr))
    if not np.isfinite(cond) or cond > SINGULAR_COND:
        raise SingularConfigurationError(
            f"𝒥_R with columns {controller.r_columns} is singular at q = {np.round(q, 4).tolist()} "
            f"(condition number {cond:.3g}); choose other controller.r_columns or another configuration"
        )
    return cond


def transversality_direct(q: FloatArray, robot: RobotParams, controller: ControllerParams) -> FloatArray:
    """Eq. (9) evaluated literally with numpy (𝒥_R⁻¹ 𝒥_F by a linear solve); for checks, not speed."""
    q = np.asarray(q, dtype=float)
    r, f = split_indices(controller)
    jac = extended_constraint_jacobian(q, robot)
    hq = np.zeros(N_Q)
    hq[ARM] = objective_derivatives(q[ARM], np.zeros(4), robot, controller.penalty_weights).gradient
    w = np.linalg.solve(jac[:, r], jac[:, f])
    return np.asarray(hq[f] - w.T @ hq[r])


def generated_constants(robot: RobotParams, weights: list[float]) -> tuple[float, ...]:
    """The constant array p of the generated ``tg_terms_into``, in its order (``TG_CONSTANTS``)."""
    return (
        robot.r, robot.d, robot.x_r, robot.y_r, robot.z_c + robot.z_r,
        robot.l1, robot.l2, robot.l3, robot.l4, *weights,
        *robot.q_arm_lower, *robot.q_arm_upper,
    )  # fmt: skip


def _call_generated(q: FloatArray, qdot: FloatArray, robot: RobotParams, weights: list[float]) -> FloatArray:
    """The generated terms (39: k, J's θ, q₁…q₄ columns, D²k[q̇,q̇], T, ∂T/∂q₁…q₄, D²T[q̇,q̇]) at (q, q̇)."""
    out = np.empty(N_GENERATED)
    x = np.concatenate([np.asarray(q, dtype=float), np.asarray(qdot, dtype=float)])
    try:
        _kernels.tg_terms_into(x, np.array(generated_constants(robot, weights)), out)
    except ZeroDivisionError:
        raise default_split_singular(x[:N_Q]) from None
    return out


def default_split_singular(ql: list[float] | FloatArray) -> SingularConfigurationError:
    """The error for a division by zero in the generated terms at q = ``ql`` (default split)."""
    return SingularConfigurationError(
        f"the default 𝒥_R is singular at q = {np.round(ql, 4).tolist()} "
        "(arm reach ρ = 0 or q₃-elbow stretched: l₃ sin q₃ + l₄ sin(q₃+q₄) = 0)"
    )


def _default_terms(out: FloatArray) -> TransversalityTerms:
    t = np.array(out[21:24])
    dt = np.zeros((3, N_Q))
    dt[:, Q1 : Q4 + 1] = np.array(out[24:36]).reshape(3, 4)
    return TransversalityTerms(t, dt, np.array(out[36:39]))


def default_null_space(
    q: FloatArray, qdot: FloatArray, robot: RobotParams
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Z (9, 3) of the default split, ∂Z/∂q (9, 3, 9) and D²Z[q̇, q̇] (9, 3)."""
    q = np.asarray(q, dtype=float)
    qdot = np.asarray(qdot, dtype=float)
    a1, a2, a3, a4 = q[ARM].tolist()
    v1, v2, v3, v4 = qdot[ARM].tolist()
    out = _kernels.null_space_terms(
        a1, a2, a3, a4, v1, v2, v3, v4, robot.r, robot.d, robot.x_r, robot.y_r,
        robot.l1, robot.l2, robot.l3, robot.l4,
    )  # fmt: skip
    n = N_Z_ENTRIES
    zval, zgrad, zdd = out[:n], np.array(out[n : 5 * n]).reshape(n, 4), out[5 * n :]
    z = np.zeros((N_Q, 3))
    dz = np.zeros((N_Q, 3, N_Q))
    d2z = np.zeros((N_Q, 3))
    ds, dth = 0.5 * robot.r, 0.5 * robot.r / robot.d
    c, s = np.cos(q[THETA]), np.sin(q[THETA])
    thd = qdot[THETA]
    for col in (0, 1):
        z[X_C, col], z[Y_C, col] = ds * c, ds * s
        dz[X_C, col, THETA], dz[Y_C, col, THETA] = -ds * s, ds * c
        d2z[X_C, col], d2z[Y_C, col] = -ds * c * thd**2, -ds * s * thd**2
    z[THETA, 0], z[THETA, 1] = dth, -dth
    z[PHI1, 0] = z[PHI2, 1] = z[Q4, 2] = 1.0
    # The generated arm entries come in the (forward, turning, q₄) basis of the
    # wheel columns: Z_φ₁ = (Z₊ + Z₋)/2, Z_φ₂ = (Z₊ − Z₋)/2.
    cells = [(Q1, 0), (Q2, 0), (Q3, 0), (Q1, 1), (Q2, 1), (Q3, 1), (Q2, 2), (Q3, 2)]
    zb, dzb, d2zb = np.zeros((N_Q, 3)), np.zeros((N_Q, 3, N_Q)), np.zeros((N_Q, 3))
    for i, (row, col) in enumerate(cells):
        zb[row, col] = zval[i]
        dzb[row, col, Q1 : Q4 + 1] = zgrad[i]
        d2zb[row, col] = zdd[i]
    for full, basis in ((z, zb), (dz, dzb), (d2z, d2zb)):
        full[Q1 : Q3 + 1, 0] = 0.5 * (basis[Q1 : Q3 + 1, 0] + basis[Q1 : Q3 + 1, 1])
        full[Q1 : Q3 + 1, 1] = 0.5 * (basis[Q1 : Q3 + 1, 0] - basis[Q1 : Q3 + 1, 1])
        full[Q1 : Q3 + 1, 2] = basis[Q1 : Q3 + 1, 2]
    return z, dz, d2z


def _resplit(
    base: TransversalityTerms, q: FloatArray, qdot: FloatArray, robot: RobotParams, free: list[int]
) -> TransversalityTerms:
    """Terms of another split from the default ones: T_S = Cᵀ T with C = (Z[F_S, :])⁻¹."""
    z, dz, d2z = default_null_space(q, qdot, robot)
    m = z[free, :]
    if np.linalg.cond(m) > SINGULAR_COND:
        raise SingularConfigurationError(
            f"𝒥_R is singular at q = {np.round(q, 4).tolist()} for the free columns {free}"
        )
    c = np.linalg.inv(m)
    dm = dz[free, :, :]  # (3, 3, 9)
    mdot = dm @ qdot
    mdd = d2z[free, :]
    dc = -np.einsum("ij,jkl,km->iml", c, dm, c)  # ∂C/∂q_l, (3, 3, 9)
    cdot = -c @ mdot @ c
    cdd = -c @ mdd @ c + 2.0 * c @ mdot @ c @ mdot @ c
    t0, dt0, dd0 = base
    value = c.T @ t0
    jac = c.T @ dt0 + np.einsum("jil,j->il", dc, t0)
    second = c.T @ dd0 + 2.0 * cdot.T @ (dt0 @ qdot) + cdd.T @ t0
    return TransversalityTerms(value, jac, second)


def terms_for_split(
    out: FloatArray, q: FloatArray, qdot: FloatArray, robot: RobotParams, controller: ControllerParams
) -> TransversalityTerms:
    """The transversality terms of the chosen split from the generated (default-split) outputs."""
    base = _default_terms(out)
    if is_default_split(controller):
        return base
    return _resplit(base, q, qdot, robot, split_indices(controller)[1])


def transversality_terms(
    q: FloatArray, qdot: FloatArray, robot: RobotParams, controller: ControllerParams
) -> TransversalityTerms:
    """T(q) (Eq. 9), ∂T/∂q and D²T[q̇, q̇] for the split chosen in ``controller.r_columns``."""
    q = np.asarray(q, dtype=float)
    qdot = np.asarray(qdot, dtype=float)
    out = _call_generated(q, qdot, robot, controller.penalty_weights)
    return terms_for_split(out, q, qdot, robot, controller)


def transversality(q: FloatArray, robot: RobotParams, controller: ControllerParams) -> FloatArray:
    """T(q) of Eq. (9) for the chosen split, shape (3,)."""
    return transversality_terms(q, np.zeros(N_Q), robot, controller).value
