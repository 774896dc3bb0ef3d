"""The trajectory generator TG (Eqs. 10–12) and its scaled form (Eq. 17).

    e(q, q̇) = [k(q) − p_f;  T(q);  A(q) q̇]                       (Eq. 10)
    E(q)    = [∂e_I/∂q;  A(q)]                                      (9 × 9)
    v₁      = [(d/dt ∂e_I/∂q) q̇;  (d/dt A) q̇]
    v₂      = [Λ_V (∂e_I/∂q) q̇ + Λ_P e_I;  Λ_II A q̇]
    q̈       = −E⁻¹ (v₁ + u v₂),   u = 1 for Eq. (12)                (Eq. 17)

so that ë_I + Λ_V ė_I + Λ_P e_I = 0 and ė_II + Λ_II e_II = 0 (Eq. 11) hold
exactly (with u: ë_I + u(Λ_V ė_I + Λ_P e_I) = 0).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from etg_drake.coordinates import N_Q, Q1, Q4, THETA, X_C, Y_C
from etg_drake.model.constraints import pfaffian, pfaffian_rate_times_qdot
from etg_drake.model.transversality import _call_generated, is_default_split, terms_for_split
from etg_drake.params import ControllerParams, RobotParams

FloatArray = NDArray[np.float64]


class GeneratorTerms(NamedTuple):
    """Everything Eqs. (12), (17) and (18) need at one (q, q̇)."""

    error: FloatArray
    """e(q, q̇) of Eq. (10), shape (9,): [k − p_f (3), T (3), A q̇ (3)]."""
    E: FloatArray
    """E(q), shape (9, 9)."""
    v1: FloatArray
    """v₁(q, q̇), shape (9,)."""
    v2: FloatArray
    """v₂(q, q̇), shape (9,)."""


def _solve(e_mat: FloatArray, rhs: FloatArray) -> FloatArray:
    """E x = rhs by LU; near-singular E (LinAlgError or non-finite) falls back to least squares."""
    try:
        x = np.asarray(np.linalg.solve(e_mat, rhs), dtype=np.float64)
        if np.all(np.isfinite(x)):
            return x
    except np.linalg.LinAlgError:
        pass
    return np.asarray(np.linalg.lstsq(e_mat, rhs, rcond=None)[0], dtype=np.float64)


def generator_terms(
    q: FloatArray, qdot: FloatArray, target: FloatArray, robot: RobotParams, controller: ControllerParams
) -> GeneratorTerms:
    """e, E, v₁ and v₂ of Eqs. (10)–(12) at (q, q̇) for the goal p_f = ``target``."""
    q = np.asarray(q, dtype=float)
    qdot = np.asarray(qdot, dtype=float)
    out = _call_generated(q.tolist(), qdot.tolist(), robot, controller.penalty_weights)
    tt = terms_for_split(out, q, qdot, robot, controller)
    a_mat = pfaffian(q, robot)
    jac = np.array(out[3:18]).reshape(3, 5)  # J's θ, q₁…q₄ columns; x_c, y_c give the identity
    e_mat = np.zeros((N_Q, N_Q))
    e_mat[0, X_C] = e_mat[1, Y_C] = 1.0
    e_mat[0:3, THETA] = jac[:, 0]
    e_mat[0:3, Q1 : Q4 + 1] = jac[:, 1:5]
    e_mat[3:6] = tt.jacobian
    e_mat[6:9] = a_mat
    err_i = np.concatenate([np.asarray(out[0:3]) - np.asarray(target, dtype=float), tt.value])
    a_qdot = a_mat @ qdot
    v1 = np.concatenate([out[18:21], tt.second, pfaffian_rate_times_qdot(q, qdot, robot)])
    v2 = np.concatenate(
        [
            controller.lambda_v * (e_mat[0:6] @ qdot) + controller.lambda_p * err_i,
            controller.lambda_ii * a_qdot,
        ]
    )
    error = np.concatenate([err_i, a_qdot])
    return GeneratorTerms(error, e_mat, v1, v2)


def _dense_directions(
    q: FloatArray, qdot: FloatArray, target: FloatArray, robot: RobotParams, controller: ControllerParams
) -> tuple[FloatArray, FloatArray]:
    """(E⁻¹v₁, E⁻¹v₂) by a dense solve of the assembled E."""
    terms = generator_terms(q, qdot, target, robot, controller)
    x = _solve(terms.E, np.column_stack([terms.v1, terms.v2]))
    return x[:, 0], x[:, 1]


def _solve4(m: tuple[float, ...], *rhs: tuple[float, ...]) -> list[tuple[float, ...]] | None:
    """Solve the 4×4 system m x = b for each b in ``rhs`` (m row-major, 16 entries); None if singular.

    The inverse comes from the 2×2 minors of the top and bottom row pairs
    (Laplace expansion), written out: about 150 flops in straight-line code,
    several times cheaper than a LAPACK call from Python at this size.
    """
    a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23, a30, a31, a32, a33 = m
    s0 = a00 * a11 - a10 * a01
    s1 = a00 * a12 - a10 * a02
    s2 = a00 * a13 - a10 * a03
    s3 = a01 * a12 - a11 * a02
    s4 = a01 * a13 - a11 * a03
    s5 = a02 * a13 - a12 * a03
    c5 = a22 * a33 - a32 * a23
    c4 = a21 * a33 - a31 * a23
    c3 = a21 * a32 - a31 * a22
    c2 = a20 * a33 - a30 * a23
    c1 = a20 * a32 - a30 * a22
    c0 = a20 * a31 - a30 * a21
    det = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0
    if not abs(det) > 1e-300:  # exactly singular (or NaN): the caller falls back to a dense solve
        return None
    d = 1.0 / det
    i00 = (a11 * c5 - a12 * c4 + a13 * c3) * d
    i01 = (-a01 * c5 + a02 * c4 - a03 * c3) * d
    i02 = (a31 * s5 - a32 * s4 + a33 * s3) * d
    i03 = (-a21 * s5 + a22 * s4 - a23 * s3) * d
    i10 = (-a10 * c5 + a12 * c2 - a13 * c1) * d
    i11 = (a00 * c5 - a02 * c2 + a03 * c1) * d
    i12 = (-a30 * s5 + a32 * s2 - a33 * s1) * d
    i13 = (a20 * s5 - a22 * s2 + a23 * s1) * d
    i20 = (a10 * c4 - a11 * c2 + a13 * c0) * d
    i21 = (-a00 * c4 + a01 * c2 - a03 * c0) * d
    i22 = (a30 * s4 - a31 * s2 + a33 * s0) * d
    i23 = (-a20 * s4 + a21 * s2 - a23 * s0) * d
    i30 = (-a10 * c3 + a11 * c1 - a12 * c0) * d
    i31 = (a00 * c3 - a01 * c1 + a02 * c0) * d
    i32 = (-a30 * s3 + a31 * s1 - a32 * s0) * d
    i33 = (a20 * s3 - a21 * s1 + a22 * s0) * d
    out: list[tuple[float, ...]] = []
    for b0_, b1_, b2_, b3_ in rhs:
        out.append(
            (
                i00 * b0_ + i01 * b1_ + i02 * b2_ + i03 * b3_,
                i10 * b0_ + i11 * b1_ + i12 * b2_ + i13 * b3_,
                i20 * b0_ + i21 * b1_ + i22 * b2_ + i23 * b3_,
                i30 * b0_ + i31 * b1_ + i32 * b2_ + i33 * b3_,
            )
        )
    return out


class ErrorTerms(NamedTuple):
    """What the error block (Eq. 10, Fig. 1) hands to TG: e and the pieces of E, v₁, v₂.

    For the default split ``raw`` holds the generated scalars and ``v1``,
    ``v2`` the right-hand sides as tuples; for other splits ``dense`` holds
    the assembled :class:`GeneratorTerms`.
    """

    error: FloatArray
    q: FloatArray
    qdot: FloatArray
    raw: tuple[float, ...] | None
    v1: tuple[float, ...]
    v2: tuple[float, ...]
    dense: GeneratorTerms | None


def error_terms(
    q: FloatArray, qdot: FloatArray, target: FloatArray, robot: RobotParams, controller: ControllerParams
) -> ErrorTerms:
    """e(q, q̇) of Eq. (10) with everything TG needs to solve Eq. (12) at (q, q̇)."""
    q = np.asarray(q, dtype=float)
    qdot = np.asarray(qdot, dtype=float)
    target = np.asarray(target, dtype=float)
    if not is_default_split(controller):
        dense = generator_terms(q, qdot, target, robot, controller)
        return ErrorTerms(dense.error, q, qdot, None, (), (), dense)
    ql = q.tolist()
    vl = qdot.tolist()
    out = _call_generated(ql, vl, robot, controller.penalty_weights)
    (kx, ky, kz, j0t, j01, j02, j03, j04, j1t, j11, j12, j13, j14, _, _, j22, j23, j24,
     kk0, kk1, kk2, t0, t1, t2,
     d01, d02, d03, d04, d11, d12, d13, d14, d21, d22, d23, d24,
     tt0, tt1, tt2) = out  # fmt: skip
    xd, yd, thd, p1d, p2d, a1d, a2d, a3d, a4d = vl
    th = ql[THETA]
    half_r = 0.5 * robot.r
    c, s = half_r * math.cos(th), half_r * math.sin(th)
    w = half_r / robot.d
    wsum = p1d + p2d
    lp, lv, lii = controller.lambda_p, controller.lambda_v, controller.lambda_ii
    px, py, pz = target.tolist()
    e = (kx - px, ky - py, kz - pz, t0, t1, t2, thd - w * (p1d - p2d), xd - c * wsum, yd - s * wsum)
    # v₂ = [Λ_V ė_I + Λ_P e_I; Λ_II A q̇]
    v2 = (
        lv * (xd + j0t * thd + j01 * a1d + j02 * a2d + j03 * a3d + j04 * a4d) + lp * e[0],
        lv * (yd + j1t * thd + j11 * a1d + j12 * a2d + j13 * a3d + j14 * a4d) + lp * e[1],
        lv * (j22 * a2d + j23 * a3d + j24 * a4d) + lp * e[2],
        lv * (d01 * a1d + d02 * a2d + d03 * a3d + d04 * a4d) + lp * t0,
        lv * (d11 * a1d + d12 * a2d + d13 * a3d + d14 * a4d) + lp * t1,
        lv * (d21 * a1d + d22 * a2d + d23 * a3d + d24 * a4d) + lp * t2,
        lii * e[6],
        lii * e[7],
        lii * e[8],
    )
    # v₁ = [D²k[q̇,q̇]; D²T[q̇,q̇]; (d/dt A) q̇]
    v1 = (kk0, kk1, kk2, tt0, tt1, tt2, 0.0, s * thd * wsum, -c * thd * wsum)
    return ErrorTerms(np.array(e), q, qdot, out, v1, v2, None)


def _combine(v1: tuple[float, ...], v2: tuple[float, ...], al: float, be: float) -> tuple[float, ...]:
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = v1
    b0, b1, b2, b3, b4, b5, b6, b7, b8 = v2
    return (al * a0 + be * b0, al * a1 + be * b1, al * a2 + be * b2, al * a3 + be * b3, al * a4 + be * b4,
            al * a5 + be * b5, al * a6 + be * b6, al * a7 + be * b7, al * a8 + be * b8)  # fmt: skip


def _structured_solve(
    terms: ErrorTerms, robot: RobotParams, combos: tuple[tuple[float, float], ...]
) -> list[FloatArray] | None:
    """x = E⁻¹(α v₁ + β v₂) for each (α, β) in ``combos``, default split; None if a block is singular.

    E is block-structured: the A rows (Eq. 25) give the platform accelerations
    from σ = φ̈₁ + φ̈₂ and δ = φ̈₁ − φ̈₂; the k_z row and the three transversality
    rows involve q̈₁…q̈₄ only (a 4×4 system); the k_x, k_y rows then fix (σ, δ)
    (a 2×2 system).  Same solution as a dense solve, at a fraction of the cost.
    """
    out = terms.raw
    assert out is not None
    (_, _, _, j0t, j01, j02, j03, j04, j1t, j11, j12, j13, j14, _, _, j22, j23, j24,
     _, _, _, _, _, _,
     d01, d02, d03, d04, d11, d12, d13, d14, d21, d22, d23, d24,
     _, _, _) = out  # fmt: skip
    th = float(terms.q[THETA])
    half_r = 0.5 * robot.r
    c, s = half_r * math.cos(th), half_r * math.sin(th)
    w = half_r / robot.d
    v1, v2 = terms.v1, terms.v2
    rhs = [v1 if (al, be) == (1.0, 0.0) else v2 if (al, be) == (0.0, 1.0) else _combine(v1, v2, al, be)
           for al, be in combos]  # fmt: skip
    m4 = (0.0, j22, j23, j24, d01, d02, d03, d04, d11, d12, d13, d14, d21, d22, d23, d24)
    sol = _solve4(m4, *[v[2:6] for v in rhs])
    det2 = c * j1t - s * j0t
    if sol is None or abs(det2) < 1e-14:
        return None
    result = []
    for v, (qa1, qa2, qa3, qa4) in zip(rhs, sol, strict=True):
        b0 = v[0] - v[7] - j0t * v[6] - (j01 * qa1 + j02 * qa2 + j03 * qa3 + j04 * qa4)
        b1 = v[1] - v[8] - j1t * v[6] - (j11 * qa1 + j12 * qa2 + j13 * qa3 + j14 * qa4)
        sigma = (b0 * j1t - b1 * j0t) / det2
        delta = (c * b1 - s * b0) / (w * det2)
        result.append(
            np.array(
                [
                    v[7] + c * sigma,
                    v[8] + s * sigma,
                    v[6] + w * delta,
                    0.5 * (sigma + delta),
                    0.5 * (sigma - delta),
                    qa1,
                    qa2,
                    qa3,
                    qa4,
                ]
            )
        )
    return result


def directions_from_terms(
    terms: ErrorTerms, target: FloatArray, robot: RobotParams, controller: ControllerParams
) -> tuple[FloatArray, FloatArray]:
    """(E⁻¹v₁, E⁻¹v₂) from the error block's terms (the TG block of Fig. 1)."""
    if terms.raw is not None:
        res = _structured_solve(terms, robot, ((1.0, 0.0), (0.0, 1.0)))
        if res is not None:
            return res[0], res[1]
    return _dense_directions(terms.q, terms.qdot, target, robot, controller)


def scaled_acceleration(e_inv_v1: FloatArray, e_inv_v2: FloatArray, u: float) -> FloatArray:
    """q̈ = −E⁻¹v₁ − u E⁻¹v₂: the scaled trajectory of Eq. (17) (TS block of Fig. 2)."""
    return -(np.asarray(e_inv_v1) + u * np.asarray(e_inv_v2))


def tg_directions(
    q: FloatArray, qdot: FloatArray, target: FloatArray, robot: RobotParams, controller: ControllerParams
) -> tuple[FloatArray, FloatArray]:
    """(E⁻¹v₁, E⁻¹v₂), so that q̈(u) = −E⁻¹v₁ − u E⁻¹v₂ (Eq. 17; the affine form Eq. 18 builds on).

    The default split uses the block-structured solve; other splits (and a
    singular block) a dense solve of the assembled E.
    """
    return directions_from_terms(error_terms(q, qdot, target, robot, controller), target, robot, controller)


def tg_acceleration(
    q: FloatArray,
    qdot: FloatArray,
    target: FloatArray,
    robot: RobotParams,
    controller: ControllerParams,
    u: float = 1.0,
) -> FloatArray:
    """q̈ = −E⁻¹(v₁ + u v₂): Eq. (12) for u = 1, the scaled trajectory of Eq. (17) otherwise; shape (9,)."""
    terms = error_terms(q, qdot, target, robot, controller)
    if terms.raw is not None:
        res = _structured_solve(terms, robot, ((-1.0, -u),))
        if res is not None:
            return res[0]
    x1, x2 = _dense_directions(terms.q, terms.qdot, np.asarray(target, dtype=float), robot, controller)
    return -(x1 + u * x2)


def error(
    q: FloatArray, qdot: FloatArray, target: FloatArray, robot: RobotParams, controller: ControllerParams
) -> FloatArray:
    """e(q, q̇) of Eq. (10), shape (9,)."""
    return error_terms(q, qdot, target, robot, controller).error
