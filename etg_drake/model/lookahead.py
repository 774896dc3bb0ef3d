"""The look-ahead of the time-warped generator (``etg_timewarp``): the speed bound along the
predicted trajectory and the braking rate that meets it (block:
:class:`etg_drake.systems.lookahead.LookAhead`)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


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
