"""The path-consistent time warp of ``generator: etg_fast`` (not in the paper; docs/etg_fast.md).

**The warp keeps the TG's path.**  (TW) of :mod:`etg_drake.model.time_warp`,
q̈ = β q̇ − E⁻¹(v₁ + v_II + σ v_V + σ² v_P), is the TG's flow run at the speed ṡ = σ of its own time s
exactly when β = σ̇ / σ: v₁ is quadratic and v_V linear in the velocity, so with q̇ = σ q' the right
side is σ̇ q' + σ² q''(q, q').  ``etg_timewarp`` chooses σ and β apart, so a drop of σ that the
braking does not follow leaves q' = q̇ / σ larger than the TG's flow would have it: the motion leaves
the TG's path (it overshoots), and where VCC holds σ near 0 the robot coasts on.  ``etg_fast`` holds
σ as a state and chooses its rate α = σ̇ (so β = α / σ): a path-velocity controller along the TG's
own path, whose torque (TW-18) with β = α / σ is

    τ(σ, α) = α g / σ + σ a_V + σ² a_P + b                                             (F-18)

affine in α at the current σ: Eq. (20)'s feasible set is an interval of α (:func:`rate_interval`).

**The stopping bound** is a receding-horizon retiming of the generator's own predicted path.  Along
the TG's flow predicted at unit speed (q' = q̇ / σ, the flow's own time s; one predicted step per
period, :class:`etg_drake.systems.stopping_bound.StoppingBound`), each point i has, from (TW-18) at
(q_i, q'_i), τ_i(σ, α) ≈ α ĝ_i + σ² c_i + d_i (ĝ = P M q', d the wheels' Coulomb friction, which
does not scale with the speed, c = a_V + a_P + b − d; :func:`point_terms_into`).  Since d(σ²)/ds = 2α,
the largest σ² from which the margins can still brake to every later point's limit is the backward
pass of time-optimal path parameterisation over the horizon (:func:`braking_curve_into`): z_N the
last point's limit, z_i = min(z_max,i, z_{i+1} − 2 κ α_min,i Δs) with α_min,i the deepest braking
rate the margins allow at point i (at σ² = z_{i+1}; where even that rate is positive, the margins force
σ up from there, and z_i = z_{i+1} − 2 α_min,i Δs / κ), z_max,i the point's limit (:func:`speed_limit`:
the largest σ² ≤ σ_max² at which some α meets every margin); the pass starts from the last point's
limit where σ can be held there (:func:`held_limit`) and κ ≤ 1 the share of the braking counted on.

**The rate of the warp** is bounded (:func:`choose_rate`): α changes by at most the share of its
range that moves a limited torque across its whole margin within ``shaping_time_s``, one period of
the lowest identified mode: a torque ramp of that length does not excite that mode (docs/compare.md),
so the generator's own deceleration, the arrival's included, is shaped.

**It cannot stall**: q̇ = σ q' at every step, so σ is near 0 only where the generator's motion is;
and where the margins force σ down to its floor (the motion braked to rest), σ is chosen again from
the feasible set at rest (:func:`restart_speed`), and the generator goes on to the goal.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from etg_drake._jit import kernel
from etg_drake.model.virtual_control import feasible_interval, least_violating
from etg_drake.model.warp_control import (
    braking_interval,
    feasible_scales_into,
    pick_scale,
    select_warp,
    torque_terms,
)

FloatArray = NDArray[np.float64]

ON_CURVE = 0.05
"""Within this share of the stopping bound, σ follows the bound's own rate as well as closing the gap
(further below, the bound's rate says nothing about where σ can go: at rest the path's speed limit
jumps from the TG's start to whatever braking could absorb once the flow moves)."""


@kernel
def _restrict(slope: float, rest: float, z_lo: float, z_hi: float) -> tuple[float, float]:
    """[z_lo, z_hi] ∩ {z : slope · z ≤ rest}, as (z_lo, z_hi) (empty: z_lo > z_hi)."""
    if slope > 0.0:
        return z_lo, min(z_hi, rest / slope)
    if slope < 0.0:
        return max(z_lo, rest / slope), z_hi
    if rest < 0.0:
        return 1.0, 0.0
    return z_lo, z_hi


@kernel
def speed_limit(
    gh: FloatArray, c: FloatArray, d: FloatArray, lo: FloatArray, hi: FloatArray, z_cap: float
) -> float:
    """The largest z = σ² ∈ [0, z_cap] at which some α puts every limited torque α ĝ_k + z c_k + d_k
    inside [lo_k, hi_k] (the maximum velocity curve of the path at one point); 0 if none.

    Closed form: α's interval from control k is [(lo_k − d_k − z c_k) / ĝ_k, (hi_k − d_k − z c_k) / ĝ_k]
    (ends swapped for ĝ_k < 0), whose ends are linear in z; the intervals meet iff every lower end is
    below every upper end, each a linear inequality in z; a control with ĝ_k = 0 needs its torque
    inside directly (linear in z too)."""
    k = gh.shape[0]
    z_lo, z_hi = 0.0, z_cap
    for i in range(k):
        if gh[i] == 0.0:  # lo ≤ z c + d ≤ hi
            z_lo, z_hi = _restrict(c[i], hi[i] - d[i], z_lo, z_hi)
            z_lo, z_hi = _restrict(-c[i], d[i] - lo[i], z_lo, z_hi)
            continue
        for j in range(k):
            if j == i or gh[j] == 0.0:
                continue
            # lower end of i ≤ upper end of j: L_i(z) ≤ U_j(z), each (p + q z) / ĝ
            lp = ((lo[i] if gh[i] > 0.0 else hi[i]) - d[i]) / gh[i]
            up = ((hi[j] if gh[j] > 0.0 else lo[j]) - d[j]) / gh[j]
            z_lo, z_hi = _restrict(c[j] / gh[j] - c[i] / gh[i], up - lp, z_lo, z_hi)
    if z_lo > z_hi:
        return 0.0
    return max(z_hi, 0.0)


@kernel
def deepest_rate(
    gh: FloatArray, c: FloatArray, d: FloatArray, lo: FloatArray, hi: FloatArray, z: float
) -> float:
    """The most negative α with every α ĝ_k + z c_k + d_k inside [lo_k, hi_k]; +inf if there is none,
    −inf if nothing bounds it from below (no control depends on α)."""
    a_lo, a_hi = -math.inf, math.inf
    for i in range(gh.shape[0]):
        f = z * c[i] + d[i]
        if gh[i] > 0.0:
            a_lo = max(a_lo, (lo[i] - f) / gh[i])
            a_hi = min(a_hi, (hi[i] - f) / gh[i])
        elif gh[i] < 0.0:
            a_lo = max(a_lo, (hi[i] - f) / gh[i])
            a_hi = min(a_hi, (lo[i] - f) / gh[i])
        elif not lo[i] <= f <= hi[i]:
            return math.inf
    if a_lo > a_hi:
        return math.inf
    return a_lo


@kernel
def held_limit(
    gh: FloatArray, c: FloatArray, d: FloatArray, lo: FloatArray, hi: FloatArray, z_cap: float
) -> float:
    """The largest z ≤ ``z_cap`` at which σ can be held or lowered (some α ≤ 0 meets every margin,
    :func:`deepest_rate` ≤ 0): the limit where σ may not rise, at the ceiling σ_max.  ``z_cap`` when it
    holds there, else found by bisection (the deepest rate grows with z where the margins force σ up)."""
    if deepest_rate(gh, c, d, lo, hi, z_cap) <= 0.0:
        return z_cap
    z_lo, z_hi = 0.0, z_cap
    if deepest_rate(gh, c, d, lo, hi, 0.0) > 0.0:
        return 0.0
    for _ in range(30):
        mid = 0.5 * (z_lo + z_hi)
        if deepest_rate(gh, c, d, lo, hi, mid) <= 0.0:
            z_lo = mid
        else:
            z_hi = mid
    return z_lo


@kernel
def braking_curve_into(
    gh: FloatArray,
    c: FloatArray,
    d: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    ds: float,
    z_cap: float,
    fraction: float,
    forced: float,
    n: int,
    out: FloatArray,
    z_end: float = math.inf,
) -> None:
    """The stopping bound over the first ``n`` predicted points (rows of ``gh``, ``c``, ``d``, the
    limited controls' columns), Δs = ``ds`` apart in the flow's time: ``out[i]`` = the largest σ² at
    point i from which braking at ``fraction`` of the deepest rate the margins allow keeps σ² under
    every later point's limit (module docstring).  The pass starts from the last point's limit where σ
    can be held (:func:`held_limit`: nothing is known beyond the horizon), and no higher than ``z_end``
    (0 for a horizon still being predicted: there the motion is to be at rest at its last point)."""
    z_next = min(speed_limit(gh[n - 1], c[n - 1], d[n - 1], lo, hi, z_cap), z_end)
    if z_next > 0.0:
        z_next = min(z_next, held_limit(gh[n - 1], c[n - 1], d[n - 1], lo, hi, z_cap))
    out[n - 1] = z_next
    for i in range(n - 2, -1, -1):
        z_here = speed_limit(gh[i], c[i], d[i], lo, hi, z_cap)
        a_min = deepest_rate(gh[i], c[i], d[i], lo, hi, min(z_next, z_here))
        if a_min == math.inf:  # no rate fits at that speed: the point's own limit
            z = z_here
        elif a_min <= 0.0:  # braking at the counted share of the deepest rate
            z = min(z_here, z_next - 2.0 * fraction * max(a_min, -1e6) * ds)
        else:  # the margins force σ up from here on: it must be lower before
            z = min(z_here, z_next - 2.0 * a_min * ds * forced)
        out[i] = z
        z_next = z


@kernel
def point_terms_into(
    coef: FloatArray, coulomb: FloatArray, idx: NDArray[np.int64], out: FloatArray, at: int, stride: int
) -> None:
    """(ĝ, c, d) of the limited controls from (TW-18)'s [g; a_V; a_P; b] at (q, q') (the flow at unit
    speed) and the wheels' Coulomb friction there (``coulomb``, per control), into ``out[at:]``,
    ``out[at + stride:]``, ``out[at + 2 stride:]``: τ(σ, α) ≈ α ĝ + σ² c + d with d the Coulomb
    friction, held (it does not scale with the speed), and everything else in b (Coriolis, the
    viscous friction) read as quadratic in the speed (module docstring).  Compiled by numba."""
    n_c = coef.shape[0] // 4
    for j in range(idx.shape[0]):
        i = idx[j]
        d = coulomb[i]
        out[at + j] = coef[i]
        out[at + stride + j] = coef[n_c + i] + coef[2 * n_c + i] + coef[3 * n_c + i] - d
        out[at + 2 * stride + j] = d


def rate_interval(
    coef: FloatArray,
    idx: NDArray[np.int64],
    lo: FloatArray,
    hi: FloatArray,
    sigma: float,
    brake_max: float,
) -> tuple[float, float, FloatArray, FloatArray]:
    """(α_lo, α_hi, ĝ, f) at the current state, σ > 0: Eq. (20) for (F-18), τ_k = α ĝ_k + f_k with
    ĝ = g / σ and f = σ a_V + σ² a_P + b, and |β| = |α| / σ ≤ ``brake_max``; α_lo > α_hi if empty."""
    g_beta, f = torque_terms(coef, idx, sigma)  # τ = β g + f(σ), β = α / σ
    g = g_beta / sigma
    span = brake_max * sigma  # α = −span + 2 span w, w ∈ [0, 1]
    w_lo, w_hi = feasible_interval(2.0 * span * g, f - span * g, lo, hi)
    return -span + 2.0 * span * w_lo, -span + 2.0 * span * w_hi, g, f


def choose_rate(
    coef: FloatArray,
    idx: NDArray[np.int64],
    lo: FloatArray,
    hi: FloatArray,
    sigma: float,
    sigma_target: float,
    alpha_target: float,
    sigma_max: float,
    alpha_prev: float,
    brake_max: float,
    shaping_time: float,
    period: float,
) -> tuple[float, bool, bool]:
    """(α, feasible, shaped) for this step of (F-18) at σ > 0: the rate that closes the gap to the
    target within the shaping time, (σ_target − σ) / max(``shaping_time``, 10 periods), plus, within
    :data:`ON_CURVE` of the target, the target's own rate ``alpha_target``; kept within Eq. (20)'s interval
    (:func:`rate_interval`) and within ±(the α that moves a limited torque across its whole margin)
    · period / ``shaping_time`` of the last α (0: no rate bound; the margins come first where the two
    disagree), and never above (``sigma_max`` − σ) / period (where the margins would force σ above
    σ_max, that step counts as infeasible).  ``shaped`` is True where the rate bound changed α; with
    an empty interval the least-violating α (Eq. 20's rule), ``feasible`` False."""
    a_lo, a_hi, g, f = rate_interval(coef, idx, lo, hi, sigma, brake_max)
    gap = sigma_target - sigma
    closing = gap / max(shaping_time, 10.0 * period)
    g_max = float(np.max(np.abs(g)))
    step = (
        float(np.min(hi - lo)) / g_max * period / shaping_time if shaping_time > 0.0 and g_max > 0.0 else 0.0
    )
    if step > 0.0 and gap > 0.0:  # no faster than the rate bound can turn before the target
        closing = min(closing, math.sqrt(2.0 * step / period * gap))
    want = closing
    if gap < ON_CURVE * sigma_target:  # on the curve: follow its own rate too
        want += alpha_target
    ceiling = (sigma_max - sigma) / period  # σ never exceeds σ_max, the margins' wish notwithstanding
    if a_lo > a_hi:  # the least-violating rate (below the ceiling)
        span = brake_max * sigma
        w = least_violating(2.0 * span * g, f - span * g, lo, hi)
        return min(-span + 2.0 * span * w, ceiling), False, False
    if a_lo > ceiling:
        return ceiling, False, False
    alpha = min(max(want, a_lo), a_hi, ceiling)
    if step > 0.0:
        ramped = min(max(alpha, alpha_prev - step), alpha_prev + step)
        ramped = min(max(ramped, a_lo), a_hi, ceiling)
        if ramped != alpha:
            return ramped, True, True
    return alpha, True, False


def restart_speed(
    coef: FloatArray, idx: NDArray[np.int64], lo: FloatArray, hi: FloatArray, sigma_cap: float
) -> float:
    """σ chosen afresh (at the start, and where the motion was braked to its floor): the largest σ ≤
    ``sigma_cap`` at which (TW-18) with β = 0 keeps every limited torque inside its margin (the time
    warp's closed-form set, :func:`~etg_drake.model.warp_control.feasible_scales_into`); 0 if none."""
    work = np.empty(4 * (2 * idx.shape[0] + 1))
    n = feasible_scales_into(coef, idx, lo, hi, 0.0, sigma_cap, 1e-12, work)
    if n == 0:
        return 0.0
    return pick_scale(work, n, sigma_cap)


def stop_warp(
    coef: FloatArray,
    idx: NDArray[np.int64],
    lo: FloatArray,
    hi: FloatArray,
    sigma_floor: float,
    sigma_max: float,
    brake_max: float,
) -> tuple[float, float, bool]:
    """(σ, β, feasible) that brakes the motion to rest once the generator has stopped its trajectory:
    the time warp's choice of (σ, β) (:func:`~etg_drake.model.warp_control.select_warp`, the piece
    ``etg_timewarp`` brakes with) aiming at the deepest braking −``brake_max`` with σ recovering to no
    more than ``sigma_floor`` (and σ ≤ ``sigma_max``, the fast generator's 1: no pull towards the goal
    beyond the TG's own while it brakes): the pair of Eq. (20)'s set whose β is nearest that, else
    the least-violating pair.  β is the deepest braking that meets the margins at the σ returned,
    which the floor may have raised above the σ ``select_warp`` chose (a β chosen at another σ misses
    the margins by the change of σ a_V + σ² a_P); where none meets them at that σ, the least-violating
    braking there (Eq. 20's rule), counted infeasible."""
    vc = select_warp(coef, idx, lo, hi, sigma_floor, -brake_max, brake_max, sigma_max)
    sigma = max(vc.sigma, sigma_floor)
    w_lo, w_hi = braking_interval(coef, idx, lo, hi, sigma, brake_max)
    if w_lo > w_hi:
        g, f = torque_terms(coef, idx, sigma)
        return sigma, -brake_max * least_violating(-brake_max * g, f, lo, hi), False
    return sigma, -brake_max * w_hi, True


__all__ = [
    "braking_curve_into",
    "choose_rate",
    "deepest_rate",
    "point_terms_into",
    "rate_interval",
    "restart_speed",
    "speed_limit",
    "stop_warp",
]
