"""The virtual control u(t) of the extended generator (Section 4, Eqs. 19–22).

With τ(u) = a u + b (Eq. 18), the VCC block picks u so that every limited
control stays inside limits shrunk by the safety margin ε_τ (Eq. 19):

* the recovering value u_rec follows u̇ = (1 − u)/ρ (Eq. 21, u = 1 − ρ u̇),
  integrated exactly over one controller period: u_rec = 1 − (1 − u) e^(−Δt/ρ),
  with ρ(t) = ρ_max − (ρ_max − ρ_min) exp(−‖k(q) − p_f‖) (Eq. 22);
* if all limited controls are inside their margins at u_rec, u = u_rec (so
  u = 1 once recovered: the trajectory is not scaled);
* otherwise u is the largest value of the feasible set — the intersection
  over the limited controls of {u : τ_ε,min ≤ a u + b ≤ τ_ε,max} (Eq. 20),
  within [0, 1] — that is not above u_rec; with one violation this is the
  boundary value that puts that control on its margin;
* if u_rec lies below the feasible set, its lowest point is taken;
* if the intersection is empty (the paper leaves this open), u minimises the
  worst margin violation over [0, 1]; such steps are counted.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from etg_drake._jit import kernel

FloatArray = NDArray[np.float64]

U_MIN = 0.0
U_MAX = 1.0


def safety_margins(tau_min: FloatArray, tau_max: FloatArray, eps: float) -> tuple[FloatArray, FloatArray]:
    """(τ_ε,min, τ_ε,max) of Eq. (19)."""
    lo = np.asarray(tau_min, dtype=float)
    hi = np.asarray(tau_max, dtype=float)
    span = hi - lo
    return lo + 0.5 * eps * span, hi - 0.5 * eps * span


def growth_coefficient(distance: float, rho_min: float, rho_max: float) -> float:
    """ρ(t) of Eq. (22) for the task distance ‖k(q) − p_f‖."""
    return rho_max - (rho_max - rho_min) * math.exp(-distance)


def recover(u: float, rho: float, dt: float) -> float:
    """u after one period of u̇ = (1 − u)/ρ (Eq. 21), integrated exactly."""
    return 1.0 - (1.0 - u) * math.exp(-dt / rho)


def _floats(x: FloatArray | list[float]) -> list[float]:
    """Python floats of an array or list (the per-step loops below run on Python floats)."""
    return x if isinstance(x, list) else np.asarray(x, dtype=float).tolist()


def feasible_interval(
    a: FloatArray | list[float],
    b: FloatArray | list[float],
    lo: FloatArray | list[float],
    hi: FloatArray | list[float],
) -> tuple[float, float]:
    """[u_lo, u_hi] = {u ∈ [0, 1] : lo ≤ a u + b ≤ hi for every i} (Eq. 20); u_lo > u_hi if empty."""
    u_lo, u_hi = U_MIN, U_MAX
    for ai, bi, li, hi_i in zip(_floats(a), _floats(b), _floats(lo), _floats(hi), strict=True):
        if ai > 0.0:
            u_lo = max(u_lo, (li - bi) / ai)
            u_hi = min(u_hi, (hi_i - bi) / ai)
        elif ai < 0.0:
            u_lo = max(u_lo, (hi_i - bi) / ai)
            u_hi = min(u_hi, (li - bi) / ai)
        elif not li <= bi <= hi_i:
            return 1.0, 0.0
    return u_lo, u_hi


def worst_violation(u: float, a: FloatArray, b: FloatArray, lo: FloatArray, hi: FloatArray) -> float:
    """max_i of how far a_i u + b_i lies outside [lo_i, hi_i] (0 inside)."""
    tau = np.asarray(a) * u + np.asarray(b)
    return float(np.max(np.maximum(np.maximum(lo - tau, tau - hi), 0.0), initial=0.0))


def least_violating(a: FloatArray, b: FloatArray, lo: FloatArray, hi: FloatArray) -> float:
    """The u ∈ [0, 1] that minimises the worst violation (a convex, piecewise-linear function of u).

    Its minimum lies at an end of [0, 1] or where two of the lines ±(a_i u + b_i) − bound cross;
    all candidates are evaluated (the number of limited controls is small).
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    # each violation is max(0, lo - a u - b, a u + b - hi): lines with slope s and offset o
    slopes = np.concatenate([-a, a])
    offsets = np.concatenate([lo - b, b - hi])
    cands = [U_MIN, U_MAX]
    for i in range(slopes.size):
        for j in range(i + 1, slopes.size):
            ds = slopes[i] - slopes[j]
            if ds != 0.0:
                u = (offsets[j] - offsets[i]) / ds
                if U_MIN < u < U_MAX:
                    cands.append(float(u))
    return min(cands, key=lambda u: (worst_violation(u, a, b, lo, hi), -u))


class VirtualControl(NamedTuple):
    u: float
    feasible: bool
    """False when the intersection of Eq. (20) was empty and the least-violating u was taken."""


def select_virtual_control(
    a: FloatArray | list[float],
    b: FloatArray | list[float],
    lo_eps: FloatArray | list[float],
    hi_eps: FloatArray | list[float],
    u_rec: float,
) -> VirtualControl:
    """u for this step, given the recovering value u_rec (Eqs. 20, 21); see the module docstring."""
    u_lo, u_hi = feasible_interval(a, b, lo_eps, hi_eps)
    if u_lo > u_hi:
        lo, hi = np.asarray(lo_eps, dtype=float), np.asarray(hi_eps, dtype=float)
        return VirtualControl(least_violating(np.asarray(a), np.asarray(b), lo, hi), False)
    if u_rec > u_hi:
        return VirtualControl(u_hi, True)
    if u_rec < u_lo:
        return VirtualControl(u_lo, True)
    return VirtualControl(u_rec, True)


@kernel
def virtual_control_step(
    ab: FloatArray,
    e: FloatArray,
    u_prev: float,
    idx: NDArray[np.int64],
    lo_eps: FloatArray,
    hi_eps: FloatArray,
    rho_min: float,
    rho_max: float,
    dt: float,
) -> tuple[float, bool]:
    """(u, True) for this step from ``ab`` = [a; b] (Eq. 18), e (Eq. 10) and the last u — what VCC
    runs: ‖k − p_f‖ = ‖e[0:3]‖, ρ (Eq. 22), u_rec (Eq. 21), then :func:`select_virtual_control`
    for the limited controls ``idx`` (Eq. 20), the same operations in the same order.

    Returns (nan, False) when the intersection of Eq. (20) is empty: the caller then takes the
    least-violating u by :func:`select_virtual_control`.  Compiled by numba (:mod:`etg_drake._jit`).
    """
    ex, ey, ez = e[0], e[1], e[2]
    dist = math.sqrt(ex * ex + ey * ey + ez * ez)
    rho = rho_max - (rho_max - rho_min) * math.exp(-dist)  # growth_coefficient
    u_rec = 1.0 - (1.0 - u_prev) * math.exp(-dt / rho)  # recover
    n_c = ab.shape[0] // 2
    u_lo, u_hi = U_MIN, U_MAX
    for k in range(idx.shape[0]):  # feasible_interval (Python's max/min: keep the first unless exceeded)
        ai, bi, li, hi_k = ab[idx[k]], ab[n_c + idx[k]], lo_eps[k], hi_eps[k]
        if ai > 0.0:
            lo_k, up_k = (li - bi) / ai, (hi_k - bi) / ai
        elif ai < 0.0:
            lo_k, up_k = (hi_k - bi) / ai, (li - bi) / ai
        elif not li <= bi <= hi_k:
            return math.nan, False
        else:
            continue
        if lo_k > u_lo:
            u_lo = lo_k
        if up_k < u_hi:
            u_hi = up_k
    if u_lo > u_hi:
        return math.nan, False
    if u_rec > u_hi:
        return u_hi, True
    if u_rec < u_lo:
        return u_lo, True
    return u_rec, True
