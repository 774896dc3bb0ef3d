"""Controls from the constrained dynamics: τ of Eq. (15) and its affine form in u, Eq. (18).

    M(q) q̈ + c(q, q̇) + Aᵀ(q) λ = B τ                                  (Eq. 13)
    τ = (NᵀB)⁻¹ Nᵀ (M q̈ + c)                                             (Eq. 15)
    with q̈ = −E⁻¹v₁ − u E⁻¹v₂ (Eq. 17):   τ(u) = a u + b                  (Eq. 18)
    a = −(NᵀB)⁻¹ Nᵀ M E⁻¹v₂,    b = −(NᵀB)⁻¹ Nᵀ (M E⁻¹v₁ − c)

M and c come from the controller's rigid model
(:class:`etg_drake.plant.rigid_model.RigidModel`); N and B from
:mod:`etg_drake.model.constraints`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from etg_drake._jit import kernel

FloatArray = NDArray[np.float64]


def control_projection(n: FloatArray, b: FloatArray) -> FloatArray:
    """P = (NᵀB)⁻¹ Nᵀ, the (6, 9) map with τ = P (M q̈ + c) (Eq. 15).

    When NᵀB = I (as for the basis of :func:`~etg_drake.model.constraints.null_space_basis`,
    whose driven rows are the identity) P is Nᵀ exactly and no solve is needed.
    """
    ntb = n.T @ b
    if np.array_equal(ntb, np.eye(ntb.shape[0])):
        return np.ascontiguousarray(n.T)
    return np.asarray(np.linalg.solve(ntb, n.T), dtype=np.float64)


def projected_dynamics(m: FloatArray, c: FloatArray, p: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(P M, P c): Eq. (15) with the projection applied once, so τ = (P M) q̈ + P c; (6, 9) and (6,).

    DP and DM both need τ as a function of q̈ at the same (q, q̇); the rigid
    dynamics block forms these two products once per step.
    """
    return np.asarray(p @ m, dtype=np.float64), np.asarray(p @ c, dtype=np.float64)


def controls_into(pm: FloatArray, pc: FloatArray, qddot: FloatArray, tau: FloatArray) -> None:
    """τ = P M q̈ + P c of Eq. (15) into ``tau`` from (P M, P c) of :func:`projected_dynamics`
    (what DM runs): numpy's product, written in place."""
    np.matmul(pm, qddot, out=tau)
    tau += pc


def controls_projected(pm: FloatArray, pc: FloatArray, qddot: FloatArray) -> FloatArray:
    """:func:`controls_into` into a new array; (6,)."""
    tau = np.empty(pc.shape[0])
    controls_into(pm, pc, np.asarray(qddot, dtype=np.float64), tau)
    return tau


def dynamic_parameters_projected(
    pm: FloatArray, pc: FloatArray, e_inv_v1: FloatArray, e_inv_v2: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """(a, b) of Eq. (18) from (P M, P c): a = −P M E⁻¹v₂, b = P c − P M E⁻¹v₁."""
    ab = np.empty(2 * pc.shape[0])
    affine_controls_into(pm, pc, np.concatenate((e_inv_v1, e_inv_v2)), ab)
    return ab[: pc.shape[0]], ab[pc.shape[0] :]


@kernel
def affine_controls_into(pm: FloatArray, pc: FloatArray, directions: FloatArray, ab: FloatArray) -> None:
    """[a; b] of Eq. (18) into ``ab`` from P M, P c and ``directions`` = [E⁻¹v₁; E⁻¹v₂] (what DP runs)."""
    n_c, n_q = pm.shape
    for i in range(n_c):
        s1 = 0.0
        s2 = 0.0
        for j in range(n_q):
            s1 += pm[i, j] * directions[j]
            s2 += pm[i, j] * directions[n_q + j]
        ab[i] = -s2
        ab[n_c + i] = pc[i] - s1


def controls(m: FloatArray, c: FloatArray, p: FloatArray, qddot: FloatArray) -> FloatArray:
    """τ of Eq. (15) for the accelerations q̈, with P = (NᵀB)⁻¹Nᵀ from :func:`control_projection`; (6,)."""
    return controls_projected(*projected_dynamics(m, c, p), qddot)


def dynamic_parameters(
    m: FloatArray, c: FloatArray, p: FloatArray, e_inv_v1: FloatArray, e_inv_v2: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """(a, b) of Eq. (18) from M, c, P = (NᵀB)⁻¹Nᵀ and the generator directions E⁻¹v₁, E⁻¹v₂."""
    return dynamic_parameters_projected(*projected_dynamics(m, c, p), e_inv_v1, e_inv_v2)
