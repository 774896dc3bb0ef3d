"""DP of Fig. 2: τ of Eq. (15) on the scaled trajectory of Eq. (17) is affine in u (Eq. 18).

    with q̈ = −E⁻¹v₁ − u E⁻¹v₂ (Eq. 17):   τ(u) = a u + b                  (Eq. 18)
    a = −(NᵀB)⁻¹ Nᵀ M E⁻¹v₂,    b = −(NᵀB)⁻¹ Nᵀ (M E⁻¹v₁ − c)

from (P M, P c) of :func:`etg_drake.model.dynamic_model.projected_dynamics`, P = (NᵀB)⁻¹Nᵀ.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from etg_drake._jit import kernel
from etg_drake.model.dynamic_model import projected_dynamics

FloatArray = NDArray[np.float64]


def dynamic_parameters_projected(
    pm: FloatArray, pc: FloatArray, e_inv_v1: FloatArray, e_inv_v2: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """(a, b) of Eq. (18) from (P M, P c): a = −P M E⁻¹v₂, b = P c − P M E⁻¹v₁."""
    ab = np.empty(2 * pc.shape[0])
    affine_controls_into(pm, pc, np.concatenate((e_inv_v1, e_inv_v2)), ab)
    return ab[: pc.shape[0]], ab[pc.shape[0] :]


@kernel
def affine_controls_into(pm: FloatArray, pc: FloatArray, directions: FloatArray, ab: FloatArray) -> None:
    """[a; b] of Eq. (18) into ``ab`` from P M, P c and ``directions`` = [E⁻¹v₁; E⁻¹v₂] (what DP runs).

    With v₂ in K parts, ``directions`` = [E⁻¹v₁; E⁻¹v₂₁; …; E⁻¹v₂ₖ] and τ = Σ_k u_k a_k + b: ``ab`` =
    [a₁; …; a_K; b], a_k = −P M E⁻¹v₂ₖ (K = 1 is Eq. 18; the time warp's (TW-18) is K = 3).
    Compiled by numba (:mod:`etg_drake._jit`).
    """
    n_c, n_q = pm.shape
    n_parts = directions.shape[0] // n_q - 1
    for i in range(n_c):
        s1 = 0.0
        for j in range(n_q):
            s1 += pm[i, j] * directions[j]
        ab[n_parts * n_c + i] = pc[i] - s1
        for k in range(1, n_parts + 1):
            s2 = 0.0
            for j in range(n_q):
                s2 += pm[i, j] * directions[k * n_q + j]
            ab[(k - 1) * n_c + i] = -s2


def dynamic_parameters(
    m: FloatArray, c: FloatArray, p: FloatArray, e_inv_v1: FloatArray, e_inv_v2: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """(a, b) of Eq. (18) from M, c, P = (NᵀB)⁻¹Nᵀ and the generator directions E⁻¹v₁, E⁻¹v₂."""
    return dynamic_parameters_projected(*projected_dynamics(m, c, p), e_inv_v1, e_inv_v2)
