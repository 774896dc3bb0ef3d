"""The look-ahead of the time-warped generator (``etg_timewarp``): the speed bound along the
predicted trajectory and the braking rate that meets it (block:
:class:`etg_drake.systems.lookahead.LookAhead`)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from etg_drake.coordinates import N_CONTROLS, N_Q
from etg_drake.model.time_warp import (
    N_COEF_ROWS,
    N_DIRECTIONS,
    warp_coefficients_into,
    warp_directions_and_error_into,
    warped_acceleration_into,
)
from etg_drake.model.tracking import reference_step

if TYPE_CHECKING:
    from etg_drake.model.error_block import ErrorTermsEvaluator
    from etg_drake.plant.rigid_model import RigidModel

FloatArray = NDArray[np.float64]


def predicted_step(
    model: ErrorTermsEvaluator,
    rigid: RigidModel,
    x_p: FloatArray,
    sigma: float,
    step: float,
    paper_damping: bool,
    target: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray]:
    """One step of the generator's own predicted trajectory from x_p = [q; q̇] at the warp speed σ (β = 0)
    towards ``target`` (the model's when None): (the next x_p by the reference model's semi-implicit
    Euler step, (TW-18)'s coefficients [g; a_V; a_P; b] at x_p)."""
    q, qdot = x_p[:N_Q], x_p[N_Q:]
    d = np.empty(N_DIRECTIONS)
    warp_directions_and_error_into(model, x_p, d, np.empty(N_Q), target)
    _, _, _, pm, pc = rigid.controller_terms(q, qdot)
    coef = np.empty(N_COEF_ROWS * N_CONTROLS)
    warp_coefficients_into(pm, pc, d, qdot, paper_damping, coef)
    qddot = np.empty(N_Q)
    warped_acceleration_into(d, qdot, sigma, 0.0, paper_damping, qddot)
    return reference_step(x_p, qddot, step), coef


def speed_bound(b: FloatArray, lo: FloatArray, hi: FloatArray, fraction: float) -> float:
    """λ ∈ [0, 1]: the velocity factor that brings the velocity-dependent torque b of (TW-18) inside
    ``fraction`` of the margins, reading b as quadratic in the velocity (b(q, λ q̇) ≈ λ² b(q, q̇)).

    For each limited control, the side b points to: λ_k = √(fraction · bound / |b_k|), 1 if inside.
    """
    lam = 1.0
    for bk, lk, hk in zip(b.tolist(), lo.tolist(), hi.tolist(), strict=True):
        cap = fraction * (hk if bk > 0.0 else -lk)
        mag = abs(bk)
        if mag > cap:
            lam = min(lam, math.sqrt(max(cap, 0.0) / mag))
    return lam


def braking_rate(lam: float, brake_time: float) -> float:
    """β_des = ln(λ) / T_b ≤ 0: the rate that scales the velocity by λ within T_b (0 for λ ≥ 1)."""
    if lam >= 1.0:
        return 0.0
    return math.log(max(lam, 1e-6)) / brake_time
