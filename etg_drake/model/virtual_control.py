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


@kernel
def growth_coefficient(distance: float, rho_min: float, rho_max: float) -> float:
    """ρ(t) of Eq. (22) for the task distance ‖k(q) − p_f‖."""
    return rho_max - (rho_max - rho_min) * math.exp(-distance)


@kernel
def recover(u: float, rho: float, dt: float) -> float:
    """u after one period of u̇ = (1 − u)/ρ (Eq. 21), integrated exactly."""
    return 1.0 - (1.0 - u) * math.exp(-dt / rho)


@kernel
def feasible_interval(a: FloatArray, b: FloatArray, lo: FloatArray, hi: FloatArray) -> tuple[float, float]:
    """[u_lo, u_hi] = {u ∈ [0, 1] : lo ≤ a u + b ≤ hi for every i} (Eq. 20); u_lo > u_hi if empty."""
    u_lo, u_hi = U_MIN, U_MAX
    for i in range(a.shape[0]):
        ai, bi, li, hi_i = a[i], b[i], lo[i], hi[i]
        if ai > 0.0:
            lo_i, up_i = (li - bi) / ai, (hi_i - bi) / ai
        elif ai < 0.0:
            lo_i, up_i = (hi_i - bi) / ai, (li - bi) / ai
        elif not li <= bi <= hi_i:
            return 1.0, 0.0
        else:
            continue
        if lo_i > u_lo:  # Python's max/min: keep the first unless exceeded
            u_lo = lo_i
        if up_i < u_hi:
            u_hi = up_i
    return u_lo, u_hi


@kernel
def clamp_recovering(u_lo: float, u_hi: float, u_rec: float) -> float:
    """The u of a non-empty Eq. (20) set [u_lo, u_hi]: u_rec if inside, else the nearer end."""
    if u_rec > u_hi:
        return u_hi
    if u_rec < u_lo:
        return u_lo
    return u_rec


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
    a: FloatArray, b: FloatArray, lo_eps: FloatArray, hi_eps: FloatArray, u_rec: float
) -> VirtualControl:
    """u for this step, given the recovering value u_rec (Eqs. 20, 21); see the module docstring."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    lo, hi = np.asarray(lo_eps, dtype=float), np.asarray(hi_eps, dtype=float)
    u_lo, u_hi = feasible_interval(a, b, lo, hi)
    if u_lo > u_hi:
        return VirtualControl(least_violating(a, b, lo, hi), False)
    return VirtualControl(clamp_recovering(u_lo, u_hi, u_rec), True)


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
    runs: ‖k − p_f‖ = ‖e[0:3]‖, ρ (Eq. 22), u_rec (Eq. 21), then Eq. (20) for the limited
    controls ``idx``, by the functions above.

    Returns (nan, False) when the intersection of Eq. (20) is empty: the caller then takes
    :func:`least_violating` (as :func:`select_virtual_control` does).
    """
    ex, ey, ez = e[0], e[1], e[2]
    rho = growth_coefficient(math.sqrt(ex * ex + ey * ey + ez * ez), rho_min, rho_max)
    u_rec = recover(u_prev, rho, dt)
    n_c = ab.shape[0] // 2
    u_lo, u_hi = feasible_interval(ab[idx], ab[n_c + idx], lo_eps, hi_eps)
    if u_lo > u_hi:
        return math.nan, False
    return clamp_recovering(u_lo, u_hi, u_rec), True
