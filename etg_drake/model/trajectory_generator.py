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

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from etg_drake._jit import kernel
from etg_drake.coordinates import N_Q, Q1, Q4, THETA, X_C, Y_C
from etg_drake.model import _kernels
from etg_drake.model.constraints import pfaffian, pfaffian_products_into, platform_factors
from etg_drake.model.transversality import (
    N_GENERATED,
    _call_generated,
    default_split_singular,
    generated_constants,
    is_default_split,
    terms_for_split,
)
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
    out = _call_generated(q, qdot, robot, controller.penalty_weights)
    tt = terms_for_split(out, q, qdot, robot, controller)
    a_mat = pfaffian(q, robot)
    a_qdot, a_rate = np.empty(3), np.empty(3)
    pfaffian_products_into(*platform_factors(float(q[THETA]), robot), qdot, a_qdot, a_rate)
    jac = np.array(out[3:18]).reshape(3, 5)  # J's θ, q₁…q₄ columns; x_c, y_c give the identity
    e_mat = np.zeros((N_Q, N_Q))
    e_mat[0, X_C] = e_mat[1, Y_C] = 1.0
    e_mat[0:3, THETA] = jac[:, 0]
    e_mat[0:3, Q1 : Q4 + 1] = jac[:, 1:5]
    e_mat[3:6] = tt.jacobian
    e_mat[6:9] = a_mat
    err_i = np.concatenate([np.asarray(out[0:3]) - np.asarray(target, dtype=float), tt.value])
    v1 = np.concatenate([out[18:21], tt.second, a_rate])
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


@kernel
def block_solve(
    raw: FloatArray, cos_th: float, sin_th: float, w: float, rhs: FloatArray, out: FloatArray
) -> bool:
    """x = E⁻¹ b for each row b of ``rhs`` (k × 9) into ``out`` (9 k, row after row), default split;
    False if singular (``out`` then untouched).

    E is block-structured: the A rows (Eq. 25) give the platform accelerations
    from σ = φ̈₁ + φ̈₂ and δ = φ̈₁ − φ̈₂; the k_z row and the three transversality
    rows involve q̈₁…q̈₄ only (a 4×4 system, inverted from the 2×2 minors of its
    top and bottom row pairs); the k_x, k_y rows then fix (σ, δ) (a 2×2 system).
    Same solution as a dense solve, at a fraction of the cost.  ``raw`` is the
    generated ``tg_terms_into`` output; ``cos_th``, ``sin_th`` are (r/2) cos θ, (r/2) sin θ
    and ``w`` = r / (2d).  Compiled by numba (:mod:`etg_drake._jit`).
    """
    j0t, j01, j02, j03, j04 = raw[3], raw[4], raw[5], raw[6], raw[7]
    j1t, j11, j12, j13, j14 = raw[8], raw[9], raw[10], raw[11], raw[12]
    a01, a02, a03 = raw[15], raw[16], raw[17]  # k_z row on q2, q3, q4 (a00 = ∂k_z/∂q1 = 0)
    a10, a11, a12, a13 = raw[24], raw[25], raw[26], raw[27]
    a20, a21, a22, a23 = raw[28], raw[29], raw[30], raw[31]
    a30, a31, a32, a33 = raw[32], raw[33], raw[34], raw[35]
    c, s = cos_th, sin_th
    s0 = -a10 * a01
    s1 = -a10 * a02
    s2 = -a10 * a03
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
    det2 = c * j1t - s * j0t
    if not abs(det) > 1e-300 or abs(det2) < 1e-14:  # singular (or NaN): the caller solves densely
        return False
    d = 1.0 / det
    i00 = (a11 * c5 - a12 * c4 + a13 * c3) * d
    i01 = (-a01 * c5 + a02 * c4 - a03 * c3) * d
    i02 = (a31 * s5 - a32 * s4 + a33 * s3) * d
    i03 = (-a21 * s5 + a22 * s4 - a23 * s3) * d
    i10 = (-a10 * c5 + a12 * c2 - a13 * c1) * d
    i11 = (-a02 * c2 + a03 * c1) * d
    i12 = (-a30 * s5 + a32 * s2 - a33 * s1) * d
    i13 = (a20 * s5 - a22 * s2 + a23 * s1) * d
    i20 = (a10 * c4 - a11 * c2 + a13 * c0) * d
    i21 = (a01 * c2 - a03 * c0) * d
    i22 = (a30 * s4 - a31 * s2 + a33 * s0) * d
    i23 = (-a20 * s4 + a21 * s2 - a23 * s0) * d
    i30 = (-a10 * c3 + a11 * c1 - a12 * c0) * d
    i31 = (-a01 * c1 + a02 * c0) * d
    i32 = (-a30 * s3 + a31 * s1 - a32 * s0) * d
    i33 = (a20 * s3 - a21 * s1 + a22 * s0) * d
    for k in range(rhs.shape[0]):
        b0, b1, b2, b3, b4, b5, b6, b7, b8 = (
            rhs[k, 0], rhs[k, 1], rhs[k, 2], rhs[k, 3], rhs[k, 4], rhs[k, 5], rhs[k, 6], rhs[k, 7], rhs[k, 8]
        )  # fmt: skip
        qa1 = i00 * b2 + i01 * b3 + i02 * b4 + i03 * b5
        qa2 = i10 * b2 + i11 * b3 + i12 * b4 + i13 * b5
        qa3 = i20 * b2 + i21 * b3 + i22 * b4 + i23 * b5
        qa4 = i30 * b2 + i31 * b3 + i32 * b4 + i33 * b5
        r0 = b0 - b7 - j0t * b6 - (j01 * qa1 + j02 * qa2 + j03 * qa3 + j04 * qa4)
        r1 = b1 - b8 - j1t * b6 - (j11 * qa1 + j12 * qa2 + j13 * qa3 + j14 * qa4)
        sigma = (r0 * j1t - r1 * j0t) / det2
        delta = (c * r1 - s * r0) / (w * det2)
        o = 9 * k
        out[o] = b7 + c * sigma
        out[o + 1] = b8 + s * sigma
        out[o + 2] = b6 + w * delta
        out[o + 3] = 0.5 * (sigma + delta)
        out[o + 4] = 0.5 * (sigma - delta)
        out[o + 5] = qa1
        out[o + 6] = qa2
        out[o + 7] = qa3
        out[o + 8] = qa4
    return True


class ErrorTerms(NamedTuple):
    """What the error block (Eq. 10, Fig. 1) hands to TG: e and the pieces of E, v₁, v₂.

    For the default split ``raw`` holds the generated scalars (an array),
    ``rhs`` the right-hand sides [v₁; v₂] (2 × 9) and ``platform`` the
    (r/2 cos θ, r/2 sin θ, r/2d) that :func:`block_solve` needs; for other
    splits ``dense`` holds the assembled :class:`GeneratorTerms`.
    """

    error: FloatArray
    q: FloatArray
    qdot: FloatArray
    raw: FloatArray | None
    rhs: FloatArray | None
    platform: tuple[float, float, float]
    dense: GeneratorTerms | None


def error_terms(
    q: FloatArray, qdot: FloatArray, target: FloatArray, robot: RobotParams, controller: ControllerParams
) -> ErrorTerms:
    """e(q, q̇) of Eq. (10) with everything TG needs to solve Eq. (12) at (q, q̇)."""
    x = np.concatenate([np.asarray(q, dtype=float), np.asarray(qdot, dtype=float)])
    return ErrorModel(target, robot, controller)(x)


class ErrorModel:
    """:func:`error_terms` with its constants prepared once (what the error block calls every step).

    Reads the state x = [q; q̇] (18) as it comes from the projection; for the default split the
    generated terms are written by ``tg_terms_into`` straight into an array (no argument or result
    tuples), for other splits E, v₁ and v₂ are assembled densely (:func:`generator_terms`).
    """

    def __init__(self, target: FloatArray, robot: RobotParams, controller: ControllerParams) -> None:
        self.target = np.array(target, dtype=float)
        self.robot = robot
        self.controller = controller
        self.default_split = is_default_split(controller)
        self.constants = np.array(generated_constants(robot, controller.penalty_weights), dtype=float)
        self.gains = (controller.lambda_p, controller.lambda_v, controller.lambda_ii)

    def __call__(self, x: FloatArray) -> ErrorTerms:
        """The terms at the state x = [q; q̇] (a float64 array of 18; its halves are kept as q, q̇)."""
        q, qdot = x[:N_Q], x[N_Q:]
        if not self.default_split:
            dense = generator_terms(q, qdot, self.target, self.robot, self.controller)
            return ErrorTerms(dense.error, q, qdot, None, None, (0.0, 0.0, 0.0), dense)
        raw = np.empty(N_GENERATED)
        try:
            _kernels.tg_terms_into(x, self.constants, raw)
        except ZeroDivisionError:
            raise default_split_singular(q.tolist()) from None
        c, s, w = platform_factors(float(x[THETA]), self.robot)
        e = np.empty(N_Q)
        rhs = np.empty((2, N_Q))
        pfaffian_products_into(c, s, w, qdot, e[6:], rhs[0, 6:])  # e_II = A q̇, (d/dt A) q̇ of v₁
        lp, lv, lii = self.gains
        assemble_error(raw, qdot, self.target, lp, lv, lii, e, rhs)
        return ErrorTerms(e, q, qdot, raw, rhs, (c, s, w), None)


@kernel
def assemble_error(
    raw: FloatArray,
    qdot: FloatArray,
    target: FloatArray,
    lp: float,
    lv: float,
    lii: float,
    e: FloatArray,
    rhs: FloatArray,
) -> None:
    """e of Eq. (10) into ``e`` and [v₁; v₂] of Eq. (12) into ``rhs`` (2 × 9), from the generated terms.

    ``raw`` is ``tg_terms_into``' output: k, the J columns θ, q₁…q₄, D²k[q̇,q̇], T,
    ∂T/∂q₁…q₄ and D²T[q̇,q̇].  The constraint rows come from
    :func:`~etg_drake.model.constraints.pfaffian_products_into`, called first: e[6:9] = A q̇
    and rhs[0, 6:9] = (d/dt A) q̇ are read here, not written.  Compiled by numba.
    """
    xd, yd, thd = qdot[0], qdot[1], qdot[2]
    a1d, a2d, a3d, a4d = qdot[5], qdot[6], qdot[7], qdot[8]
    e[0] = raw[0] - target[0]
    e[1] = raw[1] - target[1]
    e[2] = raw[2] - target[2]
    e[3] = raw[21]
    e[4] = raw[22]
    e[5] = raw[23]
    # v₁ = [D²k[q̇,q̇]; D²T[q̇,q̇]; (d/dt A) q̇ (already there)]
    rhs[0, 0] = raw[18]
    rhs[0, 1] = raw[19]
    rhs[0, 2] = raw[20]
    rhs[0, 3] = raw[36]
    rhs[0, 4] = raw[37]
    rhs[0, 5] = raw[38]
    # v₂ = [Λ_V ė_I + Λ_P e_I; Λ_II A q̇]
    rhs[1, 0] = (
        lv * (xd + raw[3] * thd + raw[4] * a1d + raw[5] * a2d + raw[6] * a3d + raw[7] * a4d) + lp * e[0]
    )
    rhs[1, 1] = (
        lv * (yd + raw[8] * thd + raw[9] * a1d + raw[10] * a2d + raw[11] * a3d + raw[12] * a4d) + lp * e[1]
    )
    rhs[1, 2] = lv * (raw[15] * a2d + raw[16] * a3d + raw[17] * a4d) + lp * e[2]
    for i in range(3):
        row = 24 + 4 * i
        rate = raw[row] * a1d + raw[row + 1] * a2d + raw[row + 2] * a3d + raw[row + 3] * a4d
        rhs[1, 3 + i] = lv * rate + lp * e[3 + i]
    rhs[1, 6] = lii * e[6]
    rhs[1, 7] = lii * e[7]
    rhs[1, 8] = lii * e[8]


def _structured(terms: ErrorTerms, rhs: FloatArray) -> FloatArray | None:
    """E⁻¹ b for the rows b of ``rhs`` by :func:`block_solve` (default split); None if a block is singular."""
    if terms.raw is None:
        return None
    out = np.empty(rhs.size)
    c, s, w = terms.platform
    return out.reshape(rhs.shape) if block_solve(terms.raw, c, s, w, rhs, out) else None


def directions_into(terms: ErrorTerms, out: FloatArray) -> bool:
    """[E⁻¹v₁; E⁻¹v₂] (18) into ``out`` by :func:`block_solve` (the TG block's per-step path);
    False, with ``out`` untouched, for another split or a singular block (then use
    :func:`directions_from_terms`, which solves densely)."""
    if terms.raw is None or terms.rhs is None:
        return False
    c, s, w = terms.platform
    return bool(block_solve(terms.raw, c, s, w, terms.rhs, out))


def directions_from_terms(
    terms: ErrorTerms, target: FloatArray, robot: RobotParams, controller: ControllerParams
) -> tuple[FloatArray, FloatArray]:
    """(E⁻¹v₁, E⁻¹v₂) from the error block's terms (the TG block of Fig. 1)."""
    if terms.rhs is not None:
        res = _structured(terms, terms.rhs)
        if res is not None:
            return res[0], res[1]
    return _dense_directions(terms.q, terms.qdot, target, robot, controller)


@kernel
def scaled_acceleration_into(directions: FloatArray, u: float, out: FloatArray) -> None:
    """q̈ = −(E⁻¹v₁ + u E⁻¹v₂), the scaled trajectory of Eq. (17) (TS block of Fig. 2; Eq. 12 for
    u = 1), into ``out`` from ``directions`` = [E⁻¹v₁; E⁻¹v₂] (18).  The one implementation of
    Eq. (17): TG, TS, the reference model and :func:`tg_acceleration` (on [v₁; v₂], before the
    solve) all call it.  Compiled by numba (:mod:`etg_drake._jit`)."""
    n = out.shape[0]
    for i in range(n):
        out[i] = -(directions[i] + u * directions[n + i])


def scaled_acceleration(e_inv_v1: FloatArray, e_inv_v2: FloatArray, u: float) -> FloatArray:
    """:func:`scaled_acceleration_into` for separate halves, into a new array of their length."""
    out = np.empty(len(e_inv_v1))
    scaled_acceleration_into(np.concatenate([e_inv_v1, e_inv_v2], dtype=np.float64), float(u), out)
    return out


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
    if terms.rhs is not None:
        res = _structured(terms, scaled_acceleration(terms.rhs[0], terms.rhs[1], u).reshape(1, N_Q))
        if res is not None:
            return res[0]
    x1, x2 = _dense_directions(terms.q, terms.qdot, np.asarray(target, dtype=float), robot, controller)
    return scaled_acceleration(x1, x2, u)


def error(
    q: FloatArray, qdot: FloatArray, target: FloatArray, robot: RobotParams, controller: ControllerParams
) -> FloatArray:
    """e(q, q̇) of Eq. (10), shape (9,)."""
    return error_terms(q, qdot, target, robot, controller).error
