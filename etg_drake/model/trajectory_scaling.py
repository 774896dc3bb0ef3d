"""TS of Fig. 2: the scaled trajectory of Eq. (17), q̈ = −E⁻¹(v₁ + u v₂) (Eq. 12 for u = 1).

TG hands the two directions E⁻¹v₁ and E⁻¹v₂ (:mod:`etg_drake.model.trajectory_generator`), so
q̈ is affine in u (what DP's Eq. 18 builds on).  The time-warped generator (``etg_timewarp``,
:mod:`etg_drake.model.time_warp`) scales the parts of v₂ separately — v₂ = v_V + v_P + v_II with
the scales σ, σ², 1 — which is the same sum with more terms: :func:`scaled_parts_into` is the one
implementation of both.  The block's system is :class:`etg_drake.systems.TrajectoryScaling`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from etg_drake._jit import kernel

FloatArray = NDArray[np.float64]


@kernel
def scaled_parts_into(directions: FloatArray, scales: tuple[float, ...], out: FloatArray) -> None:
    """q̈ = −(E⁻¹v₁ + Σ_k u_k E⁻¹v₂ₖ) into ``out`` (n) from ``directions`` = [E⁻¹v₁; E⁻¹v₂₁; …; E⁻¹v₂ₖ]
    ((K + 1) n) and ``scales`` = (u₁, …, u_K): Eq. (17) with v₂ = Σ_k v₂ₖ, each part with its own
    scale (K = 1 is Eq. 17 itself).  The terms are summed in that order.  Compiled by numba."""
    n = out.shape[0]
    for i in range(n):
        acc = directions[i]
        for k in range(len(scales)):
            acc += scales[k] * directions[(k + 1) * n + i]
        out[i] = -acc


@kernel
def scaled_acceleration_into(directions: FloatArray, u: float, out: FloatArray) -> None:
    """q̈ = −(E⁻¹v₁ + u E⁻¹v₂), the scaled trajectory of Eq. (17), into ``out`` from ``directions`` =
    [E⁻¹v₁; E⁻¹v₂] (18): :func:`scaled_parts_into` with one part.  TG (u = 1), TS, the reference
    model and :func:`~etg_drake.model.trajectory_generator.tg_acceleration` (on [v₁; v₂], before the
    solve) all call it.  Compiled by numba (:mod:`etg_drake._jit`)."""
    scaled_parts_into(directions, (u,), out)


def scaled_acceleration(e_inv_v1: FloatArray, e_inv_v2: FloatArray, u: float) -> FloatArray:
    """:func:`scaled_acceleration_into` for separate halves, into a new array of their length."""
    out = np.empty(len(e_inv_v1))
    scaled_acceleration_into(np.concatenate([e_inv_v1, e_inv_v2], dtype=np.float64), float(u), out)
    return out
