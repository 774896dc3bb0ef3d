"""The control limits: Eq. (19)'s safety margins and the largest excess over limits or margins.

The definitions, and the reasons for them, are in ``docs/analysis.md``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from etg_drake.model.virtual_control import safety_margins

__all__ = ["LIMIT_EXCESS_ATOL", "limit_excess", "safety_margins"]

LIMIT_EXCESS_ATOL = 1e-12
"""Excesses below this (N·m) are floating-point rounding of a control held on its bound, reported as 0."""

# safety_margins (Eq. 19) is the controller's own, from etg_drake.model.virtual_control,
# re-exported here so that the metrics measure against exactly the margins the VCC enforces.


def limit_excess(values: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> float:
    """Largest amount by which any column of ``values`` (N, k) left its [lower, upper]; 0 if never.

    ``max over samples and columns of max(lower − v, v − upper, 0)``; values
    below :data:`LIMIT_EXCESS_ATOL` count as 0 (the VCC puts a control
    exactly on its margin, and a_i u + b_i can land 1e-16 past it).
    """
    v = np.asarray(values, dtype=float)
    if v.ndim == 1:
        v = v[:, None]
    if v.size == 0:
        return 0.0
    lo = np.asarray(lower, dtype=float).reshape(1, -1)
    hi = np.asarray(upper, dtype=float).reshape(1, -1)
    excess = float(np.max(np.maximum(np.maximum(lo - v, v - hi), 0.0)))
    return excess if excess > LIMIT_EXCESS_ATOL else 0.0
