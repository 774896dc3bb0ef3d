"""VCC of the time-warped generator (``etg_timewarp``): the choice of (σ, β) under Eq. (20).

τ(σ, β) = β g + σ a_V + σ² a_P + b (TW-18, :mod:`etg_drake.model.time_warp`) is quadratic in σ and
affine in β, so the feasible set of Eq. (20) stays in closed form: for fixed β a union of σ
intervals whose ends are roots of quadratics (:func:`feasible_scales_into`), for fixed σ an interval
of β (:func:`~etg_drake.model.virtual_control.feasible_interval`).  :func:`select_warp` is the
rule; the block's system is :class:`etg_drake.systems.warp_control.WarpControl`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from etg_drake._jit import kernel
from etg_drake.model.virtual_control import feasible_interval, least_violating, worst_violation

FloatArray = NDArray[np.float64]


@kernel
def feasible_scales_into(
    coef: FloatArray,
    idx: NDArray[np.int64],
    lo: FloatArray,
    hi: FloatArray,
    beta: float,
    x_max: float,
    tol: float,
    out: FloatArray,
) -> int:
    """The feasible set of Eq. (20) for (TW-18) at a fixed β: {σ ∈ [0, x_max] : lo_k ≤ f_k(σ) ≤ hi_k for
    every limited control k}, f_k(σ) = β g + b + σ a_V + σ² a_P, written as n disjoint sorted
    intervals [out[2j], out[2j+1]] (an isolated point has equal ends); returns n (0 if empty).

    Closed form: each f_k − bound is a quadratic (or linear) in σ, so the set changes only at
    their roots; the candidates are 0, 1 and every root in (0, 1) (at most 4 per control), and
    the set is read off by testing each candidate and each gap's midpoint, with ``tol`` N·m of
    slack at the candidates (the roots are exact up to rounding).  x_max is 1 in the paper's
    reading (u ≤ 1); the time warp may run faster than the TG (``TimeWarpParams.sigma_max``).
    ``out`` needs 2 (4 k + 2) entries.  ``coef`` = [g; a_V; a_P; b] (4 n_c).  Compiled by numba.
    """
    n_c = coef.shape[0] // 4
    k = idx.shape[0]
    cand = np.empty(4 * k + 2)
    cand[0] = 0.0
    cand[1] = x_max
    m = 2
    for j in range(k):
        i = idx[j]
        v = coef[n_c + i]
        p = coef[2 * n_c + i]
        c0 = coef[3 * n_c + i] + beta * coef[i]
        for side in range(2):
            c = c0 - (lo[j] if side == 0 else hi[j])  # p σ² + v σ + c = 0
            scale = abs(p) + abs(v) + abs(c)
            if abs(p) <= 1e-15 * scale:
                if v != 0.0:
                    r = -c / v
                    if 0.0 < r < x_max:
                        cand[m] = r
                        m += 1
                continue
            disc = v * v - 4.0 * p * c
            if disc < 0.0:
                continue
            sq = math.sqrt(disc)
            qq = -0.5 * (v + sq if v >= 0.0 else v - sq)
            r1 = qq / p
            if 0.0 < r1 < x_max:
                cand[m] = r1
                m += 1
            if qq != 0.0:
                r2 = c / qq
                if 0.0 < r2 < x_max:
                    cand[m] = r2
                    m += 1
    cs = np.sort(cand[:m])
    n_out = 0
    open_interval = False
    for t in range(2 * m - 1):  # candidate 0, gap 0-1, candidate 1, …
        if t % 2 == 0:
            x = cs[t // 2]
            slack = tol
        else:
            x = 0.5 * (cs[t // 2] + cs[t // 2 + 1])
            slack = 0.0
            if cs[t // 2 + 1] - cs[t // 2] <= 0.0:
                continue
        ok = True
        for j in range(k):
            i = idx[j]
            f = coef[3 * n_c + i] + beta * coef[i] + x * (coef[n_c + i] + x * coef[2 * n_c + i])
            if f < lo[j] - slack or f > hi[j] + slack:
                ok = False
                break
        if ok:
            if not open_interval:
                out[2 * n_out] = x
                open_interval = True
                n_out += 1
            out[2 * n_out - 1] = x
        else:
            open_interval = False
    return n_out


class WarpControl(NamedTuple):
    """What VCC chooses for (TW) in one step."""

    sigma: float
    """σ = √u (or u for ``damping: paper``): the warp speed of the error dynamics, in [0, σ_max]."""
    beta: float
    """β = σ̇/σ ≤ 0, 1/s: the braking rate along q̇."""
    feasible: bool
    """False when no (σ, β) met Eq. (20) and the least-violating pair was taken."""
    braked: bool
    """True when β is not the look-ahead's β_des (the velocity terms alone needed braking)."""


def pick_scale(intervals: FloatArray, n: int, x_rec: float) -> float:
    """The largest σ of the set (n intervals) not above x_rec; if none, the set's lowest point above it."""
    best = -1.0
    for j in range(n):
        lo_j, hi_j = float(intervals[2 * j]), float(intervals[2 * j + 1])
        if lo_j <= x_rec <= hi_j:
            return x_rec
        if hi_j <= x_rec:
            best = max(best, hi_j)
    if best >= 0.0:
        return best
    return float(intervals[0])  # every interval lies above x_rec


def torque_terms(coef: FloatArray, idx: NDArray[np.int64], sigma: float) -> tuple[FloatArray, FloatArray]:
    """(g_k, f_k(σ)) of the limited controls: τ_k = β g_k + f_k(σ) (TW-18)."""
    n_c = coef.shape[0] // 4
    g = coef[idx]
    f = coef[3 * n_c + idx] + sigma * (coef[n_c + idx] + sigma * coef[2 * n_c + idx])
    return g, f


def braking_interval(
    coef: FloatArray, idx: NDArray[np.int64], lo: FloatArray, hi: FloatArray, sigma: float, brake_max: float
) -> tuple[float, float]:
    """[w_lo, w_hi]: the braking β = −``brake_max`` w, w ∈ [0, 1], that keeps (TW-18) at ``sigma``
    inside the margins (Eq. 20's interval, τ affine in β); w_lo > w_hi if none does."""
    g, f = torque_terms(coef, idx, sigma)
    return feasible_interval(-brake_max * g, f, lo, hi)


def select_warp(
    coef: FloatArray,
    idx: NDArray[np.int64],
    lo: FloatArray,
    hi: FloatArray,
    x_rec: float,
    beta_des: float,
    brake_max: float,
    x_max: float = 1.0,
    tol: float = 1e-12,
) -> WarpControl:
    """(σ, β) for this step (the VCC of ``etg_timewarp``).

    1. At β = β_des (0 unless the look-ahead asks to slow down), σ is the largest point of the
       closed-form feasible set (:func:`feasible_scales_into`) not above the recovering value
       x_rec; if x_rec lies below the set, the set's lowest point (the paper's rule, Eq. 20).
    2. If that set is empty, the velocity terms break the limits for every σ: brake.  For each
       σ among x_rec and the set's candidate points at β = 0 (0, 1, the roots), the β-interval
       of Eq. (20) within [−brake_max, 0] is closed form (τ is affine in β); the pair whose β is
       nearest β_des wins (ties: the larger σ).
    3. If no candidate has a feasible β, the pair with the least worst violation (Eq. 20's
       least-violating rule over β for each candidate σ); counted as infeasible.
    """
    k = idx.shape[0]
    work = np.empty(4 * (2 * k + 1))
    n = feasible_scales_into(coef, idx, lo, hi, beta_des, x_max, tol, work)
    if n > 0:
        return WarpControl(pick_scale(work, n, x_rec), beta_des, True, False)
    cands = [x_rec, 0.0, x_max]
    n_c = coef.shape[0] // 4
    for j in range(k):  # the β = 0 roots: where a control meets a margin without braking
        i = int(idx[j])
        p, v, b0 = coef[2 * n_c + i], coef[n_c + i], coef[3 * n_c + i]
        for bound in (lo[j], hi[j]):
            for r in np.roots([p, v, b0 - bound]) if (p != 0.0 or v != 0.0) else []:
                if abs(r.imag) < 1e-12 and 0.0 < r.real < x_max:
                    cands.append(float(r.real))
    best: tuple[float, float, float] | None = None  # (|β − β_des|, −σ, β)
    for x in cands:
        w_lo, w_hi = braking_interval(coef, idx, lo, hi, x, brake_max)
        if w_lo > w_hi:
            continue
        w_des = min(max(-beta_des / brake_max, w_lo), w_hi) if brake_max > 0.0 else 0.0
        beta = -brake_max * w_des
        key = (abs(beta - beta_des), -x, beta)
        if best is None or key < best:
            best = key
    if best is not None:
        return WarpControl(-best[1], best[2], True, True)
    worst: tuple[float, float, float] | None = None  # (violation, −σ, β)
    for x in cands:
        g, f = torque_terms(coef, idx, x)
        w = least_violating(-brake_max * g, f, lo, hi) if brake_max > 0.0 else 0.0
        viol = worst_violation(w, -brake_max * g, f, lo, hi)
        key = (viol, -x, -brake_max * w)
        if worst is None or key < worst:
            worst = key
    assert worst is not None
    return WarpControl(-worst[1], worst[2], False, True)


def warp_ceiling(distance: float, sigma_max: float, blend_distance: float) -> float:
    """The largest σ at task distance ‖k − p_f‖: σ_max far away, falling linearly to 1 within
    ``blend_distance`` of the target (so that the gains at the goal are Eq. (11)'s)."""
    if blend_distance <= 0.0 or distance >= blend_distance:
        return sigma_max
    return 1.0 + (sigma_max - 1.0) * distance / blend_distance
