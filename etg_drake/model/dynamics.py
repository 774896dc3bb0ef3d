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


def controls(m: FloatArray, c: FloatArray, p: FloatArray, qddot: FloatArray) -> FloatArray:
    """τ of Eq. (15) for the accelerations q̈, with P = (NᵀB)⁻¹Nᵀ from :func:`control_projection`; (6,)."""
    return np.asarray(p @ (m @ qddot + c), dtype=np.float64)


def dynamic_parameters(
    m: FloatArray, c: FloatArray, p: FloatArray, e_inv_v1: FloatArray, e_inv_v2: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """(a, b) of Eq. (18) from M, c, P = (NᵀB)⁻¹Nᵀ and the generator directions E⁻¹v₁, E⁻¹v₂."""
    pm = p @ m
    return np.asarray(-(pm @ e_inv_v2), dtype=np.float64), np.asarray(p @ c - pm @ e_inv_v1, dtype=np.float64)
