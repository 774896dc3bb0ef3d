"""The time-warped extended generator (``generator: etg_timewarp``; not in the paper, issue 14).

The paper's TS (Eq. 17) scales v₂ by u and nothing else:  q̈ = −E⁻¹(v₁ + u v₂).  This has two
consequences measured on the landed code (docs/controller.md, "The time-warped generator"):
the velocity-dependent part b of τ = a u + b (Eq. 18) is out of u's reach, so when b alone breaks
the limits no u ∈ [0, 1] helps (the generator cannot brake), and the task error obeys
ë + u(Λ_V ė + Λ_P e) = 0, whose damping ratio falls as √u (overshoot while u < 1).

Here the generator's trajectory is *time-warped*.  If the robot followed the TG's flow in a warped
time s with speed ṡ = σ, then q̇ = σ q', q̈ = σ̇ q' + σ² q'' and, with q'' the TG's own acceleration
at (q, q'), since v₁ is quadratic and ė linear in the velocity,

    q̈ = β q̇ − E⁻¹(v₁ + v_II + σ v_V + σ² v_P),    β = σ̇ / σ                    (TW)
    v_V = [Λ_V ė_I; 0],   v_P = [Λ_P e_I; 0],   v_II = [0; Λ_II A q̇],   v₂ = v_V + v_P + v_II

so that every row of the task error obeys  ë_I + (σ Λ_V − β) ė_I + σ² Λ_P e_I = 0: for a constant
σ that is Eq. (11) in the time σ t (the damping ratio ζ of Eq. 11 is kept; no overshoot), and a
braking β < 0 only adds damping.  The torque of Eq. (15) is then

    τ(σ, β) = β g + σ a_V + σ² a_P + b                                            (TW-18)
    g = P M q̇,  a_V = −P M E⁻¹v_V,  a_P = −P M E⁻¹v_P,  b = P c − P M E⁻¹(v₁ + v_II)

quadratic in σ = √u (Eq. 18 is the paper's special case σ² → u, β = 0), affine in β.  β q̇ is
admissible (A β q̇ = β A q̇ = 0), it scales the velocity down along the path, and it enters τ
through g: that is the braking term the paper's u lacks.  VCC's feasible set of Eq. (20) stays in
closed form: for fixed β it is the set of σ ∈ [0, 1] where k quadratics lie inside their margins,
a union of intervals whose ends are roots of those quadratics (:func:`feasible_scales_into`); for
fixed σ it is an interval of β (Eq. 20 itself, :func:`~etg_drake.model.virtual_control.feasible_interval`).

``damping = "paper"`` keeps the paper's scaling of the error terms (u v_V + u v_P, u = σ) inside
the same blocks, so each piece can be switched off alone (the ablations of docs/controller.md).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from etg_drake._jit import kernel
from etg_drake.coordinates import N_CONSTRAINTS, N_Q
from etg_drake.model.trajectory_generator import ErrorTerms, _solve, block_solve, generator_terms
from etg_drake.model.virtual_control import feasible_interval, least_violating, worst_violation
from etg_drake.params import ControllerParams, RobotParams

FloatArray = NDArray[np.float64]

N_TASK_ROWS = N_Q - N_CONSTRAINTS
"""Rows of e_I (task and transversality): the rows Λ_V and Λ_P act on."""
N_DIRECTIONS = 3 * N_Q
"""[E⁻¹(v₁ + v_II); E⁻¹v_V; E⁻¹v_P]."""
N_COEF_ROWS = 4
"""Rows of the coefficient array [g; a_V; a_P; b] (each N_CONTROLS long)."""


@kernel
def warp_rhs_into(rhs: FloatArray, e: FloatArray, lambda_p: float, lambda_ii: float, out: FloatArray) -> None:
    """[v₁ + v_II; v_V; v_P] (3 × 9) of (TW) into ``out`` from the TG's [v₁; v₂] (Eq. 12) and e (Eq. 10).

    v_P = [Λ_P e_I; 0] and v_II = [0; Λ_II e_II] are read off e; v_V = v₂ − v_P − v_II.  Compiled by numba.
    """
    n = e.shape[0]
    n_i = n - 3  # the rows of e_I; the last three are A q̇
    for i in range(n):
        if i < n_i:
            vp = lambda_p * e[i]
            out[0, i] = rhs[0, i]
            out[1, i] = rhs[1, i] - vp
            out[2, i] = vp
        else:
            out[0, i] = rhs[0, i] + lambda_ii * e[i]
            out[1, i] = 0.0
            out[2, i] = 0.0


def warp_directions_into(
    terms: ErrorTerms, target: FloatArray, robot: RobotParams, controller: ControllerParams, out: FloatArray
) -> None:
    """[E⁻¹(v₁ + v_II); E⁻¹v_V; E⁻¹v_P] (27) of (TW) into ``out`` from the error block's terms.

    The block-structured solve of the TG (default split), else a dense solve of the assembled E.
    """
    lp, lii = controller.lambda_p, controller.lambda_ii
    rhs3 = np.empty((3, N_Q))
    if terms.rhs is not None and terms.raw is not None:
        warp_rhs_into(terms.rhs, terms.error, lp, lii, rhs3)
        c, s, w = terms.platform
        if block_solve(terms.raw, c, s, w, rhs3, out):
            return
    dense = terms.dense or generator_terms(terms.q, terms.qdot, target, robot, controller)
    warp_rhs_into(np.vstack([dense.v1, dense.v2]), dense.error, lp, lii, rhs3)
    out[:] = _solve(dense.E, rhs3.T).T.reshape(-1)


def warp_directions(
    terms: ErrorTerms, target: FloatArray, robot: RobotParams, controller: ControllerParams
) -> FloatArray:
    """:func:`warp_directions_into` as a new array (27)."""
    out = np.empty(N_DIRECTIONS)
    warp_directions_into(terms, target, robot, controller, out)
    return out


@kernel
def warp_coefficients_into(
    pm: FloatArray,
    pc: FloatArray,
    directions: FloatArray,
    qdot: FloatArray,
    paper_damping: bool,
    out: FloatArray,
) -> None:
    """[g; a_V; a_P; b] (4 × n_c, row after row) of (TW-18) into ``out``, from P M, P c (Eq. 15),
    ``directions`` = [E⁻¹(v₁ + v_II); E⁻¹v_V; E⁻¹v_P] and q̇ (what DP runs for ``etg_timewarp``).

    With ``paper_damping`` the error terms scale as the paper's (u (v_V + v_P), u = σ): a_V then
    holds −P M E⁻¹(v_V + v_P) and a_P is 0, so τ = β g + σ a_V + b.  Compiled by numba.
    """
    n_c, n_q = pm.shape
    for i in range(n_c):
        s_g = 0.0
        s_1 = 0.0
        s_v = 0.0
        s_p = 0.0
        for j in range(n_q):
            s_g += pm[i, j] * qdot[j]
            s_1 += pm[i, j] * directions[j]
            s_v += pm[i, j] * directions[n_q + j]
            s_p += pm[i, j] * directions[2 * n_q + j]
        out[i] = s_g
        if paper_damping:
            out[n_c + i] = -(s_v + s_p)
            out[2 * n_c + i] = 0.0
        else:
            out[n_c + i] = -s_v
            out[2 * n_c + i] = -s_p
        out[3 * n_c + i] = pc[i] - s_1


@kernel
def warped_acceleration_into(
    directions: FloatArray, qdot: FloatArray, sigma: float, beta: float, paper_damping: bool, out: FloatArray
) -> None:
    """q̈ = β q̇ − E⁻¹(v₁ + v_II) − σ E⁻¹v_V − σ² E⁻¹v_P of (TW) into ``out`` (what TS runs for
    ``etg_timewarp``); with ``paper_damping`` the last two terms are σ (E⁻¹v_V + E⁻¹v_P).
    Compiled by numba."""
    n = out.shape[0]
    sp = sigma if paper_damping else sigma * sigma
    for i in range(n):
        out[i] = beta * qdot[i] - (directions[i] + sigma * directions[n + i] + sp * directions[2 * n + i])


def warped_acceleration(
    directions: FloatArray, qdot: FloatArray, sigma: float, beta: float, paper_damping: bool = False
) -> FloatArray:
    """q̈ of (TW) as a new array (:func:`warped_acceleration_into`)."""
    out = np.empty(N_Q)
    warped_acceleration_into(np.asarray(directions, dtype=float), np.asarray(qdot, dtype=float), sigma, beta,
                             paper_damping, out)  # fmt: skip
    return out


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
        g, f = torque_terms(coef, idx, x)
        # β = −brake_max w, w ∈ [0, 1]: Eq. (20)'s interval in w
        w_lo, w_hi = feasible_interval(-brake_max * g, f, lo, hi)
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
