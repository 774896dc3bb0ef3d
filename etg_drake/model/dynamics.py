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


def controls(m: FloatArray, c: FloatArray, n: FloatArray, b: FloatArray, qddot: FloatArray) -> FloatArray:
    """τ of Eq. (15) for the accelerations q̈, shape (6,)."""
    return np.asarray(np.linalg.solve(n.T @ b, n.T @ (m @ qddot + c)), dtype=np.float64)


def dynamic_parameters(
    m: FloatArray, c: FloatArray, n: FloatArray, b: FloatArray, e_inv_v1: FloatArray, e_inv_v2: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """(a, b) of Eq. (18) from M, c, N, B and the generator directions E⁻¹v₁, E⁻¹v₂."""
    nt_m = n.T @ m
    rhs = np.column_stack([nt_m @ e_inv_v2, nt_m @ e_inv_v1 - n.T @ c])
    ab = -np.linalg.solve(n.T @ b, rhs)
    return np.asarray(ab[:, 0], dtype=np.float64), np.asarray(ab[:, 1], dtype=np.float64)
